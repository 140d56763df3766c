// Textured streaming on the GPU (llvmpipe), on pb_texture's small textured sphere
// (marble) packed with its textures:
//   - once every wanted buffer is resident, GlStreamer with StreamerOptions::textured
//     renders, in multi-draws per texture page, the same image as pb_texture's
//     pb_texture::GlRenderer (one draw per cluster) on the same (decoded) data, at a view where LOD 0 morphs towards
//     LOD 1 and one where LOD 1 morphs towards LOD 2: the streamed buffer's two-level texture blends like the cluster's
//     full mip chain;
//   - a cluster whose wanted buffer cannot load draws the coarser resident buffer
//     with that buffer's textures: the image is pb_texture::GlRenderer's with every
//     cluster forced to that LOD (geomorphed as it would be);
//   - untextured, the batched multi-draws render pb_geometry's renderer's image;
//   - through a visibility buffer (StreamerOptions::visibility_tag: ids, then one
//     resolve), textured and untextured, LODs morphing and from the coarse buffer's
//     atlas, the streamer shades what it shades as it draws, within the rounding of
//     the two interpolations;
//   - the residency counts the texels: its demand grows by exactly the texture
//     bytes of the buffers it wants, and the budgets hold every frame.
#include <ictinus/cbh/build.hpp>
#include <ictinus/gl/capture.hpp>
#include <ictinus/gl/context.hpp>
#include <ictinus/pb_geometry/gl_renderer.hpp>
#include <ictinus/pb_texture/gl_renderer.hpp>
#include <ictinus/pb_texture/pack.hpp>
#include <ictinus/pipeline/gl_streamer.hpp>
#include <ictinus/pipeline/package_io.hpp>
#include <ictinus/streaming/package.hpp>

#include "../pb_texture/textured_sphere.hpp"

#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <set>
#include <thread>
#include <tuple>

namespace fs = std::filesystem;
using namespace ictinus;

namespace {

constexpr int kSize = 256;

class TexturedStreaming : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // One file per process: CTest runs each test of this suite as its own process, in parallel.
    path_ =
        new fs::path(fs::temp_directory_path() / ("ictinus_textured_streaming_" + std::to_string(::getpid()) + ".ipb"));
    const auto& sphere = pb_texture::atlas_testing::textured_sphere();
    ASSERT_TRUE(sphere.error.empty()) << sphere.error;
    auto coarse = cbh::build_coarse_buffer(sphere.pm);
    ASSERT_TRUE(coarse) << coarse.error().message;
    auto atlas = pb_texture::build_coarse_atlas(sphere.pm, sphere.textures);
    ASSERT_TRUE(atlas) << atlas.error().message;
    ASSERT_TRUE(pb_texture::rewrite_coarse_uvs(*atlas, *coarse));
    auto written =
        pipeline::write_package(*path_, sphere.pm, *coarse, {}, {&sphere.textures, &atlas->albedo, &atlas->normal});
    ASSERT_TRUE(written) << written.error().message;
  }
  static void TearDownTestSuite() {
    fs::remove(*path_);
    delete path_;
  }

  void SetUp() override {
    ASSERT_TRUE(fs::exists(*path_)) << "the textured package was not written";
    auto context = gl::Context::create({}, Reporter::stderr_reporter());
    ASSERT_TRUE(context.ok()) << context.error().message;
    context_ = std::move(*context);
    auto package = streaming::Package::open(*path_);
    ASSERT_TRUE(package) << package.error().message;
    package_.emplace(std::move(*package));
    ASSERT_TRUE(package_->info().has_textures);
    // The reference draws the package's own decoded data (quantized vertices, the
    // texels as stored), so any difference is the streamer's.
    auto mesh = pipeline::read_mesh(*package_);
    ASSERT_TRUE(mesh) << mesh.error().message;
    auto textures = pipeline::read_textures(*package_);
    ASSERT_TRUE(textures) << textures.error().message;
    auto reference = pb_texture::GlRenderer::create(*mesh, *textures);
    ASSERT_TRUE(reference) << reference.error().message;
    reference_.emplace(std::move(*reference));
    auto target = gl::Framebuffer::create(kSize, kSize);
    ASSERT_TRUE(target) << target.error().message;
    target_.emplace(std::move(*target));
    // k over the sphere's diameter: from 3 radii away LOD 0 and 1 are drawn, LOD 0's
    // far side morphing; from 4.75 radii LOD 1 morphs and nothing is coarsest (no CBH).
    const Aabb& bounds = package_->info().bounds;  // of a sphere: the largest half extent is its radius
    radius_ = 0.5f * std::max({bounds.extent().x, bounds.extent().y, bounds.extent().z});
    center_ = 0.5f * (bounds.min + bounds.max);
    bands_ = {.k = 3.0f * radius_, .s = 0.5f, .lod_count = package_->info().lod_count};
    ASSERT_GE(bands_.k, LodBands::min_k(package_->info().max_cluster_radius, bands_.s));
  }

  Camera camera(float distance) const {
    Camera c;
    c.aspect = 1.0f;
    c.eye = center_ + glm::normalize(vec3(0.3f, 0.35f, 1.0f)) * distance * radius_;
    c.target = center_;
    c.fov_y = 2.0f * std::asin(std::min(0.99f, 1.1f / distance));
    c.fit_depth_range(Sphere{center_, radius_});
    return c;
  }

  void clear() const {
    target_->bind();
    glClearColor(0.0f, 0.0f, 0.0f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  }

  Image8 reference(const Camera& cam, int force_lod = -1) const {
    clear();
    pb_texture::TexturedDrawOptions options;
    options.bands = bands_;
    options.to_light = kToLight;
    options.force_lod = force_lod;
    options.force_geomorph = force_lod >= 0;
    const pb_geometry::DrawStats stats = reference_->draw(cam, options);
    EXPECT_GT(stats.draw_calls, 0u);
    return gl::read_pixels(*target_);
  }

  Image8 streamed(pipeline::GlStreamer& s, const Camera& cam, pipeline::StreamerFrameStats& stats) const {
    const vec3 offsets[] = {vec3(0.0f)};
    s.update(cam, bands_, offsets);
    clear();
    stats = s.draw(cam, bands_, offsets, kToLight, false);
    return gl::read_pixels(*target_);
  }

  // Settles, draws one frame, and checks that every cluster drew a buffer it wanted
  // (none coarser, none from the coarse buffer). `distance`: for the messages.
  Image8 settled_frame(pipeline::GlStreamer& s, const Camera& cam, pipeline::StreamerFrameStats& stats,
                       float distance) const {
    settle(s, cam, bands_);
    const Image8 got = streamed(s, cam, stats);
    EXPECT_EQ(stats.residency.unavailable, 0u) << distance;
    EXPECT_EQ(stats.clusters_via_cbh, 0u) << distance << ": the view should need no coarse buffer";
    EXPECT_GT(stats.clusters_streamed, 10u) << distance;
    return got;
  }

  // Updates until every buffer the priorities want in video memory, and can load, is there.
  static void settle(pipeline::GlStreamer& s, const Camera& cam, const LodBands& bands,
                     std::span<const std::uint32_t> unloadable = {}) {
    const vec3 offsets[] = {vec3(0.0f)};
    for (int i = 0; i < 2000; ++i) {
      s.update(cam, bands, offsets);
      bool ready = true;
      const streaming::Residency& r = s.residency();
      const auto buffers = static_cast<std::uint32_t>(s.info().clusters.size()) * std::uint32_t(s.info().lod_count);
      for (std::uint32_t b = 0; b < buffers && ready; ++b)
        ready = r.priority(b) < 2 || r.in_video(b) ||
                std::find(unloadable.begin(), unloadable.end(), b) != unloadable.end();
      if (ready) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ADD_FAILURE() << "the wanted buffers did not become resident";
  }

  static std::size_t covered_pixels(const Image8& a) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < a.pixels.size(); i += 4) n += a.pixels[i] || a.pixels[i + 1] || a.pixels[i + 2];
    return n;
  }

  static inline const vec3 kToLight = glm::normalize(vec3(0.4f, 0.8f, 0.45f));
  static fs::path* path_;
  std::unique_ptr<gl::Context> context_;
  std::optional<streaming::Package> package_;
  std::optional<pb_texture::GlRenderer> reference_;
  std::optional<gl::Framebuffer> target_;
  LodBands bands_;
  float radius_ = 1.0f;
  vec3 center_{0.0f};
};
fs::path* TexturedStreaming::path_ = nullptr;

// The streamer's multi-draws go near to far: buckets never decrease with distance,
// and a cluster twice as far (beyond a quarter of k) is some buckets later.
TEST(DrawOrder, BucketsGoNearToFar) {
  for (float k : {0.5f, 20.0f, 300.0f}) {
    EXPECT_EQ(pipeline::draw_order_bucket(0.0f, k), 0u);
    std::uint32_t previous = 0;
    for (float d = 0.0f; d < 64.0f * k; d += k / 64.0f) {
      const std::uint32_t b = pipeline::draw_order_bucket(d, k);
      EXPECT_GE(b, previous) << "k " << k << ", distance " << d;
      previous = b;
    }
    for (float d : {0.25f * k, k, 4.0f * k}) {
      EXPECT_GE(pipeline::draw_order_bucket(2.0f * d, k), pipeline::draw_order_bucket(d, k) + 2);
      EXPECT_LE(pipeline::draw_order_bucket(2.0f * d, k), pipeline::draw_order_bucket(d, k) + 4);
    }
  }
}

TEST_F(TexturedStreaming, ResidentImageIsTheTexturedRenderersImage) {
  pipeline::StreamerOptions options;
  options.textured = true;
  auto streamer = pipeline::GlStreamer::create(*package_, options);
  ASSERT_TRUE(streamer) << streamer.error().message;
  ASSERT_TRUE((*streamer)->textured());
  for (const float distance : {3.0f, 4.75f}) {
    const Camera cam = camera(distance);
    pipeline::StreamerFrameStats stats;
    const Image8 got = settled_frame(**streamer, cam, stats, distance);
    // Textures of one side and level count share a texture page: one multi-draw per
    // texture page and distance bucket, at most one per (bucket, side, LOD) of the
    // clusters (all in one vertex page here).
    std::set<std::tuple<std::uint32_t, int, int>> batches;
    for (const streaming::ClusterInfo& c : package_->info().clusters) {
      const float nearest = std::max(glm::length(cam.eye - c.bounds.center) - c.bounds.radius, 0.0f);
      batches.emplace(pipeline::draw_order_bucket(nearest, bands_.k), c.texture_size,
                      bands_.cluster_lod(c.bounds, cam.eye));
    }
    EXPECT_LE(stats.draw_calls, batches.size()) << distance << ": batched by bucket and texture page";
    EXPECT_LT(stats.draw_calls, stats.clusters_streamed / 2) << distance << ": batched";
    const Image8 want = reference(cam);
    ASSERT_GT(covered_pixels(want), std::size_t(kSize * kSize / 5)) << distance;
    // The same texels, blend weights and shading: the same image, bit for bit.
    EXPECT_EQ(pixels_off_by_more_than(got, want, 0), 0u) << "distance " << distance << " radii";
  }
}

// drawn_parts(c): the triangles cluster c draws, kPartTriangles a part in index order,
// each part's box around every position its triangles can take (fine and coarse: every
// geomorph), touched by them on every side; before its buffer is resident, one part,
// its coarse-buffer range. queue_cluster(c, parts) draws the flagged parts' triangles.
TEST_F(TexturedStreaming, DrawnPartsHoldEveryGeomorphOfTheirTriangles) {
  auto streamer = pipeline::GlStreamer::create(*package_, {});
  ASSERT_TRUE(streamer) << streamer.error().message;
  constexpr std::uint32_t kPart = pipeline::GlStreamer::kPartTriangles;
  const Camera cam = camera(3.0f);
  const auto position = [](const std::vector<std::byte>& stream, std::uint32_t v) {
    vec3 p;
    std::memcpy(&p, stream.data() + std::size_t(v) * sizeof(pb_geometry::PbVertex), sizeof p);
    return p;
  };
  const vec3 offsets[] = {vec3(0.0f)};
  clear();
  (*streamer)->draw(cam, bands_, offsets, kToLight, false);  // nothing resident yet: the coarse buffer
  const cbh::CoarseBuffer& coarse = (*streamer)->coarse_buffer();
  for (std::uint32_t c = 0; c < package_->info().clusters.size(); ++c) {
    const auto parts = (*streamer)->drawn_parts(c);
    ASSERT_EQ(parts.size(), 1u);
    Aabb want;
    for (std::uint32_t i = 0; i < coarse.cluster_index_count[c]; ++i)
      want.expand(coarse.vertices[coarse.indices[coarse.cluster_first_index[c] + i]].position);
    EXPECT_EQ(parts[0].min, want.min) << "cluster " << c;
    EXPECT_EQ(parts[0].max, want.max) << "cluster " << c;
  }
  settle(**streamer, cam, bands_);
  clear();
  ASSERT_EQ((*streamer)->draw(cam, bands_, offsets, kToLight, false).residency.unavailable, 0u);
  std::uint64_t every_other = 0;  // the triangles of parts 0, 2, 4, ... of every cluster
  std::size_t several = 0;
  for (std::uint32_t c = 0; c < package_->info().clusters.size(); ++c) {
    auto lod = package_->read_lod(c, bands_.cluster_lod(package_->info().clusters[c].bounds, cam.eye));
    ASSERT_TRUE(lod) << lod.error().message;
    const std::uint32_t triangles = lod->index_count() / 3;
    const auto parts = (*streamer)->drawn_parts(c);
    ASSERT_EQ(parts.size(), (triangles + kPart - 1) / kPart) << "cluster " << c;
    several += parts.size() > 1;
    for (std::uint32_t k = 0; k < parts.size(); ++k) {
      Aabb want;
      for (std::uint32_t i = 3 * k * kPart; i < 3 * std::min((k + 1) * kPart, triangles); ++i) {
        std::uint32_t v;
        std::memcpy(&v, lod->indices.data() + std::size_t(i) * sizeof v, sizeof v);
        want.expand(position(lod->fine, v));
        want.expand(position(lod->coarse, v));
      }
      EXPECT_EQ(parts[k].min, want.min) << "cluster " << c << " part " << k;
      EXPECT_EQ(parts[k].max, want.max) << "cluster " << c << " part " << k;
      if (k % 2 == 0) every_other += std::min((k + 1) * kPart, triangles) - k * kPart;
    }
  }
  EXPECT_GT(several, 0u) << "the view should have clusters of more than one part";
  clear();
  pipeline::StreamerFrameStats stats;
  (*streamer)->begin_frame();
  for (std::uint32_t c : (*streamer)->begin_instance(cam, bands_, vec3(0.0f), kToLight, false, stats)) {
    std::vector<std::uint8_t> flags((*streamer)->drawn_parts(c).size());
    for (std::size_t k = 0; k < flags.size(); k += 2) flags[k] = 1;
    (*streamer)->queue_cluster(c, stats, flags);
  }
  (*streamer)->end_instance(stats);
  (*streamer)->end_frame(stats);
  EXPECT_EQ(stats.triangles, every_other);
}

TEST_F(TexturedStreaming, BatchedUntexturedImageIsTheGeometryRenderersImage) {
  // Untextured, the resident buffers draw from shared pages in one multi-draw per
  // page, each draw's LOD by its base instance: pb_geometry's renderer on the same
  // decoded mesh, one draw per cluster with per-draw uniforms, is the reference.
  auto streamer = pipeline::GlStreamer::create(*package_, {});
  ASSERT_TRUE(streamer) << streamer.error().message;
  ASSERT_FALSE((*streamer)->textured());
  auto mesh = pipeline::read_mesh(*package_);
  ASSERT_TRUE(mesh) << mesh.error().message;
  auto geometry = pb_geometry::GlRenderer::create(*mesh);
  ASSERT_TRUE(geometry) << geometry.error().message;
  for (const float distance : {3.0f, 4.75f}) {
    const Camera cam = camera(distance);
    pipeline::StreamerFrameStats stats;
    const Image8 got = settled_frame(**streamer, cam, stats, distance);
    EXPECT_LT(stats.draw_calls, stats.clusters_streamed / 4) << distance << ": batched";
    clear();
    const pb_geometry::DrawStats drawn = geometry->draw(cam, {.bands = bands_, .to_light = kToLight});
    EXPECT_EQ(drawn.triangles, stats.triangles) << distance;
    const Image8 want = gl::read_pixels(*target_);
    ASSERT_GT(covered_pixels(want), std::size_t(kSize * kSize / 5)) << distance;
    EXPECT_EQ(pixels_off_by_more_than(got, want, 0), 0u) << "distance " << distance << " radii";
  }
}

TEST_F(TexturedStreaming, VisibilityBufferShadesWhatTheDrawShades) {
  // The ids pass's target (RG32UI ids, depth and stencil), and the resolve's (colour
  // and the same depth and stencil).
  gl::Texture ids = gl::Texture::create_2d(GL_RG32UI, kSize, kSize);
  gl::Texture color = gl::Texture::create_2d(GL_RGBA8, kSize, kSize);
  gl::Texture depth = gl::Texture::create_2d(GL_DEPTH32F_STENCIL8, kSize, kSize);
  const gl::Attachment ids_target[] = {{GL_COLOR_ATTACHMENT0, ids.id()}, {GL_DEPTH_STENCIL_ATTACHMENT, depth.id()}};
  const gl::Attachment resolve_target[] = {{GL_COLOR_ATTACHMENT0, color.id()},
                                           {GL_DEPTH_STENCIL_ATTACHMENT, depth.id()}};
  auto framebuffer = gl::framebuffer_of(ids_target), resolve_framebuffer = gl::framebuffer_of(resolve_target);
  ASSERT_TRUE(framebuffer) << framebuffer.error().message;
  ASSERT_TRUE(resolve_framebuffer) << resolve_framebuffer.error().message;
  const GLuint fb = framebuffer->id(), resolve_fb = resolve_framebuffer->id();
  const vec3 offsets[] = {vec3(0.0f)};
  for (const bool textured : {true, false}) {
    pipeline::StreamerOptions direct_options;
    direct_options.textured = textured;
    pipeline::StreamerOptions visibility_options = direct_options;
    visibility_options.visibility_tag = 7;
    visibility_options.resolve_shader = "pipeline/shade_resolve.frag";
    auto direct = pipeline::GlStreamer::create(*package_, direct_options);
    auto visibility = pipeline::GlStreamer::create(*package_, visibility_options);
    ASSERT_TRUE(direct) << direct.error().message;
    ASSERT_TRUE(visibility) << visibility.error().message;
    // 3 and 4.75 radii: LODs 0 to 2 morphing; 9 radii: every cluster from the coarse buffer.
    for (const float distance : {3.0f, 4.75f, 9.0f}) {
      const Camera cam = camera(distance);
      settle(**direct, cam, bands_);
      settle(**visibility, cam, bands_);
      pipeline::StreamerFrameStats want_stats;
      const Image8 want = streamed(**direct, cam, want_stats);
      (*visibility)->update(cam, bands_, offsets);
      glBindFramebuffer(GL_FRAMEBUFFER, fb);
      glViewport(0, 0, kSize, kSize);
      const GLuint none[4] = {0, 0, 0, 0};
      glClearBufferuiv(GL_COLOR, 0, none);
      glStencilMask(0xff);
      glClear(GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);
      const pipeline::StreamerFrameStats stats = (*visibility)->draw(cam, bands_, offsets, kToLight, false);
      EXPECT_EQ(stats.triangles, want_stats.triangles) << distance;
      EXPECT_EQ(stats.clusters_via_cbh, want_stats.clusters_via_cbh) << distance;
      glBindFramebuffer(GL_FRAMEBUFFER, resolve_fb);
      const float black[4] = {0.0f, 0.0f, 0.0f, 1.0f};
      glClearBufferfv(GL_COLOR, 0, black);
      EXPECT_GE((*visibility)->resolve(ids.id(), ivec2(kSize), cam), 1);
      Image8 got(kSize, kSize, 4);  // top row first, as gl::read_pixels gives the reference
      std::vector<std::uint8_t> bottom_up(got.pixels.size());
      glPixelStorei(GL_PACK_ALIGNMENT, 1);
      glGetTextureImage(color.id(), 0, GL_RGBA, GL_UNSIGNED_BYTE, GLsizei(bottom_up.size()), bottom_up.data());
      for (int y = 0; y < kSize; ++y)
        std::memcpy(&got.pixels[std::size_t(y) * kSize * 4], &bottom_up[std::size_t(kSize - 1 - y) * kSize * 4],
                    std::size_t(kSize) * 4);
      const std::size_t covered = covered_pixels(want);
      ASSERT_GT(covered, std::size_t(kSize * kSize / 20)) << distance;
      // The same triangles, LODs, texels and light: only the interpolation differs (the
      // rasterizer's attribute planes against the resolve's barycentrics, a few ulps),
      // which moves a bilinear fetch or the lighting by one level on a few pixels (16 of
      // 41,059 at most here). A wrong triangle, vertex, morph weight, LOD or layer moves
      // whole regions by more.
      const std::size_t differ = pixels_off_by_more_than(got, want, 0), off = pixels_off_by_more_than(got, want, 1);
      std::printf("%s, %.2f radii: %zu of %zu pixels differ, %zu by more than 1/255\n",
                  textured ? "textured" : "untextured", double(distance), differ, covered, off);
      EXPECT_EQ(off, 0u) << (textured ? "textured" : "untextured") << ", distance " << distance;
      EXPECT_LE(double(differ), 0.001 * double(covered)) << (textured ? "textured" : "untextured") << ", " << distance;
    }
  }
  EXPECT_EQ(glGetError(), GLenum(GL_NO_ERROR));
}

TEST_F(TexturedStreaming, CoarseBufferDrawsTexturedFromItsAtlas) {
  pipeline::StreamerOptions options;
  options.textured = true;
  auto streamer = pipeline::GlStreamer::create(*package_, options);
  ASSERT_TRUE(streamer) << streamer.error().message;
  ASSERT_TRUE((*streamer)->cbh_textured());
  // 9 radii away every cluster is in the coarsest band (from 2k = 6 radii): all of
  // them go through the coarse buffer, textured from the atlas.
  const Camera cam = camera(9.0f);
  pipeline::StreamerFrameStats stats;
  const Image8 got = streamed(**streamer, cam, stats);
  EXPECT_EQ(stats.clusters_streamed, 0u);
  EXPECT_EQ(stats.clusters_via_cbh, package_->info().clusters.size());
  const Image8 want = reference(cam);  // every cluster's coarsest buffer with its own texture
  std::size_t differing = 0, covered = covered_pixels(want);
  int worst = 0;
  for (std::size_t i = 0; i < want.pixels.size(); i += 4) {
    int d = 0;
    for (std::size_t k = 0; k < 3; ++k) d = std::max(d, std::abs(int(got.pixels[i + k]) - int(want.pixels[i + k])));
    differing += d != 0;
    worst = std::max(worst, d);
  }
  ASSERT_GT(covered, 1000u);
  std::printf("CBH through the atlas: %zu of %zu pixels differ, by up to %d\n", differing, covered, worst);
  // The bounds of pb_texture's own CBH atlas test (tests/pb_texture_gl/coarse_atlas_test.cpp,
  // which derives them): atlas UVs round differently in float by a few ulps, which flips
  // the 8-bit normal map's filter weights by 1/256 on ~1-2% of pixels, at most 2 levels
  // out. An untextured or misplaced atlas differs by far more.
  EXPECT_LE(worst, 2);
  EXPECT_LE(double(differing), 0.03 * double(covered)) << differing << " of " << covered;
}

TEST_F(TexturedStreaming, FallbackBufferDrawsWithItsOwnTextures) {
  pipeline::StreamerOptions options;
  options.textured = true;
  const int lods = package_->info().lod_count;
  // Every LOD 0 buffer fails to load: clusters that want LOD 0 draw their LOD 1 buffer.
  options.loader.inject_failure = [lods](std::uint32_t buffer, int) { return buffer % std::uint32_t(lods) == 0; };
  options.loader.retries = 0;
  auto streamer = pipeline::GlStreamer::create(*package_, options);
  ASSERT_TRUE(streamer) << streamer.error().message;
  std::vector<std::uint32_t> unloadable;
  for (std::uint32_t c = 0; c < package_->info().clusters.size(); ++c) unloadable.push_back(c * std::uint32_t(lods));
  const Camera cam = camera(3.0f);
  settle(**streamer, cam, bands_, unloadable);
  pipeline::StreamerFrameStats stats;
  const Image8 got = streamed(**streamer, cam, stats);
  EXPECT_GT(stats.residency.unavailable, 0u) << "some clusters want LOD 0 at this view";
  EXPECT_EQ(stats.clusters_via_cbh, 0u);
  // LOD 1 everywhere, geomorphed by distance as if selected: what the fallback draws.
  const Image8 want = reference(cam, /*force_lod=*/1);
  EXPECT_EQ(pixels_off_by_more_than(got, want, 0), 0u);
  EXPECT_GT(pixels_off_by_more_than(got, reference(cam), 0), 100u) << "the view should show LOD 0 where it can";
}

TEST_F(TexturedStreaming, ResidencyCountsTexelsAndBudgetsHold) {
  const Camera cam = camera(3.0f);
  const vec3 offsets[] = {vec3(0.0f)};
  pipeline::StreamerOptions plain_options, textured_options;
  textured_options.textured = true;
  auto plain = pipeline::GlStreamer::create(*package_, plain_options);
  auto textured = pipeline::GlStreamer::create(*package_, textured_options);
  ASSERT_TRUE(plain && textured);
  ASSERT_FALSE((*plain)->textured());
  (*plain)->update(cam, bands_, offsets);
  (*textured)->update(cam, bands_, offsets);
  // Texel bytes of the wanted buffers, from the package's texture sizes: a buffer holds
  // its LOD's texture and the next coarser one's, albedo + normals, 4 bytes a texel each.
  const streaming::PackageInfo& info = package_->info();
  std::uint64_t system_texels = 0, video_texels = 0;
  const streaming::Residency& r = (*textured)->residency();
  for (std::uint32_t c = 0; c < info.clusters.size(); ++c)
    for (int lod = 0; lod < info.lod_count; ++lod) {
      std::uint64_t bytes = 0;
      for (int t = lod; t <= std::min(lod + 1, info.lod_count - 1); ++t) {
        const std::uint64_t side = std::uint64_t(info.clusters[c].texture_size >> t);
        bytes += side * side * 8;
      }
      const int p = r.priority(r.index(c, lod));
      EXPECT_EQ(p, (*plain)->residency().priority(r.index(c, lod)));
      system_texels += p >= 1 ? bytes : 0;
      video_texels += p >= 2 ? bytes : 0;
    }
  ASSERT_GT(video_texels, 0u);
  EXPECT_EQ((*textured)->demand().system_bytes - (*plain)->demand().system_bytes, system_texels);
  EXPECT_EQ((*textured)->demand().video_bytes - (*plain)->demand().video_bytes, video_texels);

  // Budgets below what the view wants, flying in and out: never exceeded, textures included.
  pipeline::StreamerOptions tight = textured_options;
  tight.residency.video_budget = (*textured)->demand().video_bytes / 2;
  tight.residency.system_budget = (*textured)->demand().system_bytes * 3 / 4;
  auto small = pipeline::GlStreamer::create(*package_, tight);
  ASSERT_TRUE(small);
  std::uint64_t peak_video = 0;
  for (int frame = 0; frame < 60; ++frame) {
    const float distance = 2.5f + 3.0f * std::abs(std::sin(float(frame) * 0.1f));
    pipeline::StreamerFrameStats stats;
    streamed(**small, camera(distance), stats);
    EXPECT_LE(stats.residency.video_bytes, tight.residency.video_budget) << frame;
    EXPECT_LE(stats.residency.system_bytes, tight.residency.system_budget) << frame;
    peak_video = std::max(peak_video, stats.residency.video_bytes);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  EXPECT_GT(peak_video, tight.residency.video_budget / 2) << "the budget should bind";
}

}  // namespace
