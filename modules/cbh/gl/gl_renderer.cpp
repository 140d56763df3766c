// cbh_gl: the coarse buffer in video memory and the draw of a cut.
#include <ictinus/cbh/gl_renderer.hpp>

#include <ictinus/cbh/cbh_interface.h>
#include <ictinus/pb_geometry/pb_interface.h>
#include <ictinus/pb_geometry/gl_vertex_format.hpp>

#include <numeric>

// One fragment shader serves both buffers: the shared uniforms must agree.
static_assert(PB_OUT_AMBIENT == 5, "shaders/cbh/coarse.vert writes the ambient at location 5");
static_assert(CBH_UNIFORM_VIEW_PROJECTION == PB_UNIFORM_VIEW_PROJECTION &&
              CBH_UNIFORM_LOD_COUNT == PB_UNIFORM_LOD_COUNT &&
              CBH_UNIFORM_LIGHT_DIRECTION == PB_UNIFORM_LIGHT_DIRECTION &&
              CBH_UNIFORM_VIEW_MODE == PB_UNIFORM_VIEW_MODE && CBH_MODE_LIT == PB_MODE_LIT &&
              CBH_MODE_LOD == PB_MODE_LOD && CBH_UNIFORM_FIRST_RECORD == PB_UNIFORM_FIRST_RECORD &&
              CBH_OUT_RECORD == PB_OUT_RECORD);

namespace ictinus::cbh {

Result<GlRenderer> GlRenderer::create(const CoarseBuffer& coarse, const char* fragment_shader,
                                      std::span<const std::pair<std::string, std::string>> defines) {
  GlRenderer r;
  r.lod_count_ = coarse.lod_count;
  r.index_count_ = static_cast<std::uint32_t>(coarse.indices.size());
  r.root_ = coarse.tree.root;
  r.node_count_ = coarse.tree.nodes.size();
  // Empty GL buffers are legal but not bindable as vertex sources everywhere: keep one element.
  const pb_geometry::PbVertex none{};
  r.vertices_ = coarse.vertices.empty() ? gl::Buffer::of<pb_geometry::PbVertex>({&none, 1})
                                        : gl::Buffer::of<pb_geometry::PbVertex>(coarse.vertices);
  const std::uint32_t zero = 0;
  r.indices_ = coarse.indices.empty() ? gl::Buffer::of<std::uint32_t>({&zero, 1})
                                      : gl::Buffer::of<std::uint32_t>(coarse.indices);
  std::vector<std::uint32_t> ids(std::max<std::size_t>(r.node_count_, 1));
  std::iota(ids.begin(), ids.end(), 0u);
  r.node_ids_ = gl::Buffer::of<std::uint32_t>(ids);
  r.scratch_.resize(ids.size());  // also the capacity draw() fills without allocating
  r.commands_ = gl::Buffer::of<IndirectCommand>(r.scratch_, GL_DYNAMIC_STORAGE_BIT);

  r.vao_ = gl::VertexArray::create();
  const GLuint vao = r.vao_.id();
  glVertexArrayVertexBuffer(vao, CBH_BINDING_VERTICES, r.vertices_.id(), 0, sizeof(pb_geometry::PbVertex));
  pb_geometry::pb_vertex_format(vao, CBH_BINDING_VERTICES, CBH_ATTRIB_POSITION_U, CBH_ATTRIB_NORMAL_V);
  glVertexArrayVertexBuffer(vao, CBH_BINDING_NODES, r.node_ids_.id(), 0, sizeof(std::uint32_t));
  glVertexArrayBindingDivisor(vao, CBH_BINDING_NODES, 1);
  glEnableVertexArrayAttrib(vao, CBH_ATTRIB_NODE);
  glVertexArrayAttribIFormat(vao, CBH_ATTRIB_NODE, 1, GL_UNSIGNED_INT, 0);
  glVertexArrayAttribBinding(vao, CBH_ATTRIB_NODE, CBH_BINDING_NODES);
  if (!coarse.ambient.empty()) {
    r.ambient_ = gl::Buffer::of<vec4>(coarse.ambient);
    glVertexArrayVertexBuffer(vao, CBH_BINDING_AMBIENT, r.ambient_.id(), 0, sizeof(vec4));
    pb_geometry::vec4_stream_format(vao, CBH_BINDING_AMBIENT, CBH_ATTRIB_AMBIENT);
  }
  glVertexArrayElementBuffer(vao, r.indices_.id());

  const gl::ShaderStage stages[] = {{GL_VERTEX_SHADER, "cbh/coarse.vert"}, {GL_FRAGMENT_SHADER, fragment_shader}};
  auto program = gl::Program::load(stages, defines);
  if (!program) return program.error();
  r.program_ = std::move(*program);
  const gl::ShaderStage depth_stages[] = {{GL_VERTEX_SHADER, "cbh/coarse.vert"},
                                          {GL_FRAGMENT_SHADER, "cbh/depth.frag"}};
  auto depth = gl::Program::load(depth_stages);
  if (!depth) return depth.error();
  r.depth_program_ = std::move(*depth);
  return r;
}

DrawStats GlRenderer::draw_casters(const mat4& view_projection) const {
  glEnable(GL_DEPTH_TEST);
  glEnable(GL_CULL_FACE);
  depth_program_.set(CBH_UNIFORM_VIEW_PROJECTION, view_projection);
  depth_program_.use();
  glBindVertexArray(vao_.id());
  glDrawElementsInstancedBaseInstance(GL_TRIANGLES, static_cast<GLsizei>(index_count_), GL_UNSIGNED_INT, nullptr, 1,
                                      static_cast<GLuint>(std::max(root_, 0)));
  return {.triangles = index_count_ / 3, .draw_calls = 1};
}

DrawStats GlRenderer::draw(const mat4& view_projection, std::span<const DrawRange> ranges,
                           const DrawOptions& options) const {
  DrawStats stats;
  if (ranges.empty()) return stats;
  glEnable(GL_DEPTH_TEST);
  glEnable(GL_CULL_FACE);
  program_.set(CBH_UNIFORM_VIEW_PROJECTION, view_projection);
  program_.set(CBH_UNIFORM_LIGHT_DIRECTION, options.to_light);
  program_.set(CBH_UNIFORM_LOD_COUNT, lod_count_);
  program_.set(CBH_UNIFORM_VIEW_MODE, options.node_colors  ? CBH_MODE_NODES
                                      : options.lod_colors ? CBH_MODE_LOD
                                                           : CBH_MODE_LIT);
  program_.use();
  glBindVertexArray(vao_.id());
  for (const DrawRange& range : ranges) stats.triangles += range.index_count / 3;

  if (options.multi_draw_indirect) {
    scratch_.clear();
    for (const DrawRange& range : ranges)
      scratch_.push_back({range.index_count, 1, range.first_index, 0, static_cast<std::uint32_t>(range.node)});
    glNamedBufferSubData(commands_.id(), 0, static_cast<GLsizeiptr>(scratch_.size() * sizeof(IndirectCommand)),
                         scratch_.data());
    glBindBuffer(GL_DRAW_INDIRECT_BUFFER, commands_.id());
    glMultiDrawElementsIndirect(GL_TRIANGLES, GL_UNSIGNED_INT, nullptr, static_cast<GLsizei>(scratch_.size()), 0);
    glBindBuffer(GL_DRAW_INDIRECT_BUFFER, 0);
    stats.draw_calls = 1;
    return stats;
  }
  for (const DrawRange& range : ranges) {
    glDrawElementsInstancedBaseInstance(
        GL_TRIANGLES, static_cast<GLsizei>(range.index_count), GL_UNSIGNED_INT,
        reinterpret_cast<const void*>(std::uintptr_t{range.first_index} * sizeof(std::uint32_t)), 1,
        static_cast<GLuint>(range.node));
    ++stats.draw_calls;
  }
  return stats;
}

}  // namespace ictinus::cbh
