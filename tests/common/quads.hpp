// Hand-built analytic scenes for tests: quads appended to a mesh.
#pragma once

#include <ictinus/core/mesh.hpp>

namespace ictinus::test_geometry {

// Appends the quad a, b, c, d (counter-clockwise seen from the side `n` points to).
inline void add_quad(Mesh& m, vec3 a, vec3 b, vec3 c, vec3 d, vec3 n) {
  const auto base = std::uint32_t(m.positions.size());
  for (const vec3& p : {a, b, c, d}) {
    m.positions.push_back(p);
    m.normals.push_back(n);
  }
  m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
}

}  // namespace ictinus::test_geometry
