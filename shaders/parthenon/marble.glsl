// The scene's materials on the GPU, after scene::parthenon_marble and
// scene::acropolis_rock (modules/scene/src/noise.cpp): the same recipe (veins where a
// turbulent phase crosses zero, a golden patina, limestone strata), with a hash-based
// gradient noise in place of the CPU's permutation table, so the colours agree in
// character, not texel for texel.
#ifndef ICTINUS_PARTHENON_MARBLE_GLSL
#define ICTINUS_PARTHENON_MARBLE_GLSL

vec3 marble_hash3(vec3 p) {
  uvec3 q = uvec3(ivec3(floor(p)) + 32768);
  q = q * uvec3(1597334673u, 3812015801u, 2798796415u);
  q = (q.x ^ q.y ^ q.z) * uvec3(1597334673u, 3812015801u, 2798796415u);
  return vec3(q >> 8u) * (2.0 / 16777216.0) - 1.0;
}

float marble_gradient_noise(vec3 p) {
  vec3 i = floor(p), f = p - i;
  vec3 u = f * f * f * (f * (f * 6.0 - 15.0) + 10.0);
  float n000 = dot(marble_hash3(i), f), n100 = dot(marble_hash3(i + vec3(1, 0, 0)), f - vec3(1, 0, 0));
  float n010 = dot(marble_hash3(i + vec3(0, 1, 0)), f - vec3(0, 1, 0));
  float n110 = dot(marble_hash3(i + vec3(1, 1, 0)), f - vec3(1, 1, 0));
  float n001 = dot(marble_hash3(i + vec3(0, 0, 1)), f - vec3(0, 0, 1));
  float n101 = dot(marble_hash3(i + vec3(1, 0, 1)), f - vec3(1, 0, 1));
  float n011 = dot(marble_hash3(i + vec3(0, 1, 1)), f - vec3(0, 1, 1));
  float n111 = dot(marble_hash3(i + vec3(1, 1, 1)), f - vec3(1, 1, 1));
  return mix(mix(mix(n000, n100, u.x), mix(n010, n110, u.x), u.y), mix(mix(n001, n101, u.x), mix(n011, n111, u.x), u.y),
             u.z);
}

float marble_fractal_noise(vec3 p, int octaves) {
  float sum = 0.0, amplitude = 1.0, total = 0.0;
  for (int i = 0; i < octaves; ++i) {
    sum += amplitude * marble_gradient_noise(p);
    total += amplitude;
    p *= 2.0;
    amplitude *= 0.5;
  }
  return sum / total;
}

vec3 parthenon_marble(vec3 p) {
  float turbulence = marble_fractal_noise(p * 0.45, 5);
  float phase = 0.9 * p.x + 0.35 * p.y + 0.55 * p.z + 7.0 * turbulence;
  float vein = pow(1.0 - abs(sin(phase)), 10.0);
  float patina = smoothstep(-0.15, 0.55, marble_fractal_noise(p * 0.12 + 17.0, 3));
  float grain = 1.0 + 0.05 * marble_gradient_noise(p * 23.0);
  vec3 c = mix(vec3(0.80, 0.76, 0.67), vec3(0.66, 0.50, 0.30), 0.6 * patina);
  return mix(c, vec3(0.46, 0.47, 0.48), 0.65 * vein) * grain;
}

vec3 acropolis_rock(vec3 p) {
  float strata = 0.5 + 0.5 * sin(2.2 * p.y + 2.5 * marble_fractal_noise(p * 0.05, 3));
  float patches = smoothstep(0.0, 0.5, marble_fractal_noise(p * 0.08 + 5.0, 4));
  vec3 c = mix(vec3(0.42, 0.37, 0.30), vec3(0.50, 0.38, 0.24), 0.45 * strata);
  return mix(c, vec3(0.22, 0.21, 0.19), 0.5 * patches);
}

// The temple (and what lies within a metre of its platform) is marble; the rock
// elsewhere. The platform's foot is at y = -1.53 (three 0.51 m steps below y = 0).
vec3 parthenon_albedo(vec3 p) {
  bool platform = abs(p.x) < 17.5 && abs(p.z) < 36.8 && p.y > -1.6;
  return platform || p.y > -1.0 ? parthenon_marble(p) : acropolis_rock(p);
}

#endif
