// ictinus/shadows/light_fit.hpp: the sun's orthographic view-projection for a
// shadow map, fitted to a slice of the camera's view frustum (or to scene bounds)
// and stabilised so that a moving or turning camera does not make shadow edges
// shimmer. Runtime header: GLM + core only, allocates nothing (an Error's message
// only on bad input), O(1).
//
// Stabilisation (the usual "stable shadow maps" recipe, e.g. Valient, "Stable
// Rendering of Cascaded Shadow Maps", ShaderX6, 2008):
// - the light's rotation depends on the sun direction only, never on the camera;
// - the map covers the slice's bounding sphere, whose radius depends only on the
//   slice's depths, field of view and aspect, so the texel size is the same at any
//   camera position and orientation;
// - the centre is snapped to whole texels in light space, so translating the
//   camera moves the texel grid over the world by whole texels, never a fraction.
//
// Conventions: right-handed world, +y up; `to_sun` is the unit direction from the
// scene towards the sun; light space looks along -to_sun (OpenGL, clip z in
// [-1, 1]); distances in world units; angles in radians unless a name says _deg.
#pragma once

#include <ictinus/core/bounds.hpp>
#include <ictinus/core/camera.hpp>
#include <ictinus/core/math.hpp>
#include <ictinus/core/result.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace ictinus::shadows {

// The unit vector towards a sun `elevation_deg` above the horizon, at compass
// angle `azimuth_deg` measured from -z (north) towards +x (east).
inline vec3 sun_direction(float elevation_deg, float azimuth_deg) {
  const float e = glm::radians(elevation_deg), a = glm::radians(azimuth_deg);
  return {std::cos(e) * std::sin(a), std::sin(e), -std::cos(e) * std::cos(a)};
}

struct LightFit {
  mat4 view{1.0f};        // world -> light space: rotation only, origin at the world origin
  mat4 projection{1.0f};  // orthographic, [left, right] x [bottom, top] x [near, far]
  mat4 view_projection{1.0f};
  vec3 to_sun{0.0f, 1.0f, 0.0f};
  int resolution = 0;        // the shadow map's width and height in texels
  float texel_world = 0.0f;  // a texel's side in world units
  float depth_range = 0.0f;  // far - near, world units: window depth 0..1 spans it
  vec2 light_center{0.0f};   // the map's centre in light space (x, y); snapped: whole texels
  float radius = 0.0f;       // half the map's side in world units
  vec3 sphere_center{0.0f};  // the world sphere the map covers (radius `radius`)
};

// The angle (radians) by which the sun may turn before a map fitted for it is a
// texel off anywhere in its sphere: a texel over the sphere's diameter.
inline float texel_angle(const LightFit& fit) { return fit.texel_world / std::max(2.0f * fit.radius, 1e-30f); }

// True when a map drawn with `drawn` still serves `wanted`: the same sphere and
// resolution, and a sun within texel_angle(drawn) of the drawn one.
inline bool map_still_serves(const LightFit& drawn, const LightFit& wanted) {
  if (drawn.resolution != wanted.resolution || drawn.radius != wanted.radius ||
      drawn.sphere_center != wanted.sphere_center)
    return false;
  const float cosine = glm::dot(drawn.to_sun, wanted.to_sun);
  return cosine >= std::cos(texel_angle(drawn));
}

struct LightFitOptions {
  int resolution = 2048;  // shadow map texels per side, 16..16384
  bool snap = true;       // snap the centre to whole texels (off only to show the shimmer)
  // Extra depth on both ends, as a fraction of the covered sphere's diameter:
  // keeps receivers on the slice's boundary off the far plane.
  float depth_margin = 0.01f;
};

namespace detail {

inline mat4 light_rotation(const vec3& to_sun) {
  // Any up not parallel to the light; +z when the sun is near the zenith.
  const vec3 up = std::abs(to_sun.y) > 0.99f ? vec3(0.0f, 0.0f, -1.0f) : vec3(0.0f, 1.0f, 0.0f);
  return glm::lookAtRH(vec3(0.0f), -to_sun, up);
}

inline Result<void> check(const vec3& to_sun, const LightFitOptions& options) {
  if (!is_finite(to_sun) || std::abs(glm::length(to_sun) - 1.0f) > 1e-3f)
    return make_error("sun direction", "not a finite unit vector");
  if (options.resolution < 16 || options.resolution > 16384)
    return make_error("shadow map resolution " + std::to_string(options.resolution), "expected 16..16384 texels");
  if (!(options.depth_margin >= 0.0f)) return make_error("depth margin", "negative or NaN");
  return {};
}

// The fit around a world-space sphere; `casters` (may be empty) extends the near
// plane towards the sun so that casters outside the sphere still shadow it.
inline LightFit fit_sphere(const Sphere& sphere, const Aabb& casters, const vec3& to_sun,
                           const LightFitOptions& options) {
  LightFit f;
  f.to_sun = to_sun;
  f.resolution = options.resolution;
  f.view = light_rotation(to_sun);
  f.radius = sphere.radius;
  f.sphere_center = sphere.center;
  f.texel_world = 2.0f * sphere.radius / float(options.resolution);
  const vec3 center = vec3(f.view * vec4(sphere.center, 1.0f));
  vec2 c(center.x, center.y);
  if (options.snap) c = glm::floor(c / f.texel_world) * f.texel_world;
  f.light_center = c;
  // Depth along the light direction is -z in light space.
  const float margin = options.depth_margin * 2.0f * sphere.radius;
  float near_depth = -center.z - sphere.radius - margin;
  const float far_depth = -center.z + sphere.radius + margin;
  if (!casters.empty())
    for (int k = 0; k < 8; ++k) {
      const vec3 corner = glm::mix(casters.min, casters.max, vec3(k & 1, (k >> 1) & 1, (k >> 2) & 1));
      near_depth = std::min(near_depth, -vec3(f.view * vec4(corner, 1.0f)).z - margin);
    }
  f.depth_range = far_depth - near_depth;
  f.projection = glm::orthoRH_NO(c.x - sphere.radius, c.x + sphere.radius, c.y - sphere.radius, c.y + sphere.radius,
                                 near_depth, far_depth);
  f.view_projection = f.projection * f.view;
  return f;
}

}  // namespace detail

// The bounding sphere of the part of `camera`'s view frustum between view depths
// `slice_near` and `slice_far` (distances along the view axis). Its radius depends
// only on the depths, camera.fov_y and camera.aspect: rotating or moving the camera
// leaves it unchanged. The centre lies on the view axis.
inline Sphere frustum_slice_sphere(const Camera& camera, float slice_near, float slice_far) {
  const float ty = std::tan(0.5f * camera.fov_y), tx = ty * camera.aspect;
  const float k2 = tx * tx + ty * ty;  // squared corner offset per unit of depth
  const float n = slice_near, f = slice_far;
  // Centre at axial distance c, equidistant from the near and far corners; when that
  // lies past the far plane the far corners' disk alone bounds the slice.
  const float c = std::min(0.5f * (f + n) * (1.0f + k2), f);
  const float r = std::sqrt(std::max((c - n) * (c - n) + n * n * k2, (f - c) * (f - c) + f * f * k2));
  return {camera.eye + camera.forward() * c, r};
}

// Fits the sun's map to the view-frustum slice [slice_near, slice_far] of `camera`,
// stabilised as described above; `casters` (world box of everything that may cast
// into the slice, may be empty) pulls the near plane towards the sun.
// Errors: a sun direction that is not a finite unit vector, a resolution outside
// 16..16384, slice depths that are not 0 < near < far, a camera with no field of view.
inline Result<LightFit> fit_sun_to_view(const Camera& camera, float slice_near, float slice_far, const vec3& to_sun,
                                        const Aabb& casters = {}, const LightFitOptions& options = {}) {
  if (auto ok = detail::check(to_sun, options); !ok) return ok.error();
  if (!(slice_near > 0.0f) || !(slice_far > slice_near) || !std::isfinite(slice_far))
    return make_error("view slice", "expected 0 < near < far, finite");
  if (!(camera.fov_y > 0.0f && camera.fov_y < kPi) || !(camera.aspect > 0.0f) || !is_finite(camera.eye) ||
      !(glm::length(camera.target - camera.eye) > 0.0f))
    return make_error("camera", "no field of view, aspect or view direction");
  return detail::fit_sphere(frustum_slice_sphere(camera, slice_near, slice_far), casters, to_sun, options);
}

// Fits the sun's map to a whole scene box (the sphere around it): fixed as long as
// the scene and the sun are, so the map can be drawn once per sun direction
// (GlShadows::update_map); the simplest choice for small scenes, and for one whose
// view slices are as large as the scene.
// Errors: an empty box, and those of fit_sun_to_view for the sun and resolution.
inline Result<LightFit> fit_sun_to_bounds(const Aabb& scene, const vec3& to_sun, const LightFitOptions& options = {}) {
  if (auto ok = detail::check(to_sun, options); !ok) return ok.error();
  if (scene.empty() || !is_finite(scene.min) || !is_finite(scene.max)) return make_error("scene bounds", "empty box");
  Sphere s = Sphere::around(scene);
  s.radius = std::max(s.radius, 1e-6f);
  return detail::fit_sphere(s, scene, to_sun, options);
}

// Where world point `p` falls in the map, in texels (0..resolution across the map,
// texel centres at half-integers), and its window depth (0 at near, 1 at far).
inline vec3 shadow_map_coordinates(const LightFit& fit, const vec3& p) {
  const vec4 clip = fit.view_projection * vec4(p, 1.0f);
  return {(clip.x * 0.5f + 0.5f) * float(fit.resolution), (clip.y * 0.5f + 0.5f) * float(fit.resolution),
          clip.z * 0.5f + 0.5f};
}

}  // namespace ictinus::shadows
