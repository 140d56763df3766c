// samples/common/camera_path.hpp: the camera path file every sample reads with
// --camera-path, and its sampling.
//
//   {"normalized": true,
//    "keyframes": [{"time": 0, "eye": [0, 0.5, 3], "target": [0, 0, 0], "fov_y_deg": 45}, ...]}
//
// `normalized: true` puts eye and target in units of the scene's bounding sphere
// (centre 0, radius 1). Times are seconds, strictly increasing. Between keyframes
// eye, target and field of view are interpolated linearly; outside, clamped.
#pragma once

#include <ictinus/core/bounds.hpp>
#include <ictinus/core/camera.hpp>
#include <ictinus/core/result.hpp>

#include <filesystem>
#include <string_view>
#include <vector>

namespace ictinus::samples {

struct CameraKeyframe {
  float time = 0.0f;
  vec3 eye{0.0f, 0.0f, 3.0f};
  vec3 target{0.0f};
  float fov_y_deg = 45.0f;
};

struct CameraPath {
  bool normalized = false;
  std::vector<CameraKeyframe> keyframes;  // at least one, times strictly increasing

  static Result<CameraPath> load(const std::filesystem::path& file);
  // `subject` names the source in errors ("path.json: keyframes[2].eye: ...").
  static Result<CameraPath> parse(std::string_view json, std::string_view subject);

  float start_time() const { return keyframes.front().time; }
  float end_time() const { return keyframes.back().time; }

  // Time of frame `index` of `count` evenly spaced frames, first and last keyframe included.
  float frame_time(int index, int count) const;

  CameraKeyframe at(float time) const;

  // The camera at `time`, denormalized by `scene` when the path is normalized,
  // with a depth range that holds the scene.
  Camera camera(float time, const Sphere& scene, float aspect) const;
};

}  // namespace ictinus::samples
