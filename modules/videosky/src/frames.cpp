// Frame loading, validation and resampling to the paraboloid map.
#include <ictinus/core/image_io.hpp>
#include <ictinus/videosky/preprocess.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace ictinus::videosky {

using shlight::EnvLayout;

Result<void> validate_frame(ImageF& frame, std::string_view subject, const Reporter& reporter) {
  return shlight::validate_radiance(frame, subject, reporter);
}

Result<ImageF> load_frame(const std::filesystem::path& path, ivec2 expected, const Reporter& reporter) {
  if (!std::filesystem::exists(path)) return make_error(path.string(), "no such frame");
  auto image = load_image_float(path);
  if (!image) return image.error();
  if (expected.x > 0 && (image->width != expected.x || image->height != expected.y))
    return make_error(path.string(), std::to_string(image->width) + "x" + std::to_string(image->height) +
                                         ", the other frames are " + std::to_string(expected.x) + "x" +
                                         std::to_string(expected.y));
  if (auto valid = validate_frame(*image, path.string(), reporter); !valid) return valid.error();
  return image;
}

namespace {

// Bilinear tap of an RGB(A) map; x wraps for latlong, clamps otherwise.
vec3 bilinear(const ImageF& m, float u, float v, bool wrap_x) {
  float px = u * float(m.width) - 0.5f;
  const float py = std::clamp(v * float(m.height) - 0.5f, 0.0f, float(m.height - 1));
  int x0, x1;
  float fx;
  if (wrap_x) {
    const float fl = std::floor(px);
    fx = px - fl;
    x0 = ((int(fl) % m.width) + m.width) % m.width;
    x1 = (x0 + 1) % m.width;
  } else {
    px = std::clamp(px, 0.0f, float(m.width - 1));
    x0 = std::min(int(px), m.width - 1);
    x1 = std::min(x0 + 1, m.width - 1);
    fx = px - float(x0);
  }
  const int y0 = std::min(int(py), m.height - 1), y1 = std::min(y0 + 1, m.height - 1);
  const float fy = py - float(y0);
  auto t = [&](int x, int y) { return vec3(m.at(x, y, 0), m.at(x, y, 1), m.at(x, y, 2)); };
  return glm::mix(glm::mix(t(x0, y0), t(x1, y0), fx), glm::mix(t(x0, y1), t(x1, y1), fx), fy);
}

// The source map's value in unit direction d.
vec3 sample_direction(const ImageF& source, EnvLayout layout, const vec3& d) {
  if (layout == EnvLayout::kLatlong) {
    const vec2 uv = shlight::latlong_uv(d);
    return bilinear(source, uv.x, uv.y, true);
  }
  // Angular (Debevec's light probe): radius = angle from -Z / pi, image up = +Y.
  const float r = std::acos(std::clamp(-d.z, -1.0f, 1.0f)) / kPi;
  const float len = std::sqrt(d.x * d.x + d.y * d.y);
  const float a = len > 1e-9f ? r * d.x / len : 0.0f, b = len > 1e-9f ? r * d.y / len : 0.0f;
  return bilinear(source, 0.5f * (a + 1.0f), 0.5f * (1.0f - b), false);
}

}  // namespace

ImageF resample_to_paraboloid(const ImageF& source, EnvLayout layout, int size, int supersample) {
  ImageF out(size, size, 3);
  const int ss = std::max(1, supersample);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      vec3 sum(0.0f);
      for (int j = 0; j < ss; ++j)
        for (int i = 0; i < ss; ++i) {
          const vec2 uv((float(x) + (float(i) + 0.5f) / float(ss)) / float(size),
                        (float(y) + (float(j) + 0.5f) / float(ss)) / float(size));
          sum += sample_direction(source, layout, paraboloid_uv_direction(uv));
        }
      const vec3 v = sum / float(ss * ss);
      for (int c = 0; c < 3; ++c) out.at(x, y, c) = v[c];
    }
  return out;
}

ImageF resample_to_latlong(const ImageF& source, EnvLayout layout, int height) {
  ImageF out(2 * height, height, 3);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < 2 * height; ++x) {
      const vec3 v =
          sample_direction(source, layout, shlight::texel_direction(EnvLayout::kLatlong, x, y, 2 * height, height));
      for (int c = 0; c < 3; ++c) out.at(x, y, c) = v[c];
    }
  return out;
}

}  // namespace ictinus::videosky
