// ictinus/core/bounds.hpp: axis-aligned boxes, bounding spheres and view frusta,
// with the culling tests every module's per-cluster loop runs.
// Runtime header: GLM only, allocates nothing, O(1) per test.
#pragma once

#include <ictinus/core/math.hpp>
#include <ictinus/core/strided_view.hpp>

#include <algorithm>
#include <array>
#include <limits>

namespace ictinus {

struct Aabb {
  // The empty box: expanding it by a point gives that point.
  vec3 min{std::numeric_limits<float>::max()};
  vec3 max{std::numeric_limits<float>::lowest()};

  bool empty() const { return min.x > max.x || min.y > max.y || min.z > max.z; }
  vec3 center() const { return 0.5f * (min + max); }
  vec3 extent() const { return max - min; }
  float diagonal() const { return empty() ? 0.0f : glm::length(extent()); }

  void expand(const vec3& p) {
    min = glm::min(min, p);
    max = glm::max(max, p);
  }
  void expand(const Aabb& b) {
    min = glm::min(min, b.min);
    max = glm::max(max, b.max);
  }
  bool contains(const vec3& p) const {
    return glm::all(glm::greaterThanEqual(p, min)) && glm::all(glm::lessThanEqual(p, max));
  }

  static Aabb of(StridedView<vec3> points) {
    Aabb box;
    for (const vec3& p : points) box.expand(p);
    return box;
  }
};

struct Sphere {
  vec3 center{0.0f};
  float radius = 0.0f;

  // The sphere around a box: not minimal, but cheap and stable under point order.
  static Sphere around(const Aabb& box) {
    if (box.empty()) return {};
    return {box.center(), 0.5f * box.diagonal()};
  }

  // A tight sphere centred on the box centre of `points`: every point is inside.
  static Sphere of(StridedView<vec3> points) {
    const Aabb box = Aabb::of(points);
    if (box.empty()) return {};
    Sphere s{box.center(), 0.0f};
    for (const vec3& p : points) s.radius = std::max(s.radius, glm::length(p - s.center));
    return s;
  }
};

// A plane n·x + d = 0 with unit normal n; positive side is "inside".
struct Plane {
  vec3 normal{0.0f, 0.0f, 1.0f};
  float d = 0.0f;
  float signed_distance(const vec3& p) const { return glm::dot(normal, p) + d; }
};

enum class Containment { kOutside, kIntersects, kInside };

// Six planes (left, right, bottom, top, near, far) whose normals point inwards.
struct Frustum {
  std::array<Plane, 6> planes;

  // Extracts the planes of clip space -w <= x, y, z <= w from a view-projection
  // matrix (Gribb & Hartmann, "Fast Extraction of Viewing Frustum Planes from the
  // World-View-Projection Matrix", 2001).
  static Frustum from_view_projection(const mat4& m) {
    const vec4 row0{m[0][0], m[1][0], m[2][0], m[3][0]};
    const vec4 row1{m[0][1], m[1][1], m[2][1], m[3][1]};
    const vec4 row2{m[0][2], m[1][2], m[2][2], m[3][2]};
    const vec4 row3{m[0][3], m[1][3], m[2][3], m[3][3]};
    const std::array<vec4, 6> raw{row3 + row0, row3 - row0, row3 + row1, row3 - row1, row3 + row2, row3 - row2};
    Frustum f;
    for (std::size_t i = 0; i < 6; ++i) {
      const float len = glm::length(vec3(raw[i]));
      f.planes[i] = {vec3(raw[i]) / len, raw[i].w / len};
    }
    return f;
  }

  Containment classify(const Sphere& s) const {
    Containment result = Containment::kInside;
    for (const Plane& p : planes) {
      const float d = p.signed_distance(s.center);
      if (d < -s.radius) return Containment::kOutside;
      if (d < s.radius) result = Containment::kIntersects;
    }
    return result;
  }

  // Conservative: may report kIntersects for a box just outside a frustum corner,
  // never kOutside for a box that is partly inside.
  Containment classify(const Aabb& b) const {
    Containment result = Containment::kInside;
    for (const Plane& p : planes) {
      // The box corners farthest along and against the plane normal.
      const vec3 positive = glm::mix(b.min, b.max, glm::step(vec3(0.0f), p.normal));
      const vec3 negative = glm::mix(b.max, b.min, glm::step(vec3(0.0f), p.normal));
      if (p.signed_distance(positive) < 0.0f) return Containment::kOutside;
      if (p.signed_distance(negative) < 0.0f) result = Containment::kIntersects;
    }
    return result;
  }

  bool visible(const Sphere& s) const { return classify(s) != Containment::kOutside; }
  bool visible(const Aabb& b) const { return classify(b) != Containment::kOutside; }
};

}  // namespace ictinus
