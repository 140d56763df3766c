// The CBH atlas (pack.hpp, build_coarse_atlas / rewrite_coarse_uvs) on a textured
// icosphere: for random points of every cluster's coarsest triangles, the
// bilinear sample of the cluster's coarsest texture (GL_LINEAR + clamp-to-edge,
// evaluated here in integer arithmetic with 8-bit weights, independently of the
// atlas code) equals the bilinear sample of the atlas at the mapped point,
// exactly, for albedo and normals, and reads only the cluster's own atlas
// texels; the rewritten coarse buffer UVs are those points; errors for
// mismatched inputs.
#include <ictinus/cbh/build.hpp>
#include <ictinus/pb_texture/pack.hpp>

#include "textured_sphere.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>

using namespace ictinus;
using namespace ictinus::pb_texture;

namespace {

constexpr int kFrac = 256;  // fixed point: 1/256 texel

// Bilinear sample at fixed-point texel position p (units 1/256 texel): taps at
// floor(p - 0.5) and +1, weights of 8 bits; `clamp` emulates GL_CLAMP_TO_EDGE,
// else a tap outside the image fails the test. Returns sum(weight * texel) per
// channel (no rounding: equal sums mean equal filtered values).
std::array<int, 4> bilinear(const Image8& image, ivec2 p, bool clamp, std::vector<ivec2>* taps = nullptr) {
  const int ax = p.x - kFrac / 2, ay = p.y - kFrac / 2;
  const int x0 = ax >= 0 ? ax / kFrac : -((-ax + kFrac - 1) / kFrac);
  const int y0 = ay >= 0 ? ay / kFrac : -((-ay + kFrac - 1) / kFrac);
  const int fx = ax - x0 * kFrac, fy = ay - y0 * kFrac;
  std::array<int, 4> sum{};
  for (int dy = 0; dy < 2; ++dy)
    for (int dx = 0; dx < 2; ++dx) {
      const int w = (dx ? fx : kFrac - fx) * (dy ? fy : kFrac - fy);
      int x = x0 + dx, y = y0 + dy;
      if (clamp) {
        x = std::clamp(x, 0, image.width - 1);
        y = std::clamp(y, 0, image.height - 1);
      } else {
        EXPECT_TRUE(x >= 0 && y >= 0 && x < image.width && y < image.height) << x << ", " << y;
        if (x < 0 || y < 0 || x >= image.width || y >= image.height) return sum;
      }
      if (w != 0 && taps) taps->push_back({x, y});
      for (int k = 0; k < 4; ++k) sum[std::size_t(k)] += w * int(image.at(x, y, k));
    }
  return sum;
}

class CoarseAtlasTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto& s = atlas_testing::textured_sphere();
    ASSERT_TRUE(s.error.empty()) << s.error;
    ASSERT_GT(s.pm.clusters.size(), 10u);
    auto atlas = build_coarse_atlas(s.pm, s.textures);
    ASSERT_TRUE(atlas.ok()) << atlas.error().message;
    atlas_ = std::move(*atlas);
  }
  CoarseAtlas atlas_;
};

TEST_F(CoarseAtlasTest, SamplesThroughTheAtlasEqualTheClusterTextures) {
  const auto& s = atlas_testing::textured_sphere();
  const std::size_t coarsest = std::size_t(s.pm.lod_count - 1);
  ASSERT_EQ(atlas_.charts.size(), s.pm.clusters.size());
  ASSERT_EQ(atlas_.albedo.width, atlas_.size);
  // Owner of each atlas texel, from the placements (-1: free).
  std::vector<int> owner(std::size_t(atlas_.size) * std::size_t(atlas_.size), -1);
  for (std::size_t c = 0; c < atlas_.charts.size(); ++c) {
    const auto& chart = atlas_.charts[c];
    const ChartMask turned = rotate_mask(chart.mask, chart.placement.rotation);
    for (int y = 0; y < turned.height; ++y)
      for (int x = 0; x < turned.width; ++x)
        if (turned.at(x, y)) {
          int& o =
              owner[std::size_t(chart.placement.y + y) * std::size_t(atlas_.size) + std::size_t(chart.placement.x + x)];
          ASSERT_EQ(o, -1) << "charts overlap in the atlas";
          o = int(c);
        }
  }
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u01(0.0f, 1.0f);
  std::size_t samples = 0, rotated = 0;
  for (std::size_t c = 0; c < s.pm.clusters.size(); ++c) {
    const pb_geometry::ClusterLod& lod = s.pm.clusters[c].lods[coarsest];
    const Image8& albedo = s.textures.clusters[c].albedo[coarsest];
    const Image8& normal = s.textures.clusters[c].normal[coarsest];
    const int size = albedo.width;
    ASSERT_EQ(atlas_.charts[c].source_size, size);
    rotated += atlas_.charts[c].placement.rotation != 0;
    const std::size_t triangles = lod.indices.size() / 3;
    for (int i = 0; i < 300; ++i) {
      const std::size_t t = std::size_t(rng() % triangles);
      float a = u01(rng), b = u01(rng);
      if (a + b > 1.0f) a = 1.0f - a, b = 1.0f - b;
      const auto uv = [&](int k) {
        const auto& v = lod.fine[lod.indices[3 * t + std::size_t(k)]];
        return vec2(v.u, v.v);
      };
      const vec2 q = (uv(0) * (1.0f - a - b) + uv(1) * a + uv(2) * b) * float(size);
      const ivec2 p{int(std::lround(q.x * kFrac)), int(std::lround(q.y * kFrac))};
      // The same point in the atlas: integer offsets and quarter turns keep it on the 1/256 grid.
      const vec2 mapped = atlas_.to_atlas(c, vec2(p) / float(kFrac)) * float(kFrac);
      const ivec2 pa{int(mapped.x), int(mapped.y)};
      ASSERT_EQ(vec2(pa), mapped) << "the atlas mapping left the texel grid";
      std::vector<ivec2> taps;
      EXPECT_EQ(bilinear(atlas_.albedo, pa, false, &taps), bilinear(albedo, p, true)) << "cluster " << c;
      EXPECT_EQ(bilinear(atlas_.normal, pa, false), bilinear(normal, p, true)) << "cluster " << c;
      for (const ivec2& tap : taps)
        ASSERT_EQ(owner[std::size_t(tap.y) * std::size_t(atlas_.size) + std::size_t(tap.x)], int(c))
            << "cluster " << c << " reads a texel it does not own";
      ++samples;
    }
  }
  EXPECT_EQ(samples, 300 * s.pm.clusters.size());
  EXPECT_GT(rotated, 0u) << "no chart was rotated: the rotation path is untested";
  EXPECT_GT(atlas_.efficiency, 0.5);
  EXPECT_LE(atlas_.efficiency, 1.0);
}

TEST_F(CoarseAtlasTest, RewrittenUvsAreTheAtlasPoints) {
  const auto& s = atlas_testing::textured_sphere();
  auto built = cbh::build_coarse_buffer(s.pm);
  ASSERT_TRUE(built.ok()) << built.error().message;
  cbh::CoarseBuffer coarse = std::move(*built);
  const cbh::CoarseBuffer before = coarse;
  ASSERT_TRUE(rewrite_coarse_uvs(atlas_, coarse).ok());
  const float size = float(atlas_.size);
  for (std::size_t c = 0; c < s.pm.clusters.size(); ++c) {
    const float source = float(atlas_.charts[c].source_size);
    for (std::uint32_t i = coarse.cluster_first_index[c];
         i < coarse.cluster_first_index[c] + coarse.cluster_index_count[c]; ++i) {
      const auto& old_vertex = before.vertices[coarse.indices[i]];
      const auto& new_vertex = coarse.vertices[coarse.indices[i]];
      EXPECT_EQ(new_vertex.position, old_vertex.position);
      EXPECT_EQ(new_vertex.normal, old_vertex.normal);
      // Same texel position: within float rounding (a few ulps of the atlas side).
      const vec2 expected = atlas_.to_atlas(c, vec2(old_vertex.u, old_vertex.v) * source);
      EXPECT_NEAR(new_vertex.u * size, expected.x, 1e-3f);
      EXPECT_NEAR(new_vertex.v * size, expected.y, 1e-3f);
      EXPECT_GE(new_vertex.u, 0.0f);
      EXPECT_LE(new_vertex.u, 1.0f);
    }
  }
  // The wrong atlas: an error, not a silent rewrite.
  CoarseAtlas wrong = atlas_;
  wrong.charts.pop_back();
  EXPECT_FALSE(rewrite_coarse_uvs(wrong, coarse).ok());
}

TEST(CoarseAtlasErrors, MismatchedTexturesAreErrors) {
  const auto& s = atlas_testing::textured_sphere();
  ASSERT_TRUE(s.error.empty()) << s.error;
  TextureSet fewer = s.textures;
  fewer.clusters.pop_back();
  auto a = build_coarse_atlas(s.pm, fewer);
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.error().message.find("coarse atlas"), std::string::npos);
  TextureSet lods = s.textures;
  lods.lod_count = 2;
  EXPECT_FALSE(build_coarse_atlas(s.pm, lods).ok());
  TextureSet small = s.textures;
  small.clusters[0].albedo.back() = Image8(1, 1, 4);
  auto b = build_coarse_atlas(s.pm, small);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().message.find("cluster 0"), std::string::npos) << b.error().message;
  // No clusters: an empty atlas.
  auto empty = build_coarse_atlas(pb_geometry::ProgressiveMesh{.lod_count = 1}, TextureSet{.lod_count = 1});
  ASSERT_TRUE(empty.ok()) << empty.error().message;
  EXPECT_EQ(empty->size, 0);
}

}  // namespace
