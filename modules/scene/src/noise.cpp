// Seeded gradient noise (Perlin, "Improving Noise", SIGGRAPH 2002: quintic fade,
// the 12 cube-edge gradients) with a hashed lattice instead of a permutation
// table, so every seed gives an independent field; and the procedural materials.
#include <ictinus/scene/parthenon.hpp>

#include <cmath>
#include <cstdint>

namespace ictinus::scene {

namespace {

std::uint32_t hash(std::int32_t x, std::int32_t y, std::int32_t z, std::uint32_t seed) {
  // A 32-bit integer mix (murmur3 finalizer) over the lattice coordinates.
  std::uint32_t h = seed * 0x9e3779b9u;
  h ^= static_cast<std::uint32_t>(x) * 0x85ebca6bu;
  h = (h << 13) | (h >> 19);
  h ^= static_cast<std::uint32_t>(y) * 0xc2b2ae35u;
  h = (h << 17) | (h >> 15);
  h ^= static_cast<std::uint32_t>(z) * 0x27d4eb2fu;
  h ^= h >> 16;
  h *= 0x85ebca6bu;
  h ^= h >> 13;
  h *= 0xc2b2ae35u;
  h ^= h >> 16;
  return h;
}

// The dot product of gradient (hash & 15, Perlin 2002) with (x, y, z).
float grad(std::uint32_t h, float x, float y, float z) {
  const std::uint32_t k = h & 15u;
  const float u = k < 8 ? x : y;
  const float v = k < 4 ? y : (k == 12 || k == 14 ? x : z);
  return ((k & 1u) ? -u : u) + ((k & 2u) ? -v : v);
}

float fade(float t) { return t * t * t * (t * (t * 6.0f - 15.0f) + 10.0f); }
float lerp(float a, float b, float t) { return a + t * (b - a); }

float smoothstep(float e0, float e1, float x) {
  const float t = std::fmin(std::fmax((x - e0) / (e1 - e0), 0.0f), 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

vec3 mix(const vec3& a, const vec3& b, float t) { return a + (b - a) * t; }

}  // namespace

float gradient_noise(const vec3& p, std::uint32_t seed) {
  const float fx = std::floor(p.x), fy = std::floor(p.y), fz = std::floor(p.z);
  const auto ix = static_cast<std::int32_t>(fx), iy = static_cast<std::int32_t>(fy), iz = static_cast<std::int32_t>(fz);
  const float x = p.x - fx, y = p.y - fy, z = p.z - fz;
  const float u = fade(x), v = fade(y), w = fade(z);
  auto g = [&](int dx, int dy, int dz) {
    return grad(hash(ix + dx, iy + dy, iz + dz, seed), x - float(dx), y - float(dy), z - float(dz));
  };
  const float x00 = lerp(g(0, 0, 0), g(1, 0, 0), u), x10 = lerp(g(0, 1, 0), g(1, 1, 0), u);
  const float x01 = lerp(g(0, 0, 1), g(1, 0, 1), u), x11 = lerp(g(0, 1, 1), g(1, 1, 1), u);
  return lerp(lerp(x00, x10, v), lerp(x01, x11, v), w);
}

float fractal_noise(const vec3& p, int octaves, std::uint32_t seed) {
  float sum = 0.0f, amplitude = 1.0f, total = 0.0f;
  vec3 q = p;
  for (int o = 0; o < octaves; ++o) {
    sum += amplitude * gradient_noise(q, seed + static_cast<std::uint32_t>(o) * 1013u);
    total += amplitude;
    amplitude *= 0.5f;
    q = q * 2.03f + vec3(17.1f, -3.7f, 9.3f);  // off-lattice shift: octaves do not align
  }
  return total > 0.0f ? sum / total : 0.0f;
}

vec3 parthenon_marble(const vec3& p) {
  // Pentelic marble: a warm white ground, thin grey veins where a turbulent phase
  // crosses zero (the classic |sin(x + turbulence)| marble), and the golden-brown
  // patina (iron-rich weathering crust) in broad low-frequency patches.
  constexpr std::uint32_t kVeins = 0x51ab1eu, kPatina = 0x9a7111u, kGrain = 0x6a41u;
  const float turbulence = fractal_noise(p * 0.45f, 5, kVeins);
  const float phase = 0.9f * p.x + 0.35f * p.y + 0.55f * p.z + 7.0f * turbulence;
  const float band = std::fabs(std::sin(phase));
  const float vein = std::pow(1.0f - band, 10.0f);
  const float patina = smoothstep(-0.15f, 0.55f, fractal_noise(p * 0.12f, 3, kPatina));
  const float grain = 1.0f + 0.05f * gradient_noise(p * 23.0f, kGrain);
  const vec3 white(0.80f, 0.76f, 0.67f), golden(0.66f, 0.50f, 0.30f), vein_grey(0.46f, 0.47f, 0.48f);
  vec3 c = mix(white, golden, 0.6f * patina);
  c = mix(c, vein_grey, 0.65f * vein);
  return c * grain;
}

vec3 acropolis_rock(const vec3& p) {
  // Grey-ochre limestone with horizontal strata and lichen-dark patches.
  constexpr std::uint32_t kStrata = 0x57a7au, kPatches = 0x11c4e7u;
  const float strata = 0.5f + 0.5f * std::sin(2.2f * p.y + 2.5f * fractal_noise(p * 0.05f, 3, kStrata));
  const float patches = smoothstep(0.0f, 0.5f, fractal_noise(p * 0.08f, 4, kPatches));
  const vec3 limestone(0.42f, 0.37f, 0.30f), ochre(0.50f, 0.38f, 0.24f), dark(0.22f, 0.21f, 0.19f);
  vec3 c = mix(limestone, ochre, 0.45f * strata);
  return mix(c, dark, 0.5f * patches);
}

}  // namespace ictinus::scene
