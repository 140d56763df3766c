// pipeline_gl: the streamed renderer, residency-driven uploads and the never-a-hole draw.
#include <ictinus/pipeline/gl_streamer.hpp>

#include <ictinus/pb_geometry/pb_interface.h>
#include <ictinus/pb_texture/pbt_interface.h>
#include <ictinus/pipeline/visibility_interface.h>
#include <ictinus/occlusion/depth_pyramid.hpp>
#include <ictinus/pb_geometry/gl_vertex_format.hpp>
#include <ictinus/pb_geometry/progressive_mesh.hpp>
#include <ictinus/pipeline/package_io.hpp>

#include <algorithm>
#include <chrono>
#include <numeric>
#include <thread>
#include <tuple>

namespace ictinus::pipeline {

namespace {

// Screen rectangles of visibility passes (uv min, max): where a draw's is not known,
// and nothing yet.
constexpr vec4 kWholeScreen(0.0f, 0.0f, 1.0f, 1.0f);
constexpr vec4 kNoScreen(1.0f, 1.0f, 0.0f, 0.0f);

// The package's vertex chunks are PbVertex as bytes: the pages take them as they are.
static_assert(sizeof(pb_geometry::PbVertex) == streaming::kVertexBytes);

// A buffer page's vertex streams (fine, coarse, and with ambient their ambient
// values), bound to pb_geometry's binding points by set_up_page().
enum Stream : std::size_t { kFine, kCoarse, kFineAmbient, kCoarseAmbient };
constexpr GLuint kStreamBindings[] = {PB_BINDING_FINE, PB_BINDING_COARSE, PB_BINDING_FINE_AMBIENT,
                                      PB_BINDING_COARSE_AMBIENT};
// A texture page's planes, and the units the textured shaders sample them from.
enum Plane : std::size_t { kAlbedo, kNormal };
constexpr GLuint kPlaneUnits[] = {PBT_SAMPLER_ALBEDO, PBT_SAMPLER_NORMAL};
// Texture pages of at most 256 layers: draw ids stay small (PB_DRAW_ID, exact as floats).
constexpr std::uint32_t kMaxTextureLayers = 256;

std::vector<std::uint32_t> stream_strides(const streaming::PackageInfo& info) {
  std::vector<std::uint32_t> strides{streaming::kVertexBytes, streaming::kVertexBytes};
  if (info.has_ambient) strides.insert(strides.end(), {streaming::kAmbientBytes, streaming::kAmbientBytes});
  return strides;
}

// Pages of about a quarter of the video budget, with indices in the package's own proportion.
streaming::PageCapacity page_capacity(const streaming::PackageInfo& info, std::uint64_t video_budget) {
  streaming::PagedBuffers buffers;
  std::uint64_t vertex_bytes = 0;
  for (const std::uint32_t stride : stream_strides(info)) vertex_bytes += stride;
  for (const streaming::ClusterInfo& c : info.clusters)
    for (const streaming::LodInfo& l : c.lods) {
      buffers.largest_vertices = std::max<std::uint64_t>(buffers.largest_vertices, l.vertices);
      buffers.largest_indices = std::max<std::uint64_t>(buffers.largest_indices, l.indices);
      buffers.all_vertices += l.vertices;
      buffers.all_indices += l.indices;
    }
  return streaming::buffer_page_capacity(buffers, vertex_bytes, video_budget);
}

}  // namespace

GlStreamer::GlStreamer(const streaming::Package& package, const StreamerOptions& options)
    : package_(package),
      options_(options),
      buffer_pages_(stream_strides(package.info()), page_capacity(package.info(), options.residency.video_budget),
                    [this](GLuint vao, GLuint buffer, std::span<const std::uint64_t> streams) {
                      set_up_page(vao, buffer, streams);
                    }),
      texture_pages_({GL_SRGB8_ALPHA8, GL_RGBA8}, kMaxTextureLayers) {}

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
      video_bytes[b] = std::uint64_t{l.vertices} * s->buffer_pages_.vertex_bytes() + std::uint64_t{l.indices} * 4;
      if (s->textured_) {  // this LOD's texture and the next coarser one's; only albedo and normals go to the GPU
        const int last = std::min(lod + 1, info.lod_count - 1);
        for (int t = lod; t <= last; ++t) system_bytes[b] += package.texture_bytes(static_cast<std::uint32_t>(c), t);
        video_bytes[b] += s->texture_pages_.layer_bytes(info.clusters[c].texture_size >> lod, last - lod + 1);
      }
    }
  s->system_bytes_ = system_bytes;
  s->video_bytes_ = video_bytes;
  s->residency_.reset(static_cast<std::uint32_t>(info.clusters.size()), info.lod_count, system_bytes, video_bytes,
                      options.residency);
  s->system_.resize(buffers);
  s->video_.resize(buffers);
  s->failed_.resize(buffers);
  std::vector<float> ids(std::size_t(PB_DRAW_ID(0, s->texture_pages_.max_layers())));
  std::iota(ids.begin(), ids.end(), 0.0f);
  s->draw_ids_ = gl::Buffer::of<float>(ids);

  auto coarse = read_cbh(package);
  if (!coarse) return coarse.error();
  s->coarse_.emplace(std::move(*coarse));
  s->coarse_boxes_.resize(info.clusters.size());
  s->counted_.assign(info.clusters.size(), 0);
  for (std::uint32_t c = 0; c < info.clusters.size(); ++c) {
    const std::uint32_t first = s->coarse_->cluster_first_index[c], count = s->coarse_->cluster_index_count[c];
    for (std::uint32_t i = first; i < first + count; ++i)
      s->coarse_boxes_[c].expand(s->coarse_->vertices[s->coarse_->indices[i]].position);
  }
  const bool atlas = s->textured_ && info.cbh_atlas_size > 0;
  const bool visibility = options.visibility_tag != 0;
  if (options.visibility_tag > 255)
    return make_error("pipeline", "visibility tag " + std::to_string(options.visibility_tag) + " is not in 1 .. 255");
  // Pages of about a quarter of the budget, at most kMaxPageBytes (buffers) and
  // kTexturePageBytes (textures) each: 4 GB keeps them within what a resolve reaches.
  constexpr std::uint64_t kMaxVisibilityBudget = std::uint64_t{4} << 30;
  if (visibility && options.residency.video_budget > kMaxVisibilityBudget)
    return make_error("pipeline", "a video budget of " + std::to_string(options.residency.video_budget >> 20) +
                                      " MB is more than a visibility buffer reaches (4096 MB)");
  const std::pair<std::string, std::string> visibility_define[] = {{"PB_VISIBILITY", "1"}};
  const char* visibility_shader = "pipeline/visibility.frag";
  auto cbh = cbh::GlRenderer::create(
      *s->coarse_,
      visibility ? visibility_shader
                 : (atlas ? options.textured_fragment_shader.c_str() : options.fragment_shader.c_str()),
      visibility ? std::span(visibility_define) : std::span<const std::pair<std::string, std::string>>{});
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
  const gl::ShaderStage stages[] = {{GL_VERTEX_SHADER, "pb_geometry/geomorph.vert"},
                                    {GL_FRAGMENT_SHADER, visibility     ? visibility_shader
                                                         : s->textured_ ? options.textured_fragment_shader
                                                                        : options.fragment_shader}};
  const std::pair<std::string, std::string> defines[] = {{"PB_BATCHED", "1"}, {"PB_VISIBILITY", "1"}};
  auto program = gl::Program::load(stages, std::span(defines).first(visibility ? 2 : 1));
  if (!program) return program.error();
  s->program_ = std::move(*program);
  if (visibility) {
    const gl::ShaderStage resolve_stages[] = {{GL_VERTEX_SHADER, "shadows/fullscreen.vert"},
                                              {GL_FRAGMENT_SHADER, options.resolve_shader}};
    auto resolve = gl::Program::load(resolve_stages);
    if (!resolve) return resolve.error();
    s->resolve_ = std::move(*resolve);
    s->resolve_.set(VIS_UNIFORM_TAG, options.visibility_tag);
    s->resolve_.set(VIS_UNIFORM_HAS_AMBIENT, info.has_ambient ? 1 : 0);
    s->empty_vao_ = gl::VertexArray::create();
  }
  for (const gl::Program* p : {&s->program_, &s->resolve_})
    if (s->textured_ && p->id() != 0) {
      p->set(PBT_UNIFORM_BLEND, options.one_fetch ? PBT_BLEND_ONE_FETCH : PBT_BLEND_TWO_FETCH);
      p->set(PBT_UNIFORM_NORMAL_MAP, options.normal_map ? 1 : 0);
    }
  s->loader_ = std::make_unique<streaming::Loader>(package, s->options_.loader);
  return s;
}

void GlStreamer::receive() {
  results_.clear();
  loader_->poll(results_);
  for (streaming::LoadResult& r : results_) {
    if (r.chunks) {
      residency_.on_loaded(r.buffer);
      system_[r.buffer] = std::move(*r.chunks);
    } else {
      residency_.on_load_failed(r.buffer);  // retried later; reported once
      ++load_errors_;
      if (!failed_[r.buffer]) {
        failed_[r.buffer] = true;
        load_failures_.push_back(r.chunks.error());
      }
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
    if (const std::optional<GpuLod>& g = video_[id]) {
      buffer_pages_.release(g->buffer);
      if (g->texture.page != kNoTexture) texture_pages_.release(g->texture);
    }
    video_[id].reset();
  }
  for (std::uint32_t id : residency_.loads())
    loader_->submit({.buffer = id,
                     .cluster = residency_.cluster_of(id),
                     .lod = residency_.lod_of(id),
                     .priority = residency_.priority(id)});
  for (std::uint32_t id : residency_.uploads()) video_[id].emplace(upload(*system_[id]));
}

GlStreamer::GpuLod GlStreamer::upload(const streaming::LodChunks& lod) {
  GpuLod g{.buffer = buffer_pages_.place(lod.vertex_count(), lod.index_count())};
  buffer_pages_.upload(g.buffer, kFine, lod.fine);
  buffer_pages_.upload(g.buffer, kCoarse, lod.coarse);
  if (!lod.ambient.empty()) {  // the package has ambient streams, so the pages do
    buffer_pages_.upload(g.buffer, kFineAmbient, lod.ambient);
    buffer_pages_.upload(g.buffer, kCoarseAmbient, lod.ambient_coarse);
  }
  buffer_pages_.upload_indices(g.buffer, lod.indices);
  g.parts = lod.parts;
  if (!textured_ || lod.textures.empty()) return g;
  const int levels = static_cast<int>(lod.textures.size());
  g.texture = texture_pages_.place(lod.textures.front().albedo.width, levels);
  for (int level = 0; level < levels; ++level) {
    const streaming::TextureLod& images = lod.textures[std::size_t(level)];
    texture_pages_.upload(g.texture, kAlbedo, level, std::as_bytes(std::span(images.albedo.pixels)));
    texture_pages_.upload(g.texture, kNormal, level, std::as_bytes(std::span(images.normal.pixels)));
  }
  return g;
}

void GlStreamer::set_up_page(GLuint vao, GLuint buffer, std::span<const std::uint64_t> streams) const {
  for (std::size_t i = 0; i < streams.size(); ++i)
    glVertexArrayVertexBuffer(vao, kStreamBindings[i], buffer, GLintptr(streams[i]),
                              GLsizei(buffer_pages_.strides()[i]));
  pb_geometry::pb_vertex_format(vao, PB_BINDING_FINE, PB_ATTRIB_FINE_POSITION_U, PB_ATTRIB_FINE_NORMAL_V);
  pb_geometry::pb_vertex_format(vao, PB_BINDING_COARSE, PB_ATTRIB_COARSE_POSITION_U, PB_ATTRIB_COARSE_NORMAL_V);
  if (streams.size() > kFineAmbient) {
    pb_geometry::vec4_stream_format(vao, PB_BINDING_FINE_AMBIENT, PB_ATTRIB_FINE_AMBIENT);
    pb_geometry::vec4_stream_format(vao, PB_BINDING_COARSE_AMBIENT, PB_ATTRIB_COARSE_AMBIENT);
  }
  glVertexArrayVertexBuffer(vao, PB_BINDING_DRAW_LOD, draw_ids_.id(), 0, sizeof(float));
  glVertexArrayBindingDivisor(vao, PB_BINDING_DRAW_LOD, 1);
  glEnableVertexArrayAttrib(vao, PB_ATTRIB_DRAW_LOD);
  glVertexArrayAttribFormat(vao, PB_ATTRIB_DRAW_LOD, 1, GL_FLOAT, GL_FALSE, 0);
  glVertexArrayAttribBinding(vao, PB_ATTRIB_DRAW_LOD, PB_BINDING_DRAW_LOD);
}

std::uint32_t GlStreamer::GpuLod::draw_id(int lod) const {
  return static_cast<std::uint32_t>(PB_DRAW_ID(lod, texture.page == kNoTexture ? 0 : texture.layer));
}

void GlStreamer::bind_textures(std::uint32_t texture_page) const {
  if (texture_page != kNoTexture) texture_pages_.bind(texture_page, kPlaneUnits);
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

void GlStreamer::begin_frame() {
  residency_.begin_draw();
  records_.clear();
  codes_.reset();
  code_screens_.fill(kNoScreen);
}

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
  instance_.offset = offset;
  instance_.lod_colors = lod_colors;
  instance_.to_light = to_light;
  instance_.coarse_options = {.to_light = to_light, .lod_colors = lod_colors, .multi_draw_indirect = true};
  const Frustum frustum = Frustum::from_view_projection(instance_.view_projection);
  cbh::select_cut(coarse_->tree, frustum, instance_.bands, instance_.eye, cut_);
  bind_atlas();
  record_coarse(cut_.ranges);
  const cbh::DrawStats far = cbh_->draw(instance_.view_projection, cut_.ranges, instance_.coarse_options);
  end_stencil();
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

std::span<const Aabb> GlStreamer::drawn_parts(std::uint32_t c) {
  const int lod = drawable(c);
  if (lod < 0) return {&coarse_boxes_[c], 1};
  return video_[residency_.index(c, lod)]->parts;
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
    record_coarse(range);
    const cbh::DrawStats hole = cbh_->draw(instance_.view_projection, range, instance_.coarse_options);
    end_stencil();
    stats.triangles += hole.triangles;
    stats.draw_calls += hole.draw_calls;
    instance_.program_bound = false;
    return;
  }
  bind_program();
  const GpuLod& g = *video_[residency_.index(c, lod)];
  const streaming::BufferRange& b = g.buffer;
  bind_textures(g.texture.page);  // the drawn buffer's own, also when it stands in for a finer one
  begin_records(program_);
  if (options_.visibility_tag != 0) cover(stencil_code(g.texture.page), screen_of(c));
  stencil(stencil_code(g.texture.page));
  record(b.first_index, b.first_vertex, g.draw_id(lod), b.page);
  glBindVertexArray(buffer_pages_.vertex_array(b.page));
  glDrawElementsInstancedBaseVertexBaseInstance(
      GL_TRIANGLES, static_cast<GLsizei>(b.index_count), GL_UNSIGNED_INT,
      reinterpret_cast<const void*>(std::uintptr_t{b.first_index} * sizeof(std::uint32_t)), 1,
      static_cast<GLint>(b.first_vertex), g.draw_id(lod));
  end_stencil();
  stats.triangles += b.index_count / 3;
  ++stats.draw_calls;
  ++stats.clusters_streamed;
}

void GlStreamer::queue_cluster(std::uint32_t c, StreamerFrameStats& stats, std::span<const std::uint8_t> parts) {
  const auto wanted = [&](std::size_t part) { return parts.empty() || (part < parts.size() && parts[part] != 0); };
  const int lod = drawable(c);
  if (lod < 0) {
    if (wanted(0))
      queued_coarse_.push_back(
          {coarse_->cluster_first_index[c], coarse_->cluster_index_count[c], static_cast<std::int32_t>(c)});
    return;
  }
  const GpuLod& g = *video_[residency_.index(c, lod)];
  const streaming::BufferRange& b = g.buffer;
  const float nearest = nearest_point_distance(package_.info().clusters[c].bounds, instance_.eye);
  const std::uint32_t depth = draw_order_bucket(nearest, instance_.bands.k), triangles = b.index_count / 3;
  const auto part_count = static_cast<std::uint32_t>(g.parts.size());
  const vec4 screen = options_.visibility_tag != 0 ? screen_of(c) : kWholeScreen;
  bool queued = false;
  for (std::uint32_t first = 0; first < part_count;) {  // one command per run of wanted parts
    if (!wanted(first)) {
      ++first;
      continue;
    }
    std::uint32_t end = first + 1;
    while (end < part_count && wanted(end)) ++end;
    const std::uint32_t first_triangle = first * kPartTriangles;
    const std::uint32_t count = std::min(end * kPartTriangles, triangles) - first_triangle;
    queue_.push_back(
        {{3 * count, 1, b.first_index + 3 * first_triangle, static_cast<std::int32_t>(b.first_vertex), g.draw_id(lod)},
         depth,
         b.page,
         g.texture.page,
         screen});
    stats.triangles += count;
    queued = true;
    first = end;
  }
  if (queued && counted_[c] != frame_) {  // once a frame, however many calls queue its parts
    counted_[c] = frame_;
    ++stats.clusters_streamed;
  }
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
      glBindVertexArray(buffer_pages_.vertex_array(run.page));
      bind_textures(run.texture_page);
      const std::uint32_t code = stencil_code(run.texture_page);
      stencil(code);
      begin_records(program_);
      for (std::size_t q = first; q < end; ++q) {
        const IndirectCommand& c = queue_[q].command;
        record(c.first_index, std::uint32_t(c.base_vertex), c.base_instance, run.page);
        cover(code, queue_[q].screen);
      }
      glMultiDrawElementsIndirect(GL_TRIANGLES, GL_UNSIGNED_INT,
                                  reinterpret_cast<const void*>(first * sizeof(IndirectCommand)),
                                  static_cast<GLsizei>(end - first), 0);
      ++stats.draw_calls;
    }
    glBindBuffer(GL_DRAW_INDIRECT_BUFFER, 0);
    end_stencil();
    queue_.clear();
  }
  // The caller may run other programs (a depth pyramid's, between two passes) before
  // the next draw, which binds ours again.
  instance_.program_bound = false;
  if (!queued_coarse_.empty()) {  // the unavailable ones, from the coarse buffer in one draw
    bind_atlas();
    record_coarse(queued_coarse_);
    const cbh::DrawStats holes = cbh_->draw(instance_.view_projection, queued_coarse_, instance_.coarse_options);
    end_stencil();
    stats.triangles += holes.triangles;
    stats.draw_calls += holes.draw_calls;
    queued_coarse_.clear();
  }
}

void GlStreamer::end_instance(StreamerFrameStats& stats) {
  flush(stats);
  glBindVertexArray(0);
}

void GlStreamer::stencil(std::uint32_t code) {
  if (options_.visibility_tag == 0) return;
  glEnable(GL_STENCIL_TEST);
  glStencilFunc(GL_ALWAYS, GLint(code), 0xff);
  glStencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
  glStencilMask(0xff);
  codes_[code] = true;
}

vec4 GlStreamer::screen_of(std::uint32_t cluster) const {
  const Sphere& b = package_.info().clusters[cluster].bounds;
  const occlusion::Footprint f =
      occlusion::box_footprint(instance_.view_projection, Aabb{b.center - vec3(b.radius), b.center + vec3(b.radius)});
  return f.testable ? vec4(f.uv_min, f.uv_max) : kWholeScreen;
}

void GlStreamer::cover(std::uint32_t code, const vec4& screen) {
  vec4& s = code_screens_[code];
  s = vec4(glm::min(vec2(s), vec2(screen)), glm::max(vec2(s.z, s.w), vec2(screen.z, screen.w)));
}

void GlStreamer::end_stencil() const {
  if (options_.visibility_tag != 0) glDisable(GL_STENCIL_TEST);
}

std::uint32_t GlStreamer::stencil_code(std::uint32_t texture_page) {
  return texture_page == kNoTexture ? VIS_STENCIL_UNTEXTURED : texture_page + 1;
}

void GlStreamer::begin_records(const gl::Program& p) const {
  if (options_.visibility_tag != 0)
    p.set(PB_UNIFORM_FIRST_RECORD,
          options_.visibility_tag << VIS_TAG_SHIFT | static_cast<std::uint32_t>(records_.size()));
}

void GlStreamer::record(std::uint32_t first_index, std::uint32_t base_vertex, std::uint32_t draw_id,
                        std::uint32_t page) {
  if (options_.visibility_tag != 0) records_.push_back({first_index, base_vertex, draw_id, page, instance_.offset});
}

void GlStreamer::record_coarse(std::span<const cbh::DrawRange> ranges) {
  if (options_.visibility_tag == 0) return;
  cover(VIS_STENCIL_COARSE, kWholeScreen);  // the far field: anywhere
  stencil(VIS_STENCIL_COARSE);
  begin_records(cbh_->program());
  const auto coarsest = static_cast<std::uint32_t>(package_.info().lod_count - 1);
  for (const cbh::DrawRange& r : ranges) record(r.first_index, 0, coarsest, 0);
}

int GlStreamer::resolve(GLuint ids, ivec2 size, const Camera& camera) {
  if (resolve_.id() == 0 || records_.empty()) return 0;
  const std::size_t bytes = records_.size() * sizeof(VisRecord);
  if (records_buffer_.size() < bytes)
    records_buffer_ = gl::Buffer::uninitialized(std::max(bytes, 2 * records_buffer_.size()), GL_DYNAMIC_STORAGE_BIT);
  glNamedBufferSubData(records_buffer_.id(), 0, GLsizeiptr(bytes), records_.data());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, VIS_BINDING_RECORDS, records_buffer_.id());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, VIS_BINDING_COARSE_VERTICES, cbh_->vertex_buffer());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, VIS_BINDING_COARSE_INDICES, cbh_->index_buffer());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, VIS_BINDING_COARSE_AMBIENT,
                   cbh_->ambient_buffer() != 0 ? cbh_->ambient_buffer() : cbh_->vertex_buffer());
  // An integer texture is complete only with nearest filters.
  glTextureParameteri(ids, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTextureParameteri(ids, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glBindTextureUnit(VIS_UNIT_IDS, ids);
  // The pages' shared buffer as 16-byte texels (made each frame: the buffer may have grown).
  geometry_view_ = buffer_pages_.buffer() != 0 ? gl::Texture::create_buffer_view(GL_RGBA32UI, buffer_pages_.buffer())
                                               : gl::Texture{};
  glBindTextureUnit(VIS_UNIT_GEOMETRY, geometry_view_.id());
  for (std::uint32_t page = 0; page < std::min<std::size_t>(buffer_pages_.slots(), VIS_MAX_PAGES); ++page) {
    glm::uvec4 streams(0);
    if (buffer_pages_.has_page(page)) {
      const auto texel = [&](std::size_t stream) {
        return stream < buffer_pages_.strides().size()
                   ? static_cast<std::uint32_t>(buffer_pages_.stream_offset(page, stream) / 16)
                   : 0u;
      };
      streams = {texel(kFine), texel(kCoarse), texel(kFineAmbient), texel(kCoarseAmbient)};
    }
    resolve_.set(VIS_UNIFORM_STREAMS + GLint(page), streams);
  }
  if (cbh_textured()) {
    glBindTextureUnit(VIS_UNIT_ATLAS_ALBEDO, atlas_albedo_.id());
    glBindTextureUnit(VIS_UNIT_ATLAS_NORMAL, atlas_normal_.id());
  }
  const streaming::PackageInfo& info = package_.info();
  resolve_.set(PB_UNIFORM_VIEW_PROJECTION, camera.view_projection());
  resolve_.set(PB_UNIFORM_EYE, camera.eye);
  resolve_.set(PB_UNIFORM_LOD_COUNT, info.lod_count);
  resolve_.set(PB_UNIFORM_VIEW_MODE, instance_.lod_colors ? PB_MODE_LOD : PB_MODE_LIT);
  resolve_.set(PB_UNIFORM_LIGHT_DIRECTION, instance_.to_light);
  for (int lod = 0; lod < info.lod_count; ++lod) {
    const LodBands::Morph morph = instance_.bands.morph(lod);
    resolve_.set(PB_UNIFORM_MORPH_STARTS + lod, morph.morph_start);
    resolve_.set(PB_UNIFORM_INV_ZONES + lod, morph.inv_zone);
  }
  resolve_.set(VIS_UNIFORM_VIEWPORT, vec2(size));
  resolve_.use();
  glDisable(GL_DEPTH_TEST);
  glEnable(GL_STENCIL_TEST);
  glStencilOp(GL_KEEP, GL_KEEP, GL_KEEP);
  glBindVertexArray(empty_vao_.id());
  glEnable(GL_SCISSOR_TEST);
  // One pass per stencil value drawn: its pixels only, its texture page bound.
  int passes = 0;
  for (std::uint32_t code = 1; code < codes_.size(); ++code) {
    if (!codes_[code]) continue;
    int pass = VIS_PASS_TEXTURED;
    if (code == VIS_STENCIL_COARSE) {
      pass = cbh_textured() ? VIS_PASS_COARSE_TEXTURED : VIS_PASS_COARSE;
    } else if (code == VIS_STENCIL_UNTEXTURED) {
      pass = VIS_PASS_UNTEXTURED;
    } else {
      glBindTextureUnit(VIS_UNIT_ALBEDO, texture_pages_.texture(code - 1, kAlbedo));
      glBindTextureUnit(VIS_UNIT_NORMAL, texture_pages_.texture(code - 1, kNormal));
    }
    resolve_.set(VIS_UNIFORM_PASS, pass);
    glStencilFunc(GL_EQUAL, GLint(code), 0xff);
    // Only where its draws can be: each pass's stencil test still costs every pixel it covers.
    const vec4 screen = glm::clamp(code_screens_[code], 0.0f, 1.0f);
    const ivec2 first = ivec2(glm::floor(vec2(screen) * vec2(size)));
    const ivec2 last = ivec2(glm::ceil(vec2(screen.z, screen.w) * vec2(size)));
    if (last.x <= first.x || last.y <= first.y) continue;
    glScissor(first.x, first.y, last.x - first.x, last.y - first.y);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    ++passes;
  }
  glDisable(GL_SCISSOR_TEST);
  glDisable(GL_STENCIL_TEST);
  glBindVertexArray(0);
  glEnable(GL_DEPTH_TEST);
  return passes;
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

std::uint64_t GlStreamer::page_bytes() const { return buffer_pages_.bytes() + texture_pages_.bytes(); }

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
