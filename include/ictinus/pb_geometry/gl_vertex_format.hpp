// ictinus/pb_geometry/gl_vertex_format.hpp: the one vertex-array setup of
// PbVertex streams, shared by every renderer of progressive buffers (pb_geometry's
// own, the CBH's, the streamed scene's), so the 32-byte layout that
// progressive_mesh.hpp fixes is declared to GL in one place. Tier pb_geometry_gl.
#pragma once

#include <ictinus/gl/gl.hpp>

namespace ictinus::pb_geometry {

// The buffer at `binding` of `vao` holds PbVertex: its position_u (offset 0)
// feeds attribute `position_location`, its normal_v (offset 16) attribute
// `normal_location`, both as vec4. Sets the binding's stride, not its buffer.
void pb_vertex_format(GLuint vao, GLuint binding, GLuint position_location, GLuint normal_location);

// The buffer at `binding` holds one vec4 per vertex (the ambient stream: bent
// normal, AO) for attribute `location`. Sets the format, not the buffer.
void vec4_stream_format(GLuint vao, GLuint binding, GLuint location);

}  // namespace ictinus::pb_geometry
