// ictinus/core/camera.hpp: a perspective look-at camera and the two interactive
// controllers samples use (fly and orbit). Runtime header: GLM only.
//
// Conventions: right-handed world, +y up, OpenGL clip space (z in [-1, 1]),
// angles in radians unless a name says _deg.
#pragma once

#include <ictinus/core/bounds.hpp>
#include <ictinus/core/math.hpp>

#include <algorithm>

namespace ictinus {

struct Camera {
  vec3 eye{0.0f, 0.0f, 3.0f};
  vec3 target{0.0f};
  vec3 up{0.0f, 1.0f, 0.0f};
  float fov_y = glm::radians(45.0f);  // full vertical field of view
  float aspect = 16.0f / 9.0f;        // width / height
  float z_near = 0.01f;
  float z_far = 100.0f;

  vec3 forward() const { return glm::normalize(target - eye); }
  // `up`, or where the view looks along it (straight down onto a target, or up)
  // the world axis most across the view, so the view never degenerates.
  vec3 view_up() const {
    const vec3 f = target - eye, side = glm::cross(f, up);
    if (glm::dot(side, side) > 1e-12f * glm::dot(f, f) * glm::dot(up, up)) return up;
    const vec3 a = glm::abs(f);
    // Looking down +y's line, -z is the image's up (+x to the right, a map's north up).
    return a.z <= a.x && a.z <= a.y ? vec3(0, 0, -1) : a.x <= a.y ? vec3(1, 0, 0) : vec3(0, 1, 0);
  }
  mat4 view() const { return glm::lookAtRH(eye, target, view_up()); }
  mat4 projection() const { return glm::perspectiveRH_NO(fov_y, aspect, z_near, z_far); }
  mat4 view_projection() const { return projection() * view(); }
  Frustum frustum() const { return Frustum::from_view_projection(view_projection()); }

  // Near and far planes that hold `scene` with margin, keeping depth precision:
  // far just past the sphere, near a fixed fraction of far (or of the distance
  // to the sphere when the eye is outside it).
  void fit_depth_range(const Sphere& scene) {
    const float distance = glm::length(scene.center - eye);
    z_far = std::max(distance + scene.radius * 1.01f, 1e-3f);
    z_near = std::max({distance - scene.radius * 1.01f, z_far * 1e-4f, 1e-5f});
  }

  // A camera looking at the whole sphere from direction `from_direction`
  // (pointing from the centre to the eye), the sphere filling the view height.
  static Camera framing(const Sphere& s, float fov_y, float aspect, vec3 from_direction = {0.3f, 0.35f, 1.0f}) {
    Camera c;
    c.fov_y = fov_y;
    c.aspect = aspect;
    const float fov = std::min(fov_y, 2.0f * std::atan(std::tan(fov_y * 0.5f) * aspect));
    const float distance = std::max(s.radius, 1e-6f) / std::sin(fov * 0.5f);
    c.target = s.center;
    c.eye = s.center + glm::normalize(from_direction) * distance;
    c.fit_depth_range(s);
    return c;
  }
};

// Orbit: the eye on a sphere around a target, yaw about +y, pitch clamped short of the poles.
struct OrbitController {
  vec3 target{0.0f};
  float distance = 3.0f;
  float yaw = 0.0f;
  float pitch = 0.3f;

  void rotate(float d_yaw, float d_pitch) {
    yaw += d_yaw;
    pitch = std::clamp(pitch + d_pitch, -1.55f, 1.55f);
  }
  void zoom(float factor) { distance = std::max(distance * factor, 1e-6f); }
  vec3 eye() const {
    return target + distance * vec3(std::cos(pitch) * std::sin(yaw), std::sin(pitch), std::cos(pitch) * std::cos(yaw));
  }
  void apply(Camera& c) const {
    c.eye = eye();
    c.target = target;
  }
  static OrbitController looking_at(const Camera& c) {
    OrbitController o;
    o.target = c.target;
    const vec3 d = c.eye - c.target;
    o.distance = glm::length(d);
    o.pitch = std::asin(std::clamp(d.y / std::max(o.distance, 1e-12f), -1.0f, 1.0f));
    o.yaw = std::atan2(d.x, d.z);
    return o;
  }
};

// Fly: a position and a view direction from yaw/pitch; moves in the view's frame.
struct FlyController {
  vec3 position{0.0f, 0.0f, 3.0f};
  float yaw = 0.0f;  // 0 looks along -z
  float pitch = 0.0f;

  vec3 forward() const { return {-std::cos(pitch) * std::sin(yaw), std::sin(pitch), -std::cos(pitch) * std::cos(yaw)}; }
  void rotate(float d_yaw, float d_pitch) {
    yaw += d_yaw;
    pitch = std::clamp(pitch + d_pitch, -1.55f, 1.55f);
  }
  // `local` is (right, up, forward) distance in the view's frame.
  void move(const vec3& local) {
    const vec3 f = forward();
    const vec3 r = glm::normalize(glm::cross(f, vec3(0.0f, 1.0f, 0.0f)));
    position += r * local.x + vec3(0.0f, 1.0f, 0.0f) * local.y + f * local.z;
  }
  void apply(Camera& c) const {
    c.eye = position;
    c.target = position + forward();
  }
  static FlyController looking_at(const Camera& c) {
    FlyController f;
    f.position = c.eye;
    const vec3 d = c.forward();
    f.pitch = std::asin(std::clamp(d.y, -1.0f, 1.0f));
    f.yaw = std::atan2(-d.x, -d.z);
    return f;
  }
};

}  // namespace ictinus
