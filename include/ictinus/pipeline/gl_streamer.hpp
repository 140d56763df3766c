// ictinus/pipeline/gl_streamer.hpp (tier pipeline_gl): progressive
// buffers drawn out of core. One frame:
//
//   1. results of the loader thread (streaming::Loader: each buffer's chunks, as
//      bytes) enter system memory;
//   2. every cluster's continuous LOD (the finest over its instances) sets the
//      residency priorities; evictions free system copies and GPU buffers, new
//      loads go to the loader, uploads run within the per-frame upload budget;
//   3. per instance, the CBH cut draws the far clusters from the always-resident
//      coarse buffer; every other visible cluster draws its active buffer if it is
//      in video memory, else the best resident coarser one, else its own range of
//      the coarse buffer: never a hole.
//
// Video memory is streaming_gl's pages (streaming/gl_pages.hpp): a few large buffer
// pages (vertex streams and indices), each buffer a range of one page; textured
// buffers' textures are layers of texture pages (2D texture arrays, one size and
// level count each). This class is the wiring: the residency, the loader, the pages
// (whose vertex formats it declares as pb_geometry's) and the draws. The buffers of
// a page (and texture page) draw in one glMultiDrawElementsIndirect,
// each draw's LOD and texture layer by its base instance (PB_DRAW_ID,
// pb_geometry/geomorph.vert with PB_BATCHED; streaming/buffer_texture.glsl); the
// multi-draws go near to far by distance bucket (draw_order_bucket), so that early
// depth rejection spares the farther clusters' fragments.
//
// The render thread never waits on the disk: reads and decoding happen on the
// loader thread; only uploads (the chunks' bytes into a page) are here.
#pragma once

#include <ictinus/cbh/gl_renderer.hpp>
#include <ictinus/core/camera.hpp>
#include <ictinus/core/result.hpp>
#include <ictinus/gl/objects.hpp>
#include <ictinus/gl/program.hpp>
#include <ictinus/streaming/gl_pages.hpp>
#include <ictinus/streaming/loader.hpp>
#include <ictinus/streaming/lod_control.hpp>
#include <ictinus/streaming/package.hpp>
#include <ictinus/streaming/residency.hpp>

#include <algorithm>
#include <array>
#include <bitset>
#include <cmath>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace ictinus::pipeline {

// The draw-order bucket of a cluster whose nearest point is `distance` from the eye,
// for LOD bands of scale k (LodBands::k): 4 buckets per doubling of
// distance, from a quarter of k on (0 nearer than that). Buckets go near to far, each
// in as many multi-draws as it has pages: on llvmpipe about 9 % less frame time than
// one multi-draw per page in no depth order, for twice the draws (docs/streaming.md).
inline std::uint32_t draw_order_bucket(float distance, float k) {
  constexpr float kPerOctave = 4.0f;
  return static_cast<std::uint32_t>(kPerOctave * std::log2(1.0f + std::max(distance, 0.0f) / (0.25f * k)));
}

struct StreamerOptions {
  streaming::ResidencyOptions residency;
  streaming::LoaderOptions loader;
  // The fragment shader of both the progressive buffers (after pb_geometry/geomorph.vert)
  // and the coarse buffer (after cbh/coarse.vert): pb_geometry's, or an application's
  // that reads geomorph.vert's outputs (a G-buffer pass, say). Its own uniforms are set
  // through for_each_program().
  std::string fragment_shader = "pb_geometry/shade.frag";
  // Textured progressive buffers, where the package has textures (else ignored):
  // the loader brings each buffer's texture with its geometry (its LOD's and the
  // next coarser LOD's: LodChunks::textures), so the residency's system and video
  // bytes include the texels and the budgets hold for textures too; the upload
  // makes them one two-level texture per buffer (albedo GL_SRGB8_ALPHA8, normal map
  // GL_RGBA8), a layer of a texture page, and the buffers draw with
  // textured_fragment_shader instead of fragment_shader. Where the package has a CBH atlas
  // (PackageInfo::cbh_atlas_size) the coarse buffer draws textured from it with the same shader (its PB_UNIFORM_LOD is
  // the coarsest LOD; the atlas is always resident, outside the budgets, like the CBH); else it keeps fragment_shader,
  // untextured.
  bool textured = false;
  // streaming/textured.frag: pb_texture's texture LOD blend by the geomorph weight on
  // a buffer's own two-level texture, lit; or an application's that samples the same
  // way (streaming/buffer_texture.glsl: a layer of a texture array with PB_BATCHED, the
  // progressive buffers; a 2D texture without, the coarse buffer's atlas).
  std::string textured_fragment_shader = "streaming/textured.frag";
  bool one_fetch = false;  // textured: one trilinear fetch instead of two (pb_texture::TextureBlend)
  bool normal_map = true;  // textured: shade with the baked normal map (else the vertex normals)
  // A visibility buffer: 0 shades in the geometry pass (the fragment shaders above);
  // 1 .. 255 (VIS_TAG_SHIFT: one tag per streamer drawing into the same target), the
  // geometry pass writes only ids (pipeline/visibility.frag: this tag, the draw's
  // record, the triangle) into the bound RG32UI target and a stencil value (what the
  // draw samples: VIS_STENCIL_*), and resolve() shades them. At most VIS_MAX_PAGES
  // buffer pages (create() refuses a video budget above 4 GB, which keeps them fewer)
  // and VIS_MAX_TEXTURE_PAGES texture pages (not checked: many small textures take
  // more pages than the budget suggests).
  std::uint32_t visibility_tag = 0;
  // With visibility_tag: resolve()'s fragment shader; it includes pipeline/visibility.glsl
  // and shades its VisSurface (the fragment shaders' inputs and the buffer's texels).
  std::string resolve_shader;
};

struct StreamerFrameStats {
  streaming::ResidencyStats residency;
  std::uint64_t triangles = 0;
  std::uint64_t draw_calls = 0;
  std::uint32_t clusters_via_cbh = 0;   // drawn from the coarse buffer by the cut
  std::uint32_t clusters_streamed = 0;  // drawn from a resident progressive buffer
  std::uint32_t load_errors = 0;        // loads that failed after the loader's retries, this frame (load_failures())
};

class GlStreamer {
 public:
  // Opens the residency over `package` (which must outlive the streamer), uploads
  // its coarse buffer hierarchy and starts the loader. Errors: a corrupt CBH chunk,
  // shader errors.
  static Result<std::unique_ptr<GlStreamer>> create(const streaming::Package& package, const StreamerOptions& options);
  ~GlStreamer();

  // Steps 1 and 2 for the instances at `offsets` (translations of the package's
  // geometry) seen from `camera` with LOD bands `bands`.
  void update(const Camera& camera, const LodBands& bands, std::span<const vec3> offsets);
  // Step 3 into the bound framebuffer. `lod_colors`: the LOD debug view.
  StreamerFrameStats draw(const Camera& camera, const LodBands& bands, std::span<const vec3> offsets,
                          const vec3& to_light, bool lod_colors);

  // draw() in pieces, for an application that culls or orders the fine clusters
  // itself (occlusion queries around some clusters' draws):
  //
  //   streamer.begin_frame();
  //   for each instance offset:
  //     for (c : streamer.begin_instance(camera, bands, offset, to_light, lod_colors, stats))
  //       if (wanted(c)) queried(c) ? streamer.draw_cluster(c, stats) : streamer.queue_cluster(c, stats);
  //     streamer.end_instance();  // draws the queue
  //   streamer.end_frame(stats);
  //
  // begin_instance() draws the CBH cut's far clusters and returns the clusters left
  // to draw (in the cut's order; valid until the next begin_instance()). Each draws
  // its wanted buffer, else the best resident coarser one, else its own range of the
  // coarse buffer. draw_cluster() draws one now (inside a query, say); queue_cluster()
  // adds one to the instance's multi-draws, which flush() or end_instance() issue.
  // Both may change the bound program and vertex array; between a flush() and the
  // next draw the caller may bind others (two-pass occlusion culling: flush the first
  // pass, build a depth pyramid, queue the second).
  void begin_frame();
  std::span<const std::uint32_t> begin_instance(const Camera& camera, const LodBands& bands, const vec3& offset,
                                                const vec3& to_light, bool lod_colors, StreamerFrameStats& stats);
  void draw_cluster(std::uint32_t cluster, StreamerFrameStats& stats);
  // What cluster `c` draws in this instance, in parts for an occlusion culler: its
  // buffer's parts (streaming::LodChunks::parts: kPartTriangles triangles each, with the
  // box of every geomorph of them), or its coarse-buffer range as one part. In the
  // package's space.
  static constexpr std::uint32_t kPartTriangles = streaming::kPartTriangles;
  std::span<const Aabb> drawn_parts(std::uint32_t cluster);
  // `parts`: one flag per drawn_parts() box of this instance; only those set are
  // queued (empty: all).
  void queue_cluster(std::uint32_t cluster, StreamerFrameStats& stats, std::span<const std::uint8_t> parts = {});
  void flush(StreamerFrameStats& stats);
  void end_instance(StreamerFrameStats& stats);
  void end_frame(StreamerFrameStats& stats);

  // With StreamerOptions::visibility_tag, after end_frame(): shades this frame's pixels
  // of the visibility buffer `ids` (RG32UI, `size`; its filters set to nearest, the only
  // ones an integer texture has) with the resolve shader into the
  // bound framebuffer, seen from `camera` (as drawn); other pixels are left as they
  // are. The framebuffers of the geometry pass and of this one share a stencil buffer
  // (the geometry pass writes each pixel's texture page there): one full-screen pass
  // per texture page drawn, each testing its stencil value; returns the passes.
  int resolve(GLuint ids, ivec2 size, const Camera& camera);

  // Loads until every buffer the current priorities want in video memory is there
  // (a warm start before the first frame); false if `timeout_seconds` passed first
  // or the budgets cannot hold them all.
  bool prefill(const Camera& camera, const LodBands& bands, std::span<const vec3> offsets, double timeout_seconds);

  // The whole scene's coarse geometry in one draw with `view_projection` (shadow
  // casters: the talk's one-draw shadow map), into the bound framebuffer.
  void draw_casters(const mat4& view_projection) const;

  // Calls `f` with each program draw() uses, for the fragment shader's own uniforms.
  template <class F>
  void for_each_program(F&& f) const {
    f(program_);
    f(cbh_->program());
    if (resolve_.id() != 0) f(resolve_);
  }

  const streaming::Residency& residency() const { return residency_; }
  // The package's coarse buffer hierarchy, as uploaded.
  const cbh::CoarseBuffer& coarse_buffer() const { return *coarse_; }
  // GPU bytes of the buffer and texture pages: the resident buffers
  // (ResidencyStats::video_bytes) plus the pages' free space.
  std::uint64_t page_bytes() const;
  // What the current bands want, for automatic LOD control.
  streaming::LodDemand demand() const;
  const streaming::PackageInfo& info() const { return package_.info(); }
  // Every buffer whose load failed after the loader's retries (a read, decode or
  // checksum failure, never a budget refusal), once each, in the order they failed;
  // each error names the file and the chunk ("a.ipb: chunk 17 (cluster 3, LOD 1,
  // fine vertices): checksum mismatch"). The cluster meanwhile draws coarser: a
  // damaged package costs detail, never a hole, and an application says so.
  std::span<const Error> load_failures() const { return load_failures_; }
  // Whether the progressive buffers draw textured (StreamerOptions::textured and a package with textures).
  bool textured() const { return textured_; }
  // Whether the coarse buffer draws textured from the package's CBH atlas.
  bool cbh_textured() const { return atlas_albedo_.id() != 0; }

 private:
  GlStreamer(const streaming::Package& package, const StreamerOptions& options);
  void receive();

  static constexpr std::uint32_t kNoTexture = ~0u;  // GpuLod::texture.page of an untextured buffer
  struct GpuLod {
    streaming::BufferRange buffer;
    // Textured: its texture page and layer (level 0 this LOD's texture, level 1 the next coarser LOD's).
    streaming::TextureLayer texture{kNoTexture, 0};
    std::vector<Aabb> parts;               // drawn_parts()
    std::uint32_t draw_id(int lod) const;  // its base instance: PB_DRAW_ID(lod, layer)
  };
  struct IndirectCommand {  // GL's DrawElementsIndirectCommand
    std::uint32_t count, instance_count, first_index;
    std::int32_t base_vertex;
    std::uint32_t base_instance;
  };
  // A buffer's chunks into the pages: geometry into a buffer page's range, textures
  // into a texture page's layer.
  GpuLod upload(const streaming::LodChunks& lod);
  void set_up_page(GLuint vao, GLuint buffer,
                   std::span<const std::uint64_t> streams) const;  // pb_geometry's vertex formats
  void bind_textures(std::uint32_t texture_page) const;            // to the textured shaders' units (none: nothing)
  // The buffer cluster `c` draws this instance (its LOD), or -1: its CBH range.
  int drawable(std::uint32_t c);
  void bind_program();
  // Visibility: the next draw's records start here (`p`'s PB_UNIFORM_FIRST_RECORD),
  // one per command, appended in command order.
  void begin_records(const gl::Program& p) const;
  void record(std::uint32_t first_index, std::uint32_t base_vertex, std::uint32_t draw_id, std::uint32_t page);
  void record_coarse(std::span<const cbh::DrawRange> ranges);
  // Visibility: the stencil value the next draws write (VIS_STENCIL_*), and its end.
  void stencil(std::uint32_t code);
  void end_stencil() const;
  static std::uint32_t stencil_code(std::uint32_t texture_page);
  std::bitset<256> codes_;                      // the stencil values drawn this frame
  std::array<vec4, 256> code_screens_;          // per stencil value: the screen rectangle of its draws (uv min, max)
  vec4 screen_of(std::uint32_t cluster) const;  // in this instance, all of the screen when in doubt
  void cover(std::uint32_t code, const vec4& screen);  // grows code_screens_[code]
  gl::Texture geometry_view_;                          // the buffer pages' shared buffer as a buffer texture (resolve)
  struct VisRecord {                                   // pipeline/visibility_interface.h
    std::uint32_t first_index, base_vertex, draw_id, page;
    vec3 offset;
    std::uint32_t unused = 0;
  };
  std::vector<VisRecord> records_;  // this frame's
  gl::Buffer records_buffer_;       // resolve()'s copy, grown as needed
  gl::Program resolve_;
  gl::VertexArray empty_vao_;  // the resolve's full-screen triangle

  const streaming::Package& package_;
  StreamerOptions options_;
  streaming::Residency residency_;
  std::unique_ptr<streaming::Loader> loader_;
  std::vector<std::optional<streaming::LodChunks>> system_;  // per buffer: its decoded copy
  std::vector<std::optional<GpuLod>> video_;                 // per buffer: its GPU copy
  streaming::GlBufferPages buffer_pages_;    // streams fine, coarse (with ambient: their ambient values)
  streaming::GlTexturePages texture_pages_;  // planes albedo, normal map
  gl::Buffer draw_ids_;                      // 0, 1, 2, ... as floats: each draw's PB_DRAW_ID by its base instance
  gl::Buffer indirect_;                      // the queue's indirect commands, grown as needed
  struct Queued {
    IndirectCommand command;
    std::uint32_t depth, page, texture_page;  // depth: draw_order_bucket()
    vec4 screen;                              // visibility: its cluster's screen rectangle (uv min, max)
  };
  std::vector<Queued> queue_;                  // this instance's, in queue_cluster() order
  std::vector<IndirectCommand> commands_;      // flush()'s upload
  std::vector<cbh::DrawRange> queued_coarse_;  // queued clusters with nothing resident
  std::vector<std::uint64_t> system_bytes_, video_bytes_;
  bool textured_ = false;
  gl::Texture atlas_albedo_, atlas_normal_;  // textured with a CBH atlas
  void bind_atlas() const;
  std::optional<cbh::CoarseBuffer> coarse_;
  std::vector<Aabb> coarse_boxes_;      // per cluster: its range of the coarse buffer
  std::vector<std::uint64_t> counted_;  // per cluster: the frame whose clusters_streamed counts it
  std::optional<cbh::GlRenderer> cbh_;
  gl::Program program_;
  cbh::Cut cut_;
  struct Instance {  // what begin_instance() set up for draw_cluster()
    LodBands bands;
    mat4 view_projection{1.0f};
    vec3 eye{0.0f}, offset{0.0f}, to_light{0.0f, 1.0f, 0.0f};
    cbh::DrawOptions coarse_options;
    bool lod_colors = false;
    bool program_bound = false;
  } instance_;
  std::vector<streaming::LoadResult> results_;
  std::uint64_t frame_ = 0;
  std::uint32_t load_errors_ = 0;
  std::vector<Error> load_failures_;
  std::vector<bool> failed_;  // per buffer: in load_failures_ already
};

}  // namespace ictinus::pipeline
