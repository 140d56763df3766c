// The PbVertex vertex-array setup: see include/ictinus/pb_geometry/gl_vertex_format.hpp.
#include <ictinus/pb_geometry/gl_vertex_format.hpp>
#include <ictinus/pb_geometry/progressive_mesh.hpp>

#include <cstddef>

namespace ictinus::pb_geometry {
namespace {

void vec4_attribute(GLuint vao, GLuint binding, GLuint location, GLuint offset) {
  glEnableVertexArrayAttrib(vao, location);
  glVertexArrayAttribFormat(vao, location, 4, GL_FLOAT, GL_FALSE, offset);
  glVertexArrayAttribBinding(vao, location, binding);
}

}  // namespace

void pb_vertex_format(GLuint vao, GLuint binding, GLuint position_location, GLuint normal_location) {
  vec4_attribute(vao, binding, position_location, GLuint(offsetof(PbVertex, position)));
  vec4_attribute(vao, binding, normal_location, GLuint(offsetof(PbVertex, normal)));
}

void vec4_stream_format(GLuint vao, GLuint binding, GLuint location) { vec4_attribute(vao, binding, location, 0); }

}  // namespace ictinus::pb_geometry
