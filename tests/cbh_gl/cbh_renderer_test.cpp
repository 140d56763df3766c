// cbh_gl on a real headless context: the coarse buffer draws exactly the pixels
// of the clusters' own coarsest static buffers (no pop when a cluster moves into
// the CBH), in one call per range or one multi-draw.
#include <ictinus/cbh/build.hpp>
#include <ictinus/cbh/gl_renderer.hpp>
#include <ictinus/gl/capture.hpp>
#include <ictinus/gl/context.hpp>
#include <ictinus/pb_geometry/build.hpp>
#include <ictinus/pb_geometry/gl_renderer.hpp>

#include "../pb_geometry/test_meshes.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <optional>
#include <set>

using namespace ictinus;

namespace {

class CbhRendererTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto created = gl::Context::create({}, {});
    ASSERT_TRUE(created.ok()) << created.error().message;
    context_ = std::move(*created);
    auto fb = gl::Framebuffer::create(200, 200);
    ASSERT_TRUE(fb.ok());
    target_.emplace(std::move(*fb));
    auto pm = pb_geometry::build_progressive_mesh(pb_geometry::testing_meshes::icosphere(5),
                                                  {.lod_count = 3, .cluster_triangles = 256});
    ASSERT_TRUE(pm.ok()) << pm.error().message;
    mesh_ = std::move(*pm);
    auto coarse = cbh::build_coarse_buffer(mesh_);
    ASSERT_TRUE(coarse.ok()) << coarse.error().message;
    coarse_ = std::move(*coarse);
    auto renderer = cbh::GlRenderer::create(coarse_);
    ASSERT_TRUE(renderer.ok()) << renderer.error().message;
    cbh_.emplace(std::move(*renderer));
    camera_.eye = {0.4f, 0.8f, 2.6f};
    camera_.target = {0, 0, 0};
    camera_.aspect = 1.0f;
    camera_.fit_depth_range(Sphere{{0, 0, 0}, 1.0f});
  }

  Image8 draw_cbh(const cbh::DrawOptions& options, std::span<const cbh::DrawRange> ranges) {
    target_->bind();
    glClearColor(0, 0, 0, 1);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    last_ = cbh_->draw(camera_.view_projection(), ranges, options);
    return gl::read_pixels(*target_);
  }

  std::unique_ptr<gl::Context> context_;
  std::optional<gl::Framebuffer> target_;
  pb_geometry::ProgressiveMesh mesh_;
  cbh::CoarseBuffer coarse_;
  std::optional<cbh::GlRenderer> cbh_;
  cbh::DrawStats last_;
  Camera camera_;
  const vec3 to_light_ = glm::normalize(vec3(0.3f, 1.0f, 0.5f));
};

std::size_t differing_pixels(const Image8& a, const Image8& b) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) n += a.pixels[i] != b.pixels[i];
  return n;
}

std::size_t covered_pixels(const Image8& image) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < image.pixels.size(); i += 4)
    n += image.pixels[i] || image.pixels[i + 1] || image.pixels[i + 2];
  return n;
}

TEST_F(CbhRendererTest, SameImageAsTheCoarsestStaticBuffers) {
  ASSERT_GT(mesh_.clusters.size(), 8u);
  auto pb = pb_geometry::GlRenderer::create(mesh_);
  ASSERT_TRUE(pb.ok()) << pb.error().message;
  target_->bind();
  glClearColor(0, 0, 0, 1);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  pb_geometry::DrawOptions pb_options;
  pb_options.force_lod = mesh_.lod_count - 1;
  pb_options.to_light = to_light_;
  pb->draw(camera_, pb_options);
  const Image8 reference = gl::read_pixels(*target_);
  ASSERT_GT(covered_pixels(reference), 200u * 200u / 10);

  const cbh::DrawRange all[] = {cbh_->everything()};
  const Image8 one_draw = draw_cbh({.to_light = to_light_}, all);
  EXPECT_EQ(last_.draw_calls, 1u);
  EXPECT_EQ(differing_pixels(one_draw, reference), 0u) << "the coarse buffer is not the coarsest static buffers";

  // Per-node ranges (the leaves, as many draws as clusters), and all of them in one multi-draw.
  std::vector<cbh::DrawRange> leaves;
  for (std::uint32_t c : coarse_.tree.cluster_order)
    leaves.push_back({coarse_.tree.nodes[c].first_index, coarse_.tree.nodes[c].index_count, static_cast<int>(c)});
  EXPECT_EQ(differing_pixels(draw_cbh({.to_light = to_light_}, leaves), reference), 0u);
  EXPECT_EQ(last_.draw_calls, leaves.size());
  EXPECT_EQ(differing_pixels(draw_cbh({.to_light = to_light_, .multi_draw_indirect = true}, leaves), reference), 0u);
  EXPECT_EQ(last_.draw_calls, 1u);
}

// The depth buffer of the bound target, row by row.
std::vector<float> read_depth(const gl::Framebuffer& target) {
  std::vector<float> depth(std::size_t(target.width()) * std::size_t(target.height()));
  glBindFramebuffer(GL_READ_FRAMEBUFFER, target.id());
  glReadPixels(0, 0, target.width(), target.height(), GL_DEPTH_COMPONENT, GL_FLOAT, depth.data());
  return depth;
}

TEST_F(CbhRendererTest, CastersWriteTheDepthOfTheWholeCoarseBufferInOneDraw) {
  const cbh::DrawRange all[] = {cbh_->everything()};
  draw_cbh({.to_light = to_light_}, all);
  const std::vector<float> reference = read_depth(*target_);
  std::size_t covered = 0;
  for (float d : reference) covered += d < 1.0f;
  ASSERT_GT(covered, reference.size() / 10);

  target_->bind();
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  const cbh::DrawStats stats = cbh_->draw_casters(camera_.view_projection());
  EXPECT_EQ(stats.draw_calls, 1u);
  EXPECT_EQ(stats.triangles, coarse_.indices.size() / 3);
  const std::vector<float> depth = read_depth(*target_);
  std::size_t differing = 0;
  for (std::size_t i = 0; i < depth.size(); ++i) differing += depth[i] != reference[i];
  EXPECT_EQ(differing, 0u) << "the casters' depth is not the coarse buffer's";
}

TEST_F(CbhRendererTest, NodeColoursTellDrawsApart) {
  std::vector<cbh::DrawRange> leaves;
  for (std::uint32_t c : coarse_.tree.cluster_order)
    leaves.push_back({coarse_.tree.nodes[c].first_index, coarse_.tree.nodes[c].index_count, static_cast<int>(c)});
  for (bool mdi : {false, true}) {
    const Image8 image = draw_cbh({.to_light = to_light_, .node_colors = true, .multi_draw_indirect = mdi}, leaves);
    // Lighting varies within a node, so count distinct hues coarsely: many clusters, many colours.
    std::set<std::uint32_t> colours;
    for (std::size_t i = 0; i < image.pixels.size(); i += 4)
      if (image.pixels[i] || image.pixels[i + 1] || image.pixels[i + 2]) {
        const float sum = float(image.pixels[i]) + float(image.pixels[i + 1]) + float(image.pixels[i + 2]);
        const auto r = static_cast<std::uint32_t>(8.0f * float(image.pixels[i]) / sum);
        const auto g = static_cast<std::uint32_t>(8.0f * float(image.pixels[i + 1]) / sum);
        colours.insert(r * 16 + g);
      }
    EXPECT_GE(colours.size(), 6u) << (mdi ? "multi-draw" : "per-range draws");
  }
}

}  // namespace
