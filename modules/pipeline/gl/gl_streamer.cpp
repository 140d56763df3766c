// pipeline_gl: the streamed renderer, residency-driven uploads and the never-a-hole draw.
#include <ictinus/pipeline/gl_streamer.hpp>

#include <ictinus/pb_geometry/pb_interface.h>
#include <ictinus/pb_texture/pbt_interface.h>
#include <ictinus/pb_geometry/gl_vertex_format.hpp>

#include <algorithm>
#include <chrono>
#include <numeric>
#include <thread>
#include <tuple>

namespace ictinus::pipeline {

namespace {

constexpr std::uint64_t kAmbientBytes = sizeof(vec4);
constexpr std::uint64_t kMaxPageVertices = 1u << 18;    // 8 MB per vertex stream
constexpr std::uint64_t kTexturePageBytes = 16u << 20;  // about, per texture page (at least one layer)

// GPU bytes of one layer of a texture page: albedo and normal map, RGBA8, `levels` mip levels from `side`.
std::uint64_t layer_bytes(int side, int levels) {
  std::uint64_t bytes = 0;
  for (int level = 0; level < levels; ++level) bytes += std::uint64_t(side >> level) * std::uint64_t(side >> level) * 8;
  return bytes;
}

// The elements a buffer of `n` takes in a page: an empty one still takes one, so that
// every allocation is a range of its own.
std::uint64_t extent(std::uint32_t n) { return std::max<std::uint64_t>(n, 1); }

}  // namespace

GlStreamer::GlStreamer(const streaming::Package& package, const StreamerOptions& options)
    : package_(package), options_(options) {}

GlStreamer::~GlStreamer() = default;

Result<std::unique_ptr<GlStreamer>> GlStreamer::create(const streaming::Package& package,
                                                       const StreamerOptions& options) {
  std::unique_ptr<GlStreamer> s(new GlStreamer(package, options));
  const streaming::PackageInfo& info = package.info();
  s->textured_ = options.textured && info.has_textures;
  s->options_.loader.textures = s->textured_;
  const std::size_t buffers = info.clusters.size() * std::size_t(info.lod_count);
  std::vector<std::uint64_t> system_bytes(buffers), video_bytes(buffers);
  for (std::size_t c = 0; c < info.clusters.size(); ++c)
    for (int lod = 0; lod < info.lod_count; ++lod) {
      const streaming::LodInfo& l = info.clusters[c].lods[std::size_t(lod)];
      const std::size_t b = c * std::size_t(info.lod_count) + std::size_t(lod);
      system_bytes[b] = streaming::Package::decoded_bytes(l, info.has_ambient);
      video_bytes[b] = std::uint64_t{l.vertices} * 2 * (sizeof(pb_geometry::PbVertex) + (info.has_ambient ? 16 : 0)) +
                       std::uint64_t{l.indices} * 4;
      if (s->textured_) {  // this LOD's texture and the next coarser one's; only albedo and normals go to the GPU
        const int last = std::min(lod + 1, info.lod_count - 1);
        for (int t = lod; t <= last; ++t) system_bytes[b] += package.texture_bytes(static_cast<std::uint32_t>(c), t);
        video_bytes[b] += layer_bytes(info.clusters[c].texture_size >> lod, last - lod + 1);
      }
    }
  s->system_bytes_ = system_bytes;
  s->video_bytes_ = video_bytes;
  s->residency_.reset(static_cast<std::uint32_t>(info.clusters.size()), info.lod_count, system_bytes, video_bytes,
                      options.residency);
  s->system_.resize(buffers);
  s->video_.resize(buffers);
  // Pages of about a quarter of the video budget (at most kMaxPageVertices), never
  // smaller than the largest buffer, with indices in the package's own proportion.
  std::uint64_t largest_vertices = 1, largest_indices = 3, all_vertices = 0, all_indices = 0;
  for (const streaming::ClusterInfo& c : info.clusters)
    for (const streaming::LodInfo& l : c.lods) {
      largest_vertices = std::max<std::uint64_t>(largest_vertices, l.vertices);
      largest_indices = std::max<std::uint64_t>(largest_indices, l.indices);
      all_vertices += l.vertices;
      all_indices += l.indices;
    }
  const std::uint64_t vertex_bytes = 2 * (sizeof(pb_geometry::PbVertex) + (info.has_ambient ? kAmbientBytes : 0));
  const double indices_per_vertex = all_vertices ? double(all_indices) / double(all_vertices) : 3.0;
  const std::uint64_t budget_vertices =
      options.residency.video_budget / std::uint64_t(double(vertex_bytes) + 4.0 * indices_per_vertex);
  s->page_vertices_ = std::max(largest_vertices, std::min(kMaxPageVertices, budget_vertices / 4));
  s->page_indices_ =
      std::max(largest_indices, std::uint64_t(std::ceil(double(s->page_vertices_) * indices_per_vertex * 1.1)));
  // Texture pages of at most 256 layers: draw ids stay small (PB_DRAW_ID, exact as floats).
  GLint max_layers = 1;
  glGetIntegerv(GL_MAX_ARRAY_TEXTURE_LAYERS, &max_layers);
  s->max_layers_ = static_cast<std::uint32_t>(std::clamp(max_layers, 1, 256));
  std::vector<float> ids(std::size_t(PB_DRAW_ID(0, s->max_layers_)));
  std::iota(ids.begin(), ids.end(), 0.0f);
  s->draw_ids_ = gl::Buffer::of<float>(ids);

  auto coarse = package.read_cbh();
  if (!coarse) return coarse.error();
  s->coarse_.emplace(std::move(*coarse));
  const bool atlas = s->textured_ && info.cbh_atlas_size > 0;
  auto cbh = cbh::GlRenderer::create(
      *s->coarse_, atlas ? options.textured_fragment_shader.c_str() : options.fragment_shader.c_str());
  if (!cbh) return cbh.error();
  s->cbh_.emplace(std::move(*cbh));
  if (atlas) {
    // The coarse buffer's UVs are atlas coordinates; the atlas holds each cluster's
    // coarsest texture, which is what its coarsest buffer shows at t = 0: one level.
    auto images = package.read_cbh_atlas();
    if (!images) return images.error();
    for (const bool normals : {false, true}) {
      const Image8& image = normals ? images->normal : images->albedo;
      gl::Texture t = gl::Texture::create_2d(normals ? GL_RGBA8 : GL_SRGB8_ALPHA8, image.width, image.height, 1);
      glTextureSubImage2D(t.id(), 0, 0, 0, image.width, image.height, GL_RGBA, GL_UNSIGNED_BYTE, image.pixels.data());
      t.sample_linear_clamped();
      (normals ? s->atlas_normal_ : s->atlas_albedo_) = std::move(t);
    }
    const gl::Program& p = s->cbh_->program();
    p.set(PB_UNIFORM_LOD, info.lod_count - 1);  // the atlas' one level is the coarsest LOD's texture
    p.set(PBT_UNIFORM_BLEND, int(PBT_BLEND_TWO_FETCH));
    p.set(PBT_UNIFORM_NORMAL_MAP, options.normal_map ? 1 : 0);
  }
  s->cut_.reserve(s->coarse_->tree);

  // The progressive buffers draw with pb_geometry's own geomorph shader, batched.
  const gl::ShaderStage stages[] = {
      {GL_VERTEX_SHADER, "pb_geometry/geomorph.vert"},
      {GL_FRAGMENT_SHADER, s->textured_ ? options.textured_fragment_shader : options.fragment_shader}};
  const std::pair<std::string, std::string> defines[] = {{"PB_BATCHED", "1"}};
  auto program = gl::Program::load(stages, defines);
  if (!program) return program.error();
  s->program_ = std::move(*program);
  if (s->textured_) {
    s->program_.set(PBT_UNIFORM_BLEND, options.one_fetch ? PBT_BLEND_ONE_FETCH : PBT_BLEND_TWO_FETCH);
    s->program_.set(PBT_UNIFORM_NORMAL_MAP, options.normal_map ? 1 : 0);
  }
  s->loader_ = std::make_unique<streaming::Loader>(package, s->options_.loader);
  return s;
}

void GlStreamer::receive() {
  results_.clear();
  loader_->poll(results_);
  for (streaming::LoadResult& r : results_) {
    if (r.buffers) {
      residency_.on_loaded(r.buffer);
      system_[r.buffer] = std::move(*r.buffers);
    } else {
      residency_.on_load_failed(r.buffer);
      ++load_errors_;
    }
  }
}

void GlStreamer::update(const Camera& camera, const LodBands& bands, std::span<const vec3> offsets) {
  receive();
  const streaming::PackageInfo& info = package_.info();
  LodBands b = bands;
  b.lod_count = info.lod_count;
  for (std::uint32_t c = 0; c < info.clusters.size(); ++c)
    for (const vec3& offset : offsets)
      residency_.want(c, streaming::continuous_lod(b, info.clusters[c].bounds, camera.eye - offset));
  residency_.plan(++frame_);
  for (std::uint32_t id : residency_.evicted_system()) system_[id].reset();
  for (std::uint32_t id : residency_.evicted_video()) {
    if (video_[id]) release(*video_[id]);
    video_[id].reset();
  }
  for (std::uint32_t id : residency_.loads())
    loader_->submit({.buffer = id,
                     .cluster = residency_.cluster_of(id),
                     .lod = residency_.lod_of(id),
                     .priority = residency_.priority(id)});
  for (std::uint32_t id : residency_.uploads()) {
    const streaming::LodBuffers& lod = *system_[id];
    GpuLod g = place(lod);
    const Page& page = *pages_[g.page];
    const auto upload = [](const gl::Buffer& buffer, std::uint64_t first, std::size_t stride, const auto& items) {
      glNamedBufferSubData(buffer.id(), GLintptr(first * stride), GLsizeiptr(items.size() * stride), items.data());
    };
    upload(page.fine, g.first_vertex, sizeof(pb_geometry::PbVertex), lod.fine);
    upload(page.coarse, g.first_vertex, sizeof(pb_geometry::PbVertex), lod.coarse);
    upload(page.indices, g.first_index, sizeof(std::uint32_t), lod.indices);
    if (!lod.ambient.empty() && page.ambient.id() != 0) {
      upload(page.ambient, g.first_vertex, kAmbientBytes, lod.ambient);
      upload(page.ambient_coarse, g.first_vertex, kAmbientBytes, lod.ambient_coarse);
    }
    if (textured_ && !lod.textures.empty()) place_textures(lod, g);
    video_[id].emplace(g);
  }
}

GlStreamer::GpuLod GlStreamer::place(const streaming::LodBuffers& lod) {
  GpuLod g;
  g.vertex_count = static_cast<std::uint32_t>(lod.fine.size());
  g.index_count = static_cast<std::uint32_t>(lod.indices.size());
  const auto fit = [&](Page& p) {
    const auto v = p.vertices.allocate(extent(g.vertex_count));
    if (!v) return false;
    const auto i = p.index_space.allocate(extent(g.index_count));
    if (!i) {
      p.vertices.release(*v, extent(g.vertex_count));
      return false;
    }
    g.first_vertex = static_cast<std::uint32_t>(*v);
    g.first_index = static_cast<std::uint32_t>(*i);
    return true;
  };
  for (std::uint32_t p = 0; p < pages_.size(); ++p)
    if (pages_[p] && fit(*pages_[p])) {
      g.page = p;
      return g;
    }
  // A new page, in the first free slot.
  std::uint32_t slot = 0;
  while (slot < pages_.size() && pages_[slot]) ++slot;
  if (slot == pages_.size()) pages_.emplace_back();
  Page& page = pages_[slot].emplace();
  const std::uint64_t vertices = std::max<std::uint64_t>(page_vertices_, g.vertex_count);
  const std::uint64_t indices = std::max<std::uint64_t>(page_indices_, g.index_count);
  page.vertices = streaming::RangeAllocator(vertices);
  page.index_space = streaming::RangeAllocator(indices);
  const auto storage = [](std::uint64_t bytes) { return gl::Buffer::uninitialized(bytes, GL_DYNAMIC_STORAGE_BIT); };
  page.fine = storage(vertices * sizeof(pb_geometry::PbVertex));
  page.coarse = storage(vertices * sizeof(pb_geometry::PbVertex));
  page.indices = storage(indices * sizeof(std::uint32_t));
  page.vao = gl::VertexArray::create();
  const GLuint vao = page.vao.id();
  glVertexArrayVertexBuffer(vao, PB_BINDING_FINE, page.fine.id(), 0, sizeof(pb_geometry::PbVertex));
  glVertexArrayVertexBuffer(vao, PB_BINDING_COARSE, page.coarse.id(), 0, sizeof(pb_geometry::PbVertex));
  pb_geometry::pb_vertex_format(vao, PB_BINDING_FINE, PB_ATTRIB_FINE_POSITION_U, PB_ATTRIB_FINE_NORMAL_V);
  pb_geometry::pb_vertex_format(vao, PB_BINDING_COARSE, PB_ATTRIB_COARSE_POSITION_U, PB_ATTRIB_COARSE_NORMAL_V);
  if (package_.info().has_ambient) {
    page.ambient = storage(vertices * kAmbientBytes);
    page.ambient_coarse = storage(vertices * kAmbientBytes);
    glVertexArrayVertexBuffer(vao, PB_BINDING_FINE_AMBIENT, page.ambient.id(), 0, kAmbientBytes);
    glVertexArrayVertexBuffer(vao, PB_BINDING_COARSE_AMBIENT, page.ambient_coarse.id(), 0, kAmbientBytes);
    pb_geometry::vec4_stream_format(vao, PB_BINDING_FINE_AMBIENT, PB_ATTRIB_FINE_AMBIENT);
    pb_geometry::vec4_stream_format(vao, PB_BINDING_COARSE_AMBIENT, PB_ATTRIB_COARSE_AMBIENT);
  }
  glVertexArrayVertexBuffer(vao, PB_BINDING_DRAW_LOD, draw_ids_.id(), 0, sizeof(float));
  glVertexArrayBindingDivisor(vao, PB_BINDING_DRAW_LOD, 1);
  glEnableVertexArrayAttrib(vao, PB_ATTRIB_DRAW_LOD);
  glVertexArrayAttribFormat(vao, PB_ATTRIB_DRAW_LOD, 1, GL_FLOAT, GL_FALSE, 0);
  glVertexArrayAttribBinding(vao, PB_ATTRIB_DRAW_LOD, PB_BINDING_DRAW_LOD);
  glVertexArrayElementBuffer(vao, page.indices.id());
  const bool placed = fit(page);
  (void)placed;  // a new page holds any one buffer
  g.page = slot;
  return g;
}

void GlStreamer::place_textures(const streaming::LodBuffers& lod, GpuLod& g) {
  const int side = lod.textures.front().albedo.width, levels = static_cast<int>(lod.textures.size());
  std::uint32_t slot = 0;
  const auto fits = [&](const std::optional<TexturePage>& t) {
    return t && t->side == side && t->levels == levels && !t->free_layers.empty();
  };
  while (slot < texture_pages_.size() && !fits(texture_pages_[slot])) ++slot;
  if (slot == texture_pages_.size()) {  // a new page, in the first free slot
    slot = 0;
    while (slot < texture_pages_.size() && texture_pages_[slot]) ++slot;
    if (slot == texture_pages_.size()) texture_pages_.emplace_back();
    TexturePage& t = texture_pages_[slot].emplace();
    t.side = side;
    t.levels = levels;
    t.layers = static_cast<std::uint32_t>(
        std::clamp<std::uint64_t>(kTexturePageBytes / layer_bytes(side, levels), 1, max_layers_));
    for (std::uint32_t layer = t.layers; layer-- > 0;) t.free_layers.push_back(layer);
    // Sampled as pb_texture's renderer samples its per-cluster textures.
    for (const bool normals : {false, true}) {
      gl::Texture a = gl::Texture::create_2d_array(normals ? GL_RGBA8 : GL_SRGB8_ALPHA8, side, side,
                                                   static_cast<int>(t.layers), levels);
      a.sample_linear_clamped(levels);
      (normals ? t.normal : t.albedo) = std::move(a);
    }
  }
  TexturePage& t = *texture_pages_[slot];
  g.texture_page = slot;
  g.layer = t.free_layers.back();
  t.free_layers.pop_back();
  for (int level = 0; level < levels; ++level) {
    const streaming::TextureLod& images = lod.textures[std::size_t(level)];
    for (const bool normals : {false, true}) {
      const Image8& image = normals ? images.normal : images.albedo;
      glTextureSubImage3D((normals ? t.normal : t.albedo).id(), level, 0, 0, static_cast<GLint>(g.layer), image.width,
                          image.height, 1, GL_RGBA, GL_UNSIGNED_BYTE, image.pixels.data());
    }
  }
}

std::uint32_t GlStreamer::GpuLod::draw_id(int lod) const {
  return static_cast<std::uint32_t>(PB_DRAW_ID(lod, texture_page == kNoTexture ? 0 : layer));
}

void GlStreamer::release(const GpuLod& g) {
  Page& page = *pages_[g.page];
  page.vertices.release(g.first_vertex, extent(g.vertex_count));
  page.index_space.release(g.first_index, extent(g.index_count));
  if (page.vertices.empty()) pages_[g.page].reset();  // its GL buffers go with it
  if (g.texture_page == kNoTexture) return;
  TexturePage& t = *texture_pages_[g.texture_page];
  t.free_layers.push_back(g.layer);
  if (t.free_layers.size() == t.layers) texture_pages_[g.texture_page].reset();
}

void GlStreamer::bind_textures(std::uint32_t texture_page) const {
  if (texture_page == kNoTexture) return;
  const TexturePage& t = *texture_pages_[texture_page];
  glBindTextureUnit(PBT_SAMPLER_ALBEDO, t.albedo.id());
  glBindTextureUnit(PBT_SAMPLER_NORMAL, t.normal.id());
}

StreamerFrameStats GlStreamer::draw(const Camera& camera, const LodBands& bands, std::span<const vec3> offsets,
                                    const vec3& to_light, bool lod_colors) {
  StreamerFrameStats stats;
  begin_frame();
  for (const vec3& offset : offsets) {
    for (std::uint32_t c : begin_instance(camera, bands, offset, to_light, lod_colors, stats)) queue_cluster(c, stats);
    end_instance(stats);
  }
  end_frame(stats);
  return stats;
}

void GlStreamer::begin_frame() { residency_.begin_draw(); }

void GlStreamer::end_frame(StreamerFrameStats& stats) {
  stats.residency = residency_.stats();
  stats.load_errors = std::exchange(load_errors_, 0);
}

std::span<const std::uint32_t> GlStreamer::begin_instance(const Camera& camera, const LodBands& bands,
                                                          const vec3& offset, const vec3& to_light, bool lod_colors,
                                                          StreamerFrameStats& stats) {
  const streaming::PackageInfo& info = package_.info();
  instance_.bands = bands;
  instance_.bands.lod_count = info.lod_count;
  // Each instance in its own space: the eye moves, the geometry does not.
  instance_.view_projection = camera.view_projection() * glm::translate(mat4(1.0f), offset);
  instance_.eye = camera.eye - offset;
  instance_.coarse_options = {.to_light = to_light, .lod_colors = lod_colors, .multi_draw_indirect = true};
  const Frustum frustum = Frustum::from_view_projection(instance_.view_projection);
  cbh::select_cut(coarse_->tree, frustum, instance_.bands, instance_.eye, cut_);
  bind_atlas();
  const cbh::DrawStats far = cbh_->draw(instance_.view_projection, cut_.ranges, instance_.coarse_options);
  stats.triangles += far.triangles;
  stats.draw_calls += far.draw_calls;
  stats.clusters_via_cbh += cut_.coarse_clusters;

  program_.set(PB_UNIFORM_VIEW_PROJECTION, instance_.view_projection);
  program_.set(PB_UNIFORM_EYE, instance_.eye);
  program_.set(PB_UNIFORM_LOD_COUNT, info.lod_count);
  program_.set(PB_UNIFORM_LIGHT_DIRECTION, to_light);
  program_.set(PB_UNIFORM_VIEW_MODE, lod_colors ? PB_MODE_LOD : PB_MODE_LIT);
  for (int lod = 0; lod < info.lod_count; ++lod) {
    const LodBands::Morph morph = instance_.bands.morph(lod);
    program_.set(PB_UNIFORM_MORPH_STARTS + lod, morph.morph_start);
    program_.set(PB_UNIFORM_INV_ZONES + lod, morph.inv_zone);
  }
  instance_.program_bound = false;
  return cut_.fine_clusters;
}

int GlStreamer::drawable(std::uint32_t c) {
  const int wanted = instance_.bands.cluster_lod(package_.info().clusters[c].bounds, instance_.eye);
  return residency_.drawable_lod(c, wanted);
}

void GlStreamer::bind_program() {
  if (instance_.program_bound) return;
  glEnable(GL_DEPTH_TEST);
  glEnable(GL_CULL_FACE);
  program_.use();
  instance_.program_bound = true;
}

void GlStreamer::draw_cluster(std::uint32_t c, StreamerFrameStats& stats) {
  const int lod = drawable(c);
  if (lod < 0) {
    // Unavailable: its own range of the always-resident coarse buffer, drawn now so
    // that an occlusion query around this call sees it.
    const cbh::DrawRange range[] = {
        {coarse_->cluster_first_index[c], coarse_->cluster_index_count[c], static_cast<std::int32_t>(c)}};
    bind_atlas();
    const cbh::DrawStats hole = cbh_->draw(instance_.view_projection, range, instance_.coarse_options);
    stats.triangles += hole.triangles;
    stats.draw_calls += hole.draw_calls;
    instance_.program_bound = false;
    return;
  }
  bind_program();
  const GpuLod& g = *video_[residency_.index(c, lod)];
  bind_textures(g.texture_page);  // the drawn buffer's own, also when it stands in for a finer one
  glBindVertexArray(pages_[g.page]->vao.id());
  glDrawElementsInstancedBaseVertexBaseInstance(
      GL_TRIANGLES, static_cast<GLsizei>(g.index_count), GL_UNSIGNED_INT,
      reinterpret_cast<const void*>(std::uintptr_t{g.first_index} * sizeof(std::uint32_t)), 1,
      static_cast<GLint>(g.first_vertex), g.draw_id(lod));
  stats.triangles += g.index_count / 3;
  ++stats.draw_calls;
  ++stats.clusters_streamed;
}

void GlStreamer::queue_cluster(std::uint32_t c, StreamerFrameStats& stats) {
  const int lod = drawable(c);
  if (lod < 0) {
    queued_coarse_.push_back(
        {coarse_->cluster_first_index[c], coarse_->cluster_index_count[c], static_cast<std::int32_t>(c)});
    return;
  }
  const GpuLod& g = *video_[residency_.index(c, lod)];
  const float nearest = nearest_point_distance(package_.info().clusters[c].bounds, instance_.eye);
  queue_.push_back({{g.index_count, 1, g.first_index, static_cast<std::int32_t>(g.first_vertex), g.draw_id(lod)},
                    draw_order_bucket(nearest, instance_.bands.k),
                    g.page,
                    g.texture_page});
  stats.triangles += g.index_count / 3;
  ++stats.clusters_streamed;
}

void GlStreamer::flush(StreamerFrameStats& stats) {
  if (!queue_.empty()) {
    // One multi-draw per distance bucket, page and texture page: the queue sorted by
    // them, stably (within one the caller's order holds). Near buckets first, so that
    // early depth rejection saves the farther clusters' fragment work.
    std::stable_sort(queue_.begin(), queue_.end(), [](const Queued& a, const Queued& b) {
      return std::tie(a.depth, a.page, a.texture_page) < std::tie(b.depth, b.page, b.texture_page);
    });
    commands_.clear();
    for (const Queued& q : queue_) commands_.push_back(q.command);
    const std::size_t bytes = commands_.size() * sizeof(IndirectCommand);
    if (indirect_.size() < bytes)
      indirect_ = gl::Buffer::uninitialized(std::max(bytes, 2 * indirect_.size()), GL_DYNAMIC_STORAGE_BIT);
    glNamedBufferSubData(indirect_.id(), 0, GLsizeiptr(bytes), commands_.data());
    bind_program();
    glBindBuffer(GL_DRAW_INDIRECT_BUFFER, indirect_.id());
    for (std::size_t first = 0, end = 0; first < queue_.size(); first = end) {
      const Queued& run = queue_[first];
      for (end = first + 1; end < queue_.size() && queue_[end].depth == run.depth && queue_[end].page == run.page &&
                            queue_[end].texture_page == run.texture_page;)
        ++end;
      glBindVertexArray(pages_[run.page]->vao.id());
      bind_textures(run.texture_page);
      glMultiDrawElementsIndirect(GL_TRIANGLES, GL_UNSIGNED_INT,
                                  reinterpret_cast<const void*>(first * sizeof(IndirectCommand)),
                                  static_cast<GLsizei>(end - first), 0);
      ++stats.draw_calls;
    }
    glBindBuffer(GL_DRAW_INDIRECT_BUFFER, 0);
    queue_.clear();
  }
  if (!queued_coarse_.empty()) {  // the unavailable ones, from the coarse buffer in one draw
    bind_atlas();
    const cbh::DrawStats holes = cbh_->draw(instance_.view_projection, queued_coarse_, instance_.coarse_options);
    stats.triangles += holes.triangles;
    stats.draw_calls += holes.draw_calls;
    queued_coarse_.clear();
    instance_.program_bound = false;
  }
}

void GlStreamer::end_instance(StreamerFrameStats& stats) {
  flush(stats);
  glBindVertexArray(0);
}

void GlStreamer::bind_atlas() const {
  if (!cbh_textured()) return;
  glBindTextureUnit(PBT_SAMPLER_ALBEDO, atlas_albedo_.id());
  glBindTextureUnit(PBT_SAMPLER_NORMAL, atlas_normal_.id());
}

void GlStreamer::draw_casters(const mat4& view_projection) const { cbh_->draw_casters(view_projection); }

bool GlStreamer::prefill(const Camera& camera, const LodBands& bands, std::span<const vec3> offsets,
                         double timeout_seconds) {
  const auto start = std::chrono::steady_clock::now();
  const int wanted = options_.residency.prefetch ? 2 : 3;
  for (;;) {
    update(camera, bands, offsets);
    bool ready = true;
    const auto buffers = static_cast<std::uint32_t>(system_.size());
    for (std::uint32_t id = 0; id < buffers && ready; ++id)
      ready = residency_.priority(id) < wanted || residency_.in_video(id);
    if (ready) return true;
    // Stuck: the budgets cannot hold what is wanted, and nothing is on its way.
    if (residency_.loads().empty() && residency_.uploads().empty() && residency_.loads_in_flight() == 0) return false;
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() > timeout_seconds) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

std::uint64_t GlStreamer::page_bytes() const {
  std::uint64_t bytes = 0;
  for (const std::optional<Page>& p : pages_)
    if (p)
      bytes += p->fine.size() + p->coarse.size() + p->ambient.size() + p->ambient_coarse.size() + p->indices.size();
  for (const std::optional<TexturePage>& t : texture_pages_)
    if (t) bytes += t->layers * layer_bytes(t->side, t->levels);
  return bytes;
}

streaming::LodDemand GlStreamer::demand() const {
  streaming::LodDemand d;
  const auto buffers = static_cast<std::uint32_t>(system_.size());
  for (std::uint32_t id = 0; id < buffers; ++id) {
    const int p = residency_.priority(id);
    if (p >= 1) d.system_bytes += system_bytes_[id];
    if (p >= 2) d.video_bytes += video_bytes_[id];
  }
  return d;
}

}  // namespace ictinus::pipeline
