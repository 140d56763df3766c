// SH projection of environment maps: a quadrature over texels with exact solid
// angles (envmap.hpp). Ramamoorthi & Hanrahan 2001, section 3 (eq. 10 for latlong).
#include <ictinus/shlight/projection.hpp>

#include <cmath>
#include <string>
#include <vector>

namespace ictinus::shlight {

namespace {

vec3 texel_rgb(const ImageF& image, int x, int y) {
  const float* p = &image.pixels[image.index(x, y)];
  return image.channels == 1 ? vec3(p[0]) : vec3(p[0], p[1], p[2]);
}

// Solid angles of one row. Latlong depends on the row only; for the other layouts
// each texel differs.
void row_solid_angles(EnvLayout layout, int y, int width, int height, std::vector<double>& out) {
  out.resize(width);
  if (layout == EnvLayout::kLatlong) {
    const double w = texel_solid_angle(layout, 0, y, width, height);
    std::fill(out.begin(), out.end(), w);
    return;
  }
  for (int x = 0; x < width; ++x) out[x] = texel_solid_angle(layout, x, y, width, height);
}

// Texel directions of one row. Latlong: from per-column sines and cosines computed
// once (the same float expressions as texel_direction, so the same directions).
class RowDirections {
 public:
  RowDirections(EnvLayout layout, int width, int height) : layout_(layout), width_(width), height_(height) {
    if (layout != EnvLayout::kLatlong) return;
    sin_phi_.resize(width);
    cos_phi_.resize(width);
    for (int x = 0; x < width; ++x) {
      const float phi = 2.0f * kPi * ((float(x) + 0.5f) / float(width) - 0.5f);
      sin_phi_[x] = std::sin(phi);
      cos_phi_[x] = std::cos(phi);
    }
  }
  void fill(int y, std::vector<vec3>& out) const {
    out.resize(width_);
    if (layout_ != EnvLayout::kLatlong) {
      for (int x = 0; x < width_; ++x) out[x] = texel_direction(layout_, x, y, width_, height_);
      return;
    }
    const float theta = kPi * ((float(y) + 0.5f) / float(height_));
    const float sin_theta = std::sin(theta), cos_theta = std::cos(theta);
    for (int x = 0; x < width_; ++x) out[x] = {sin_theta * sin_phi_[x], cos_theta, -sin_theta * cos_phi_[x]};
  }

 private:
  EnvLayout layout_;
  int width_, height_;
  std::vector<float> sin_phi_, cos_phi_;
};

}  // namespace

SH9Color project_environment_unchecked(const ImageF& image, EnvLayout layout) {
  std::array<glm::dvec3, kShCoefficients> sum{};
  std::vector<double> weights;
  std::vector<vec3> directions;
  const RowDirections rows(layout, image.width, image.height);
  for (int y = 0; y < image.height; ++y) {
    row_solid_angles(layout, y, image.width, image.height, weights);
    rows.fill(y, directions);
    for (int x = 0; x < image.width; ++x) {
      if (weights[x] == 0.0) continue;
      const SH9 basis = sh_basis(directions[x]);
      const glm::dvec3 value = glm::dvec3(texel_rgb(image, x, y)) * weights[x];
      for (int i = 0; i < kShCoefficients; ++i) sum[i] += value * double(basis[i]);
    }
  }
  SH9Color sh;
  for (int i = 0; i < kShCoefficients; ++i) sh[i] = vec3(sum[i]);
  return sh;
}

Result<SH9Color> project_environment(const ImageF& image, EnvLayout layout, std::string_view subject) {
  if (auto valid = validate_environment(image, layout, subject); !valid) return valid.error();
  return project_environment_unchecked(image, layout);
}

vec3 integrate_irradiance(const ImageF& image, EnvLayout layout, const vec3& n) {
  glm::dvec3 sum(0.0);
  std::vector<double> weights;
  for (int y = 0; y < image.height; ++y) {
    row_solid_angles(layout, y, image.width, image.height, weights);
    for (int x = 0; x < image.width; ++x) {
      const double cosine = glm::dot(n, texel_direction(layout, x, y, image.width, image.height));
      if (cosine <= 0.0 || weights[x] == 0.0) continue;
      sum += glm::dvec3(texel_rgb(image, x, y)) * (cosine * weights[x]);
    }
  }
  return vec3(sum);
}

}  // namespace ictinus::shlight
