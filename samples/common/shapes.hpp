// samples/common/shapes.hpp: the analytic shapes the occlusion and shadows samples
// build their scenes from (cube, cylinder, sphere, ground square, a loaded mesh),
// gathered into one vertex and one index buffer, and objects that place them.
// Header-only; what a sample draws them with stays the sample's.
#pragma once

#include <ictinus/core/bounds.hpp>
#include <ictinus/core/math.hpp>
#include <ictinus/core/mesh.hpp>
#include <ictinus/gl/gl.hpp>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

namespace ictinus::samples {

struct ShapeVertex {
  vec3 position;
  vec3 normal;
};

// A shape's index range in the shared buffers, and its local box.
struct Shape {
  GLsizei first = 0;
  GLsizei count = 0;
  GLint base_vertex = 0;
  Aabb box;
};

// One object: a shape placed by `model` (translation and positive scale).
struct PlacedShape {
  const Shape* shape = nullptr;
  mat4 model{1.0f};
  vec3 albedo{0.8f};
  int id = 0;  // the sample's own (the shadows sample writes it into its G-buffer)

  // The world box: the shape's box corners, transformed.
  Aabb world_box() const {
    Aabb b;
    for (int c = 0; c < 8; ++c)
      b.expand(
          vec3(model * vec4(glm::mix(shape->box.min, shape->box.max, vec3(c & 1, (c >> 1) & 1, (c >> 2) & 1)), 1.0f)));
    return b;
  }
};

inline mat4 place(const vec3& offset, const vec3& scale) {
  return glm::scale(glm::translate(mat4(1.0f), offset), scale);
}

// Shapes appended to one vertex and one index buffer, counter-clockwise outside.
class ShapeBuilder {
 public:
  Shape add(const std::vector<ShapeVertex>& v, const std::vector<std::uint32_t>& i) {
    Shape s{GLsizei(indices_.size()), GLsizei(i.size()), GLint(vertices_.size()), {}};
    for (const ShapeVertex& x : v) s.box.expand(x.position);
    vertices_.insert(vertices_.end(), v.begin(), v.end());
    indices_.insert(indices_.end(), i.begin(), i.end());
    return s;
  }

  // The unit cube [0,1]^3, flat-shaded.
  Shape add_cube() {
    std::vector<ShapeVertex> v;
    std::vector<std::uint32_t> i;
    for (int axis = 0; axis < 3; ++axis)
      for (int side = 0; side < 2; ++side) {
        vec3 n(0.0f);
        n[axis] = side ? 1.0f : -1.0f;
        const int u = (axis + 1) % 3, w = (axis + 2) % 3;
        const auto base = std::uint32_t(v.size());
        for (int c = 0; c < 4; ++c) {
          vec3 p(0.0f);
          p[axis] = float(side);
          p[u] = float(c & 1);
          p[w] = float(c >> 1);
          v.push_back({p, n});
        }
        if (side)
          i.insert(i.end(), {base, base + 1, base + 3, base, base + 3, base + 2});
        else
          i.insert(i.end(), {base, base + 3, base + 1, base, base + 2, base + 3});
      }
    return add(v, i);
  }

  // A cylinder of radius 1 from y = 0 to 1 around the y axis, with caps.
  Shape add_cylinder(int segments) {
    std::vector<ShapeVertex> v;
    std::vector<std::uint32_t> i;
    for (int s = 0; s <= segments; ++s) {
      const float a = 2.0f * std::numbers::pi_v<float> * float(s) / float(segments);
      const vec3 n(std::cos(a), 0.0f, -std::sin(a));
      v.push_back({n, n});
      v.push_back({n + vec3(0, 1, 0), n});
    }
    for (std::uint32_t s = 0; s < std::uint32_t(segments); ++s)
      i.insert(i.end(), {2 * s, 2 * s + 2, 2 * s + 1, 2 * s + 1, 2 * s + 2, 2 * s + 3});
    for (int cap = 0; cap < 2; ++cap) {
      const vec3 n(0.0f, cap ? 1.0f : -1.0f, 0.0f);
      const auto centre = std::uint32_t(v.size());
      v.push_back({vec3(0.0f, float(cap), 0.0f), n});
      for (int s = 0; s <= segments; ++s) {
        const float a = 2.0f * std::numbers::pi_v<float> * float(s) / float(segments);
        v.push_back({vec3(std::cos(a), float(cap), -std::sin(a)), n});
      }
      for (std::uint32_t s = 0; s < std::uint32_t(segments); ++s)
        if (cap)
          i.insert(i.end(), {centre, centre + 1 + s, centre + 2 + s});
        else
          i.insert(i.end(), {centre, centre + 2 + s, centre + 1 + s});
    }
    return add(v, i);
  }

  // A UV sphere of radius 1 at the origin.
  Shape add_sphere(int slices, int stacks) {
    std::vector<ShapeVertex> v;
    std::vector<std::uint32_t> i;
    for (int t = 0; t <= stacks; ++t)
      for (int s = 0; s <= slices; ++s) {
        const float theta = std::numbers::pi_v<float> * float(t) / float(stacks);
        const float phi = 2.0f * std::numbers::pi_v<float> * float(s) / float(slices);
        const vec3 n(std::sin(theta) * std::cos(phi), std::cos(theta), -std::sin(theta) * std::sin(phi));
        v.push_back({n, n});
      }
    const auto row = std::uint32_t(slices + 1);
    for (std::uint32_t t = 0; t < std::uint32_t(stacks); ++t)
      for (std::uint32_t s = 0; s < std::uint32_t(slices); ++s) {
        const std::uint32_t a = t * row + s, c = a + row;
        i.insert(i.end(), {a, c, a + 1, a + 1, c, c + 1});
      }
    return add(v, i);
  }

  // The square [-1,1] x [-1,1] at y = 0, facing +y.
  Shape add_ground() {
    const vec3 n(0, 1, 0);
    return add({{{-1, 0, -1}, n}, {{1, 0, -1}, n}, {{1, 0, 1}, n}, {{-1, 0, 1}, n}}, {0, 2, 1, 0, 3, 2});
  }

  // A mesh as it is (its normals, else +y).
  Shape add_mesh(const Mesh& mesh) {
    std::vector<ShapeVertex> v(mesh.vertex_count());
    for (std::size_t k = 0; k < v.size(); ++k)
      v[k] = {mesh.positions[k], mesh.normals.empty() ? vec3(0, 1, 0) : mesh.normals[k]};
    return add(v, mesh.indices);
  }

  const std::vector<ShapeVertex>& vertices() const { return vertices_; }
  const std::vector<std::uint32_t>& indices() const { return indices_; }

 private:
  std::vector<ShapeVertex> vertices_;
  std::vector<std::uint32_t> indices_;
};

}  // namespace ictinus::samples
