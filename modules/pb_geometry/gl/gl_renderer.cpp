// pb_geometry_gl: upload of a ProgressiveMesh and the per-frame LOD selection
// and draw (Sander & Mitchell 2005, "Runtime": per cluster the static buffer of
// its band, geomorphed per vertex in the vertex shader).
#include <ictinus/pb_geometry/gl_renderer.hpp>

#include <ictinus/pb_geometry/pb_interface.h>
#include <ictinus/pb_geometry/gl_vertex_format.hpp>

#include <numeric>

static_assert(sizeof(ictinus::pb_geometry::PbVertex) == PB_VERTEX_BYTES);

namespace ictinus::pb_geometry {

Result<GlRenderer> GlRenderer::create(const ProgressiveMesh& mesh, ParentSource source, const char* fragment_shader) {
  if (mesh.lod_count < 1 || mesh.lod_count > kMaxLods)
    return Error{"progressive mesh: " + std::to_string(mesh.lod_count) + " LODs, the renderer draws 1 to " +
                 std::to_string(kMaxLods)};
  GlRenderer r;
  r.source_ = source;
  r.lod_count_ = mesh.lod_count;

  std::vector<PbVertex> fine, coarse;
  std::vector<std::uint32_t> parents, indices;
  std::vector<vec4> fine_ambient, coarse_ambient;
  // The ambient stream only if every cluster LOD has one (a build either has it or not).
  bool ambient = !mesh.clusters.empty();
  for (const Cluster& cluster : mesh.clusters)
    for (const ClusterLod& l : cluster.lods) ambient = ambient && l.ambient.size() == l.fine.size();
  r.clusters_.reserve(mesh.clusters.size());
  for (const Cluster& cluster : mesh.clusters) {
    ClusterDraw draw;
    draw.bounds = cluster.bounds;
    for (int lod = 0; lod < mesh.lod_count; ++lod) {
      const ClusterLod& l = cluster.lods[lod];
      draw.lods[lod] = {static_cast<std::int32_t>(fine.size()), static_cast<std::uint32_t>(indices.size()),
                        static_cast<std::uint32_t>(l.indices.size())};
      fine.insert(fine.end(), l.fine.begin(), l.fine.end());
      coarse.insert(coarse.end(), l.coarse.begin(), l.coarse.end());
      indices.insert(indices.end(), l.indices.begin(), l.indices.end());
      if (ambient) {
        fine_ambient.insert(fine_ambient.end(), l.ambient.begin(), l.ambient.end());
        coarse_ambient.insert(coarse_ambient.end(), l.ambient_coarse.begin(), l.ambient_coarse.end());
      }
    }
    // Parent indices become global once every LOD of the cluster has its base vertex.
    for (int lod = 0; lod < mesh.lod_count; ++lod) {
      const int parent_lod = std::min(lod + 1, mesh.lod_count - 1);
      const auto base = static_cast<std::uint32_t>(draw.lods[parent_lod].base_vertex);
      for (std::uint32_t p : cluster.lods[lod].parent) parents.push_back(base + p);
    }
    r.clusters_.push_back(draw);
  }
  r.all_.resize(r.clusters_.size());
  std::iota(r.all_.begin(), r.all_.end(), 0u);

  r.fine_ = gl::Buffer::of<PbVertex>(fine);
  r.indices_ = gl::Buffer::of<std::uint32_t>(indices);
  r.index_bytes_ = r.indices_.size();
  r.vao_ = gl::VertexArray::create();
  const GLuint vao = r.vao_.id();
  glVertexArrayVertexBuffer(vao, PB_BINDING_FINE, r.fine_.id(), 0, sizeof(PbVertex));
  pb_vertex_format(vao, PB_BINDING_FINE, PB_ATTRIB_FINE_POSITION_U, PB_ATTRIB_FINE_NORMAL_V);
  glVertexArrayElementBuffer(vao, r.indices_.id());

  const char* vertex_shader = nullptr;
  if (source == ParentSource::kCoarseBuffer) {
    r.parents_ = gl::Buffer::of<PbVertex>(coarse);
    glVertexArrayVertexBuffer(vao, PB_BINDING_COARSE, r.parents_.id(), 0, sizeof(PbVertex));
    pb_vertex_format(vao, PB_BINDING_COARSE, PB_ATTRIB_COARSE_POSITION_U, PB_ATTRIB_COARSE_NORMAL_V);
    vertex_shader = "pb_geometry/geomorph.vert";
  } else {
    r.parents_ = gl::Buffer::of<std::uint32_t>(parents);
    glVertexArrayVertexBuffer(vao, PB_BINDING_COARSE, r.parents_.id(), 0, sizeof(std::uint32_t));
    glEnableVertexArrayAttrib(vao, PB_ATTRIB_PARENT_INDEX);
    glVertexArrayAttribIFormat(vao, PB_ATTRIB_PARENT_INDEX, 1, GL_UNSIGNED_INT, 0);
    glVertexArrayAttribBinding(vao, PB_ATTRIB_PARENT_INDEX, PB_BINDING_COARSE);
    vertex_shader = "pb_geometry/geomorph_parent_index.vert";
  }
  if (ambient) {
    r.fine_ambient_ = gl::Buffer::of<vec4>(fine_ambient);
    glVertexArrayVertexBuffer(vao, PB_BINDING_FINE_AMBIENT, r.fine_ambient_.id(), 0, sizeof(vec4));
    vec4_stream_format(vao, PB_BINDING_FINE_AMBIENT, PB_ATTRIB_FINE_AMBIENT);
    if (source == ParentSource::kCoarseBuffer) {
      r.coarse_ambient_ = gl::Buffer::of<vec4>(coarse_ambient);
      glVertexArrayVertexBuffer(vao, PB_BINDING_COARSE_AMBIENT, r.coarse_ambient_.id(), 0, sizeof(vec4));
      vec4_stream_format(vao, PB_BINDING_COARSE_AMBIENT, PB_ATTRIB_COARSE_AMBIENT);
    }
  }
  r.vertex_bytes_ = r.fine_.size() + r.parents_.size() + r.fine_ambient_.size() + r.coarse_ambient_.size();

  const gl::ShaderStage stages[] = {{GL_VERTEX_SHADER, vertex_shader}, {GL_FRAGMENT_SHADER, fragment_shader}};
  auto program = gl::Program::load(stages);
  if (!program) return program.error();
  r.program_ = std::move(*program);
  const gl::ShaderStage backface_stages[] = {{GL_VERTEX_SHADER, vertex_shader},
                                             {GL_GEOMETRY_SHADER, "pb_geometry/backfaces.geom"},
                                             {GL_FRAGMENT_SHADER, "pb_geometry/shade.frag"}};
  const std::pair<std::string, std::string> backface_defines[] = {{"BACKFACES_VIEW", "1"}};
  auto backfaces = gl::Program::load(backface_stages, backface_defines);
  if (!backfaces) return backfaces.error();
  r.backfaces_program_ = std::move(*backfaces);
  return r;
}

DrawStats GlRenderer::draw(const Camera& camera, const DrawOptions& options,
                           std::span<const std::uint32_t> clusters) const {
  LodBands bands = options.bands;
  bands.lod_count = lod_count_;
  const Frustum frustum = camera.frustum();
  const bool backfaces = options.view == ViewMode::kBackfaces;

  glEnable(GL_DEPTH_TEST);
  // The backfaces view decides facing itself (shaders/common/facing.glsl): no culling.
  if (backfaces)
    glDisable(GL_CULL_FACE);
  else
    glEnable(GL_CULL_FACE);
  glPolygonMode(GL_FRONT_AND_BACK, options.wireframe ? GL_LINE : GL_FILL);

  const gl::Program& p = backfaces ? backfaces_program_ : program_;
  p.set(PB_UNIFORM_VIEW_PROJECTION, camera.view_projection());
  p.set(PB_UNIFORM_EYE, camera.eye);
  p.set(PB_UNIFORM_LOD_COUNT, lod_count_);
  p.set(PB_UNIFORM_LIGHT_DIRECTION, options.to_light);
  p.set(PB_UNIFORM_VIEW_MODE, options.view == ViewMode::kLod ? PB_MODE_LOD : PB_MODE_LIT);
  p.use();
  glBindVertexArray(vao_.id());
  if (source_ == ParentSource::kParentIndex) {
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, PB_STORAGE_FINE_VERTICES, fine_.id());
    if (fine_ambient_) glBindBufferBase(GL_SHADER_STORAGE_BUFFER, PB_STORAGE_FINE_AMBIENT, fine_ambient_.id());
    p.set(PB_UNIFORM_HAS_AMBIENT, fine_ambient_ ? 1 : 0);
  }

  DrawStats stats;
  const bool forced = options.force_lod >= 0;
  auto submit = [&](bool count) {
    for (const std::uint32_t id : clusters) {
      const ClusterDraw& cluster = clusters_[id];
      if (options.frustum_culling && !frustum.visible(cluster.bounds)) {
        stats.culled_clusters += count;
        continue;
      }
      const int lod =
          forced ? std::min(options.force_lod, lod_count_ - 1) : bands.cluster_lod(cluster.bounds, camera.eye);
      const bool morphed = options.geomorph && (!forced || options.force_geomorph);
      const LodBands::Morph morph = morphed ? bands.morph(lod) : LodBands::Morph{0.0f, 0.0f};
      p.set(PB_UNIFORM_MORPH_START, morph.morph_start);
      p.set(PB_UNIFORM_INV_ZONE, morph.inv_zone);
      p.set(PB_UNIFORM_LOD, lod);
      if (options.before_draw.call) options.before_draw.call(options.before_draw.context, id, lod);
      const Range& range = cluster.lods[lod];
      glDrawElementsBaseVertex(GL_TRIANGLES, static_cast<GLsizei>(range.index_count), GL_UNSIGNED_INT,
                               reinterpret_cast<const void*>(std::uintptr_t{range.first_index} * sizeof(std::uint32_t)),
                               range.base_vertex);
      ++stats.draw_calls;
      if (!count) continue;
      stats.triangles += range.index_count / 3;
      ++stats.lod_histogram[lod];
    }
  };
  if (backfaces) p.set(PB_UNIFORM_BACKFACE_PASS, 0);
  submit(true);
  if (backfaces) {
    // Back faces after all front faces, pushed back by a slope-scaled offset: one
    // shows only where it is strictly nearer than every front face (a crack).
    p.set(PB_UNIFORM_BACKFACE_PASS, 1);
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(2.0f, 4.0f);
    submit(false);
    glDisable(GL_POLYGON_OFFSET_FILL);
  }
  glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
  return stats;
}

}  // namespace ictinus::pb_geometry
