#include "camera_path.hpp"

#include <nlohmann/json.hpp>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace ictinus::samples {

namespace {

using nlohmann::json;

Result<vec3> read_vec3(const json& object, const char* key, const std::string& where) {
  const auto it = object.find(key);
  if (it == object.end()) return Error{where + "." + key + ": missing"};
  if (!it->is_array() || it->size() != 3) return Error{where + "." + key + ": expected an array of 3 numbers"};
  vec3 v{0.0f};
  for (int i = 0; i < 3; ++i) {
    if (!(*it)[i].is_number()) return Error{where + "." + key + ": expected an array of 3 numbers"};
    v[i] = (*it)[i].get<float>();
    if (!std::isfinite(v[i])) return Error{where + "." + key + ": not finite"};
  }
  return v;
}

}  // namespace

Result<CameraPath> CameraPath::load(const std::filesystem::path& file) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) return make_error(file.string(), "is a folder, not a camera path file");
  std::ifstream in(file, std::ios::binary);
  if (!in) return make_error(file.string(), std::string("cannot read camera path: ") + std::strerror(errno));
  std::stringstream text;
  text << in.rdbuf();
  return parse(text.str(), file.string());
}

Result<CameraPath> CameraPath::parse(std::string_view text, std::string_view subject) {
  const std::string name(subject);
  const json root = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (root.is_discarded()) return make_error(name, "not valid JSON");
  if (!root.is_object()) return make_error(name, "expected a JSON object with \"keyframes\"");

  CameraPath path;
  if (const auto it = root.find("normalized"); it != root.end()) {
    if (!it->is_boolean()) return make_error(name, "\"normalized\": expected true or false");
    path.normalized = it->get<bool>();
  }
  const auto frames = root.find("keyframes");
  if (frames == root.end() || !frames->is_array() || frames->empty())
    return make_error(name, "\"keyframes\": expected a non-empty array");

  for (std::size_t i = 0; i < frames->size(); ++i) {
    const json& k = (*frames)[i];
    const std::string where = name + ": keyframes[" + std::to_string(i) + "]";
    if (!k.is_object()) return Error{where + ": expected an object"};
    CameraKeyframe key;
    const auto time = k.find("time");
    if (time == k.end() || !time->is_number()) return Error{where + ".time: expected a number of seconds"};
    key.time = time->get<float>();
    auto eye = read_vec3(k, "eye", where);
    if (!eye) return eye.error();
    auto target = read_vec3(k, "target", where);
    if (!target) return target.error();
    key.eye = *eye;
    key.target = *target;
    if (const auto fov = k.find("fov_y_deg"); fov != k.end()) {
      if (!fov->is_number()) return Error{where + ".fov_y_deg: expected a number"};
      key.fov_y_deg = fov->get<float>();
    }
    if (!(key.fov_y_deg > 0.0f && key.fov_y_deg < 180.0f)) return Error{where + ".fov_y_deg: must be in (0, 180)"};
    if (key.eye == key.target) return Error{where + ": eye and target are the same point"};
    if (!path.keyframes.empty() && !(key.time > path.keyframes.back().time))
      return Error{where + ".time: times must increase strictly"};
    // Eye and target move linearly between keys: their difference passes through
    // zero (the eye meets the target, a frame with no view) where the two keys'
    // differences point opposite ways on one line.
    if (!path.keyframes.empty()) {
      const vec3 d0 = path.keyframes.back().eye - path.keyframes.back().target, d1 = key.eye - key.target;
      const vec3 c = glm::cross(d0, d1);
      if (glm::dot(c, c) <= 1e-12f * glm::dot(d0, d0) * glm::dot(d1, d1) && glm::dot(d0, d1) < 0.0f)
        return Error{name + ": keyframes[" + std::to_string(i - 1) + "] to [" + std::to_string(i) +
                     "]: the eye passes through the target"};
    }
    path.keyframes.push_back(key);
  }
  return path;
}

float CameraPath::frame_time(int index, int count) const {
  if (count <= 1) return start_time();
  return start_time() + (end_time() - start_time()) * static_cast<float>(index) / static_cast<float>(count - 1);
}

CameraKeyframe CameraPath::at(float time) const {
  if (time <= keyframes.front().time) return keyframes.front();
  if (time >= keyframes.back().time) return keyframes.back();
  std::size_t i = 1;
  while (keyframes[i].time < time) ++i;
  const CameraKeyframe& a = keyframes[i - 1];
  const CameraKeyframe& b = keyframes[i];
  const float t = (time - a.time) / (b.time - a.time);
  return {time, glm::mix(a.eye, b.eye, t), glm::mix(a.target, b.target, t),
          a.fov_y_deg + (b.fov_y_deg - a.fov_y_deg) * t};
}

Camera CameraPath::camera(float time, const Sphere& scene, float aspect) const {
  const CameraKeyframe k = at(time);
  Camera c;
  c.eye = k.eye;
  c.target = k.target;
  if (normalized) {
    c.eye = scene.center + k.eye * scene.radius;
    c.target = scene.center + k.target * scene.radius;
  }
  c.fov_y = glm::radians(k.fov_y_deg);
  c.aspect = aspect;
  c.fit_depth_range(scene);
  return c;
}

}  // namespace ictinus::samples
