// Sun extraction from a latlong HDR sky: a thresholded region grown from the
// filtered luminance peak, its excess over the sky around it, and the centroid of
// that excess (see sun.hpp).
#include <ictinus/shlight/envmap.hpp>
#include <ictinus/shlight/projection.hpp>
#include <ictinus/shlight/sun.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace ictinus::shlight {

namespace {

float luminance(const vec3& c) { return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z; }

vec3 rgb(const ImageF& image, int x, int y) {
  const float* p = &image.pixels[image.index(x, y)];
  return image.channels == 1 ? vec3(p[0]) : vec3(p[0], p[1], p[2]);
}

}  // namespace

Result<SunExtraction> extract_sun(const ImageF& image, const SunOptions& options, std::string_view subject) {
  if (auto valid = validate_environment(image, EnvLayout::kLatlong, subject); !valid) return valid.error();
  const int w = image.width, h = image.height;
  std::vector<float> lum(std::size_t(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) lum[std::size_t(y) * w + x] = luminance(rgb(image, x, y));
  // 3x3 box filter, wrapping in longitude, clamping at the poles.
  std::vector<float> filtered(lum.size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float sum = 0.0f;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int yy = std::clamp(y + dy, 0, h - 1), xx = (x + dx + w) % w;
          sum += lum[std::size_t(yy) * w + xx];
        }
      filtered[std::size_t(y) * w + x] = sum / 9.0f;
    }
  const auto peak_at = std::size_t(std::max_element(filtered.begin(), filtered.end()) - filtered.begin());
  const float peak = filtered[peak_at];
  if (!(peak > 0.0f)) return make_error(subject, "the sky is black: no sun to extract");
  std::vector<float> upper(lum.begin(), lum.begin() + std::size_t(w) * std::max(h / 2, 1));
  std::nth_element(upper.begin(), upper.begin() + upper.size() / 2, upper.end());
  const float background = std::max(upper[upper.size() / 2], 1e-12f);

  // Grow the region from the peak.
  const int px = int(peak_at % w), py = int(peak_at / w);
  const vec3 peak_dir = texel_direction(EnvLayout::kLatlong, px, py, w, h);
  const float cos_max = std::cos(glm::radians(options.max_radius_deg));
  const float edge = background + options.threshold * (peak - background);
  std::vector<std::uint8_t> in_region(lum.size(), 0);
  std::vector<int> stack{int(peak_at)}, region;
  in_region[peak_at] = 1;
  float cos_region = 1.0f;  // the cosine of the region's angular radius
  while (!stack.empty()) {
    const int i = stack.back();
    stack.pop_back();
    region.push_back(i);
    const int x = i % w, y = i / w;
    cos_region = std::min(cos_region, glm::dot(peak_dir, texel_direction(EnvLayout::kLatlong, x, y, w, h)));
    const int nx[4] = {(x + 1) % w, (x + w - 1) % w, x, x}, ny[4] = {y, y, y + 1, y - 1};
    for (int k = 0; k < 4; ++k) {
      if (ny[k] < 0 || ny[k] >= h) continue;
      const int j = ny[k] * w + nx[k];
      if (in_region[j] || filtered[j] < edge) continue;
      if (glm::dot(peak_dir, texel_direction(EnvLayout::kLatlong, nx[k], ny[k], w, h)) < cos_max) continue;
      in_region[j] = 1;
      stack.push_back(j);
    }
  }
  // The sky behind the sun: mean radiance of a ring around the region, one region
  // radius wide (at least 1 degree), by scanning the rows the ring can reach.
  const float region_angle = std::acos(std::clamp(cos_region, -1.0f, 1.0f));
  const float ring = std::max(region_angle, glm::radians(1.0f));
  const float inner = region_angle + glm::radians(0.5f), outer = inner + ring;
  const float cos_inner = std::cos(inner), cos_outer = std::cos(outer);
  const float theta_peak = kPi * (py + 0.5f) / h, reach = outer + glm::radians(1.0f);
  const int y0 = std::max(0, int((theta_peak - reach) / kPi * h) - 1),
            y1 = std::min(h - 1, int((theta_peak + reach) / kPi * h) + 1);
  glm::dvec3 behind_sum(0.0);
  double behind_weight = 0.0;
  for (int y = y0; y <= y1; ++y)
    for (int x = 0; x < w; ++x) {
      const float c = glm::dot(peak_dir, texel_direction(EnvLayout::kLatlong, x, y, w, h));
      if (c > cos_inner || c < cos_outer || in_region[std::size_t(y) * w + x]) continue;
      const double omega = texel_solid_angle(EnvLayout::kLatlong, x, y, w, h);
      behind_sum += glm::dvec3(rgb(image, x, y)) * omega;
      behind_weight += omega;
    }
  const vec3 behind = behind_weight > 0.0 ? vec3(behind_sum / behind_weight) : vec3(background);

  SunExtraction out;
  out.without_sun = ImageF(w, h, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const vec3 c = rgb(image, x, y);
      for (int k = 0; k < 3; ++k) out.without_sun.at(x, y, k) = c[k];
    }
  glm::dvec3 irradiance(0.0), centroid(0.0);
  for (const int i : region) {
    const int x = i % w, y = i / w;
    const vec3 excess = glm::max(rgb(image, x, y) - behind, vec3(0.0f));
    const double omega = texel_solid_angle(EnvLayout::kLatlong, x, y, w, h);
    irradiance += glm::dvec3(excess) * omega;
    centroid += glm::dvec3(texel_direction(EnvLayout::kLatlong, x, y, w, h)) * (double(luminance(excess)) * omega);
    for (int k = 0; k < 3; ++k) out.without_sun.at(x, y, k) = std::min(image.at(x, y, k), behind[k]);
  }
  Sun& sun = out.sun;
  sun.irradiance = vec3(irradiance);
  sun.intensity = luminance(sun.irradiance);
  sun.color = sun.intensity > 0.0f ? sun.irradiance / sun.intensity : vec3(1.0f);
  sun.direction = glm::length(centroid) > 0.0 ? vec3(glm::normalize(centroid)) : peak_dir;
  sun.peak_to_background = peak / background;
  sun.distinct = sun.peak_to_background >= options.distinct_ratio;
  sun.radius_deg = glm::degrees(region_angle);
  sun.texels = int(region.size());
  out.sky = project_environment_unchecked(image, EnvLayout::kLatlong);
  out.sky_without_sun = project_environment_unchecked(out.without_sun, EnvLayout::kLatlong);
  return out;
}

}  // namespace ictinus::shlight
