// The occlusion GL tests' box geometry: the 36 triangle corners of [0,1]^3 at attribute
// 0, which shaders/occlusion/probe.vert stretches over a box.
#pragma once

#include <ictinus/gl/objects.hpp>

#include <vector>

namespace ictinus::occlusion::test {

struct UnitCube {
  gl::Buffer vertices;
  gl::VertexArray array;
  static constexpr GLsizei kCorners = 36;

  static UnitCube create() {
    std::vector<float> corners;
    const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (const auto& f : faces)
      for (int c : {f[0], f[1], f[2], f[0], f[2], f[3]})
        corners.insert(corners.end(), {float(c & 1), float((c >> 1) & 1), float((c >> 2) & 1)});
    UnitCube cube{gl::Buffer::of<float>(corners), gl::VertexArray::create()};
    glVertexArrayVertexBuffer(cube.array.id(), 0, cube.vertices.id(), 0, 3 * sizeof(float));
    glEnableVertexArrayAttrib(cube.array.id(), 0);
    glVertexArrayAttribFormat(cube.array.id(), 0, 3, GL_FLOAT, GL_FALSE, 0);
    glVertexArrayAttribBinding(cube.array.id(), 0, 0);
    return cube;
  }
};

}  // namespace ictinus::occlusion::test
