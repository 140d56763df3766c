// Synthetic day: Preetham et al. 1999 clear sky, sun path, sun disk, fBm clouds.
// See include/ictinus/videosky/sky_model.hpp for the models and their sources.
#include <ictinus/core/image_io.hpp>
#include <ictinus/videosky/sky_model.hpp>

#include <ictinus/shlight/envmap.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <system_error>

namespace ictinus::videosky {

namespace {

constexpr float kDeg = kPi / 180.0f;
constexpr float kSunRadiusDeg = 0.2665f;
constexpr float kSunLuminanceOutside = 1.6e6f;  // kcd/m^2 (1.6e9 cd/m^2)

// Perez et al. 1993: F(theta, gamma) = (1 + A e^(B / cos theta)) (1 + C e^(D gamma) + E cos^2 gamma).
float perez(const float* c, float cos_theta, float gamma, float cos_gamma) {
  return (1.0f + c[0] * std::exp(c[1] / cos_theta)) *
         (1.0f + c[2] * std::exp(c[3] * gamma) + c[4] * cos_gamma * cos_gamma);
}

// CIE XYZ -> linear sRGB (Rec. 709 primaries, D65 white).
vec3 xyz_to_srgb(const vec3& xyz) {
  return {3.2406f * xyz.x - 1.5372f * xyz.y - 0.4986f * xyz.z, -0.9689f * xyz.x + 1.8758f * xyz.y + 0.0415f * xyz.z,
          0.0557f * xyz.x - 0.2040f * xyz.y + 1.0570f * xyz.z};
}

vec3 yxy_to_srgb(float Y, float x, float y) {
  const float X = x / y * Y, Z = (1.0f - x - y) / y * Y;
  return glm::max(xyz_to_srgb({X, Y, Z}), vec3(0.0f));
}

// Integer hash -> [0, 1) (a variant of Jenkins' one-at-a-time finalizer).
float lattice(int x, int y, unsigned seed) {
  std::uint32_t h = std::uint32_t(x) * 0x8da6b343u ^ std::uint32_t(y) * 0xd8163841u ^ seed * 0xcb1ab31fu;
  h ^= h >> 16;
  h *= 0x7feb352du;
  h ^= h >> 15;
  h *= 0x846ca68bu;
  h ^= h >> 16;
  return float(h >> 8) * (1.0f / 16777216.0f);
}

float value_noise(float x, float y, unsigned seed) {
  const float fx = std::floor(x), fy = std::floor(y);
  const int ix = int(fx), iy = int(fy);
  float tx = x - fx, ty = y - fy;
  tx = tx * tx * tx * (tx * (tx * 6.0f - 15.0f) + 10.0f);  // quintic fade: C2 across cells
  ty = ty * ty * ty * (ty * (ty * 6.0f - 15.0f) + 10.0f);
  const float a = lattice(ix, iy, seed), b = lattice(ix + 1, iy, seed);
  const float c = lattice(ix, iy + 1, seed), d = lattice(ix + 1, iy + 1, seed);
  return (a + (b - a) * tx) * (1.0f - ty) + (c + (d - c) * tx) * ty;
}

// fBm normalized to [0, 1]: octaves of halving amplitude, doubling frequency, rotated
// between octaves so lattice axes do not line up.
float fbm(vec2 p, int octaves, unsigned seed) {
  float sum = 0.0f, amplitude = 0.5f, total = 0.0f;
  for (int o = 0; o < octaves; ++o) {
    sum += amplitude * value_noise(p.x, p.y, seed + unsigned(o) * 101u);
    total += amplitude;
    amplitude *= 0.5f;
    p = vec2(1.6f * p.x - 1.2f * p.y, 1.2f * p.x + 1.6f * p.y);  // x2 scale, rotated ~37 deg
  }
  return sum / total;
}

// Cloud density (0..1) seen in direction d at time t.
float cloud_density(const CloudOptions& c, const vec3& d, float time_s) {
  if (d.y <= 0.01f || c.coverage <= 0.0f) return 0.0f;
  const float distance = c.height_m / d.y;
  const vec2 on_plane = vec2(d.x, d.z) * distance - c.wind_mps * time_s;
  const float n = fbm(on_plane / c.scale_m, c.octaves, c.seed);
  const float density = std::clamp((n - (1.0f - c.coverage)) * c.sharpness + 0.5f * c.coverage, 0.0f, 1.0f);
  // Far clouds thin out into the haze near the horizon.
  const float fade = std::clamp((d.y - 0.02f) / 0.12f, 0.0f, 1.0f);
  return density * fade * fade * (3.0f - 2.0f * fade);
}

// Henyey-Greenstein phase function (1/sr).
float henyey_greenstein(float cos_angle, float g) {
  const float denom = 1.0f + g * g - 2.0f * g * cos_angle;
  return (1.0f - g * g) / (4.0f * kPi * denom * std::sqrt(denom));
}

}  // namespace

Result<int> day_of_year(const std::string& date) {
  int y = 0, m = 0, d = 0;
  char tail = 0;
  if (std::sscanf(date.c_str(), "%d-%d-%d%c", &y, &m, &d, &tail) != 3 || m < 1 || m > 12 || d < 1)
    return make_error(date, "not a date of the form YYYY-MM-DD");
  const bool leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
  const int days[12] = {31, leap ? 29 : 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  if (d > days[m - 1]) return make_error(date, "no such day in that month");
  int n = d;
  for (int i = 0; i < m - 1; ++i) n += days[i];
  return n;
}

SunPosition sun_position(float latitude_deg, int day_of_year_, float solar_time_h) {
  // Cooper (1969) declination; hour angle 15 deg per hour from solar noon.
  const float decl = 23.44f * kDeg * std::sin(2.0f * kPi * float(284 + day_of_year_) / 365.0f);
  const float hour = 15.0f * kDeg * (solar_time_h - 12.0f);
  const float lat = latitude_deg * kDeg;
  const float sin_alt = std::sin(lat) * std::sin(decl) + std::cos(lat) * std::cos(decl) * std::cos(hour);
  const float alt = std::asin(std::clamp(sin_alt, -1.0f, 1.0f));
  // Azimuth from north, clockwise: atan2(-sin h, tan(decl) cos(lat) - sin(lat) cos h).
  float az = std::atan2(-std::sin(hour), std::tan(decl) * std::cos(lat) - std::sin(lat) * std::cos(hour));
  if (az < 0.0f) az += 2.0f * kPi;
  SunPosition s;
  s.altitude_deg = alt / kDeg;
  s.azimuth_deg = az / kDeg;
  s.direction = vec3(std::cos(alt) * std::sin(az), std::sin(alt), -std::cos(alt) * std::cos(az));
  return s;
}

PreethamSky::PreethamSky(const vec3& sun, float T) : sun_(glm::normalize(sun)) {
  theta_s_ = std::acos(std::clamp(sun_.y, 0.0f, 1.0f));
  const float ts = theta_s_, ts2 = ts * ts, ts3 = ts2 * ts, T2 = T * T;
  // Appendix A.2: zenith luminance (kcd/m^2) and chromaticity.
  const float chi = (4.0f / 9.0f - T / 120.0f) * (kPi - 2.0f * ts);
  zenith_Y_ = (4.0453f * T - 4.9710f) * std::tan(chi) - 0.2155f * T + 2.4192f;
  zenith_x_ = T2 * (0.00166f * ts3 - 0.00375f * ts2 + 0.00209f * ts) +
              T * (-0.02903f * ts3 + 0.06377f * ts2 - 0.03202f * ts + 0.00394f) +
              (0.11693f * ts3 - 0.21196f * ts2 + 0.06052f * ts + 0.25886f);
  zenith_y_ = T2 * (0.00275f * ts3 - 0.00610f * ts2 + 0.00317f * ts) +
              T * (-0.04214f * ts3 + 0.08970f * ts2 - 0.04153f * ts + 0.00516f) +
              (0.15346f * ts3 - 0.26756f * ts2 + 0.06670f * ts + 0.26688f);
  // Appendix A.2: the Perez coefficients as linear functions of turbidity.
  const float Y[5] = {0.1787f * T - 1.4630f, -0.3554f * T + 0.4275f, -0.0227f * T + 5.3251f, 0.1206f * T - 2.5771f,
                      -0.0670f * T + 0.3703f};
  const float x[5] = {-0.0193f * T - 0.2592f, -0.0665f * T + 0.0008f, -0.0004f * T + 0.2125f, -0.0641f * T - 0.8989f,
                      -0.0033f * T + 0.0452f};
  const float y[5] = {-0.0167f * T - 0.2608f, -0.0950f * T + 0.0092f, -0.0079f * T + 0.2102f, -0.0441f * T - 1.6537f,
                      -0.0109f * T + 0.0529f};
  std::copy(Y, Y + 5, perez_Y_);
  std::copy(x, x + 5, perez_x_);
  std::copy(y, y + 5, perez_y_);
  // Eq. 3: Y = Y_z F(theta, gamma) / F(0, theta_s).
  const float cs = std::cos(ts);
  norm_Y_ = perez(perez_Y_, 1.0f, ts, cs);
  norm_x_ = perez(perez_x_, 1.0f, ts, cs);
  norm_y_ = perez(perez_y_, 1.0f, ts, cs);

  // The sun through the atmosphere: Kasten-Young air mass, Kasten's Rayleigh optical
  // thickness, Linke turbidity split into a Rayleigh part (lambda^-4) and an aerosol
  // part (Angstrom exponent 1.3), so a low sun is redder.
  const float zenith_deg = ts / kDeg;
  const float m = 1.0f / (std::cos(ts) + 0.50572f * std::pow(std::max(96.07995f - zenith_deg, 1e-3f), -1.6364f));
  const float dr = 1.0f / (6.6296f + 1.7513f * m - 0.1202f * m * m + 0.0065f * m * m * m - 0.00013f * m * m * m * m);
  const vec3 lambda(680.0f, 550.0f, 440.0f);
  for (int c = 0; c < 3; ++c) {
    const float k = 550.0f / lambda[c];
    const float optical = 0.8662f * m * dr * (std::pow(k, 4.0f) + (T - 1.0f) * std::pow(k, 1.3f));
    sun_radiance_[c] = kSunLuminanceOutside * std::exp(-optical);
  }
}

vec3 PreethamSky::sky_radiance(const vec3& direction) const {
  vec3 d = glm::normalize(direction);
  d.y = std::max(d.y, 0.01f);  // the model diverges at the horizon (1 / cos theta): hold its value there
  d = glm::normalize(d);
  const float cos_gamma = std::clamp(glm::dot(d, sun_), -1.0f, 1.0f);
  const float gamma = std::acos(cos_gamma);
  const float Y = zenith_Y_ * perez(perez_Y_, d.y, gamma, cos_gamma) / norm_Y_;
  const float x = zenith_x_ * perez(perez_x_, d.y, gamma, cos_gamma) / norm_x_;
  const float y = zenith_y_ * perez(perez_y_, d.y, gamma, cos_gamma) / norm_y_;
  return yxy_to_srgb(Y, x, y);
}

Result<void> validate_day_options(const DayOptions& o) {
  if (o.frames < 2) return make_error("generate", "--frames must be at least 2");
  if (o.width < 16 || o.width % 2) return make_error("generate", "--size must be an even width of at least 16");
  if (o.supersample < 1 || o.supersample > 8) return make_error("generate", "supersample must be 1..8");
  if (!(o.output_scale > 0.0f) || o.output_scale > 0.04f)
    return make_error("generate", "output scale must be in (0, 0.04] so the sun fits half floats");
  if (!(o.interval_min > 0.0f)) return make_error("generate", "--interval must be positive");
  if (!(o.turbidity >= 1.7f && o.turbidity <= 10.0f))
    return make_error("generate", "--turbidity must be in [1.7, 10] (Preetham's fitted range)");
  if (!(o.latitude_deg >= -90.0f && o.latitude_deg <= 90.0f))
    return make_error("generate", "--latitude must be in [-90, 90]");
  auto day = day_of_year(o.date);
  if (!day) return make_error("generate", day.error().message);
  for (int f = 0; f < o.frames; ++f) {
    const float h = o.start_solar_h + f * o.interval_min / 60.0f;
    if (sun_position(o.latitude_deg, *day, h).altitude_deg <= 0.5f) {
      char buf[160];
      std::snprintf(buf, sizeof buf,
                    "the sun is below the horizon at frame %d (solar time %.2f h): the clear-sky model is for day "
                    "time; choose another --start, --interval or --frames",
                    f, h);
      return make_error("generate", buf);
    }
  }
  return {};
}

ImageF render_sky_frame(const DayOptions& o, float time_s) {
  const int day = day_of_year(o.date).value();
  const float hours = o.start_solar_h + time_s / 3600.0f;
  const SunPosition sun = sun_position(o.latitude_deg, day, hours);
  const PreethamSky sky(sun.direction, o.turbidity);
  const int width = o.width, height = o.width / 2, ss = o.supersample;
  ImageF image(width, height, 3);

  // The sun disk, widened to at least a sub-sample so it cannot fall between
  // samples, with its radiance scaled down to keep its energy (solid angle x radiance).
  const float subsample_deg = 180.0f / float(height * ss);
  const float radius_deg = std::max(kSunRadiusDeg, 0.75f * subsample_deg);
  const auto cap = [](float r_deg) { return 2.0f * kPi * (1.0f - std::cos(r_deg * kDeg)); };
  const vec3 disk = sky.sun_radiance() * (cap(kSunRadiusDeg) / cap(radius_deg));
  const float cos_disk = std::cos(radius_deg * kDeg);
  const float sun_cover = cloud_density(o.clouds, sun.direction, time_s);
  const vec3 sun_irradiance = sky.sun_radiance() * cap(kSunRadiusDeg) * std::exp(-6.0f * sun_cover);

  // Cloud lighting: ambient from the sky dome plus single scattering of the sun.
  const float ambient = 1.2f * sky.zenith_luminance();
  const float sin_alt = std::max(sun.direction.y, 0.0f);
  // The ground: albedo 0.2 under the sky (about pi x zenith) and the sun.
  const vec3 ground = 0.2f / kPi * (kPi * sky.zenith_luminance() + sun_irradiance * sin_alt) * vec3(0.9f, 0.85f, 0.75f);

  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      vec3 sum(0.0f);
      for (int j = 0; j < ss; ++j)
        for (int i = 0; i < ss; ++i) {
          const float u = (float(x) + (float(i) + 0.5f) / float(ss)) / float(width);
          const float v = (float(y) + (float(j) + 0.5f) / float(ss)) / float(height);
          const vec3 d = shlight::detail::latlong_direction(u, v);
          if (d.y < 0.0f) {
            sum += ground;
            continue;
          }
          vec3 L = sky.sky_radiance(d);
          const float cos_sun = glm::dot(d, sun.direction);
          const float c = cloud_density(o.clouds, d, time_s);
          if (c > 0.0f) {
            const float scatter = henyey_greenstein(cos_sun, 0.6f) * (1.0f - 0.6f * c);
            const vec3 cloud = vec3(ambient * (1.0f - 0.45f * c)) * vec3(0.95f, 0.97f, 1.0f) +
                               sun_irradiance * (scatter + 0.1f * sin_alt * (1.0f - 0.5f * c));
            L = glm::mix(L, cloud, c);
          }
          if (cos_sun >= cos_disk) L += disk * std::exp(-6.0f * c);  // Beer-Lambert through the cloud
          sum += L;
        }
      const vec3 texel = sum * (o.output_scale / float(ss * ss));
      for (int ch = 0; ch < 3; ++ch) image.at(x, y, ch) = texel[ch];
    }
  return image;
}

Result<std::vector<std::filesystem::path>> generate_day(const DayOptions& options, const std::filesystem::path& dir,
                                                        const Reporter& reporter) {
  if (auto valid = validate_day_options(options); !valid) return valid.error();
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return make_error(dir.string(), "cannot create the folder: " + ec.message());
  std::vector<std::filesystem::path> paths;
  for (int f = 0; f < options.frames; ++f) {
    reporter.report("rendering sky frames", float(f) / float(options.frames));
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04d.exr", f);
    const ImageF frame = render_sky_frame(options, float(f) * options.interval_min * 60.0f);
    const auto path = dir / name;
    if (auto saved = save_exr(path, frame); !saved) return saved.error();
    paths.push_back(path);
  }
  reporter.report("rendering sky frames", 1.0f);
  return paths;
}

}  // namespace ictinus::videosky
