// ictinus/cbh/gl_renderer.hpp (target ictinus::cbh_gl): the coarse buffer in video
// memory and the draw of a cut (shaders/cbh/).
//
// One vertex buffer and one index buffer hold every cluster's coarsest LOD for
// the whole life of the renderer; a frame draws the cut's ranges, one
// glDrawElements each, or all of them in one glMultiDrawElementsIndirect.
// draw() allocates nothing.
#pragma once

#include <ictinus/cbh/coarse_buffer.hpp>
#include <ictinus/cbh/hierarchy.hpp>
#include <ictinus/core/result.hpp>
#include <ictinus/gl/objects.hpp>
#include <ictinus/gl/program.hpp>

#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace ictinus::cbh {

struct DrawOptions {
  vec3 to_light{0.0f, 1.0f, 0.0f};
  bool node_colors = false;          // debug view: each draw in the colour of its first node
  bool lod_colors = false;           // debug view: pb_geometry's LOD colours (the coarsest LOD's)
  bool multi_draw_indirect = false;  // every range in one glMultiDrawElementsIndirect
};

struct DrawStats {
  std::uint64_t triangles = 0;
  std::uint64_t draw_calls = 0;
};

class GlRenderer {
 public:
  // Uploads the coarse buffer. `fragment_shader` (under the shader directories):
  // cbh/coarse.frag, or any fragment shader of the progressive buffers (it gets
  // geomorph.vert's outputs and pb_interface.h's uniforms; set its own through
  // program()). Errors: shader errors.
  // `defines`: for both stages (PB_VISIBILITY: coarse.vert writes each range's
  // visibility record, for pipeline/visibility.frag).
  static Result<GlRenderer> create(const CoarseBuffer& coarse, const char* fragment_shader = "cbh/coarse.frag",
                                   std::span<const std::pair<std::string, std::string>> defines = {});

  // Draws `ranges` into the bound framebuffer (depth test on, back faces culled).
  DrawStats draw(const mat4& view_projection, std::span<const DrawRange> ranges, const DrawOptions& options) const;

  // The whole scene's coarse geometry as one range.
  DrawRange everything() const { return {0, index_count_, root_}; }

  // The shadow map's casters: everything() in one draw call (the talk's "Shadow map
  // example"), depth only (cbh/depth.frag: no fragment work beyond the depth).
  DrawStats draw_casters(const mat4& view_projection) const;

  // The program draw() uses: for a custom fragment shader's own uniforms.
  const gl::Program& program() const { return program_; }

  // The GL buffers (a visibility buffer's resolve reads them): PbVertex, u32 indices,
  // and vec4 ambient values (0 when the coarse buffer has none).
  GLuint vertex_buffer() const { return vertices_.id(); }
  GLuint index_buffer() const { return indices_.id(); }
  GLuint ambient_buffer() const { return ambient_.id(); }

  std::size_t vertex_bytes() const { return vertices_.size(); }
  std::size_t index_bytes() const { return indices_.size(); }

 private:
  struct IndirectCommand {  // GL's DrawElementsIndirectCommand
    std::uint32_t count, instance_count, first_index;
    std::int32_t base_vertex;
    std::uint32_t base_instance;
  };

  gl::Buffer vertices_;
  gl::Buffer indices_;
  gl::Buffer ambient_;   // CoarseBuffer::ambient, when present
  gl::Buffer node_ids_;  // 0, 1, 2, ...: read per instance, offset by each draw's base instance
  gl::Buffer commands_;  // the indirect commands of one frame
  gl::VertexArray vao_;
  gl::Program program_;
  gl::Program depth_program_;  // cbh/coarse.vert + cbh/depth.frag: draw_casters
  std::uint32_t index_count_ = 0;
  std::int32_t root_ = -1;
  int lod_count_ = 1;
  std::size_t node_count_ = 0;
  mutable std::vector<IndirectCommand> scratch_;  // reserved to one command per node
};

}  // namespace ictinus::cbh
