// Half-resolution AO textures (bake.hpp, BakeOptions::ambient_occlusion):
//   - with a synthetic callback (AO = a known function of the point), each LOD 0
//     AO texel inside the chart holds that function at its surface point, every
//     LOD has ((size >> lod) / 2)^2 one-channel texels, LOD i + 1 is the 2x2 box
//     filter of LOD i, and a callback's bad reply is one clear error;
//   - with shlight's Embree caster (as ictinus-pack --ao-texture wires it), on a
//     floor in the inside corner of two tall walls every floor texel sees exactly
//     a quarter of the cosine-weighted sky (AO 1/4: every direction with x < 0 or
//     z < 0 hits a wall), and an open floor sees all of it (AO 1), within 0.02.
#include <ictinus/pb_texture/bake.hpp>
#include <ictinus/pb_texture/charts.hpp>
#include <ictinus/shlight/bake.hpp>

#include "../common/quads.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <numeric>

using namespace ictinus;
using namespace ictinus::pb_texture;

namespace {

// An n x n grid over [x0, x0 + s] x [z0, z0 + s] at y = 0, facing +y.
void add_floor(Mesh& m, int n, float x0, float z0, float s) {
  const auto base = std::uint32_t(m.positions.size());
  for (int z = 0; z <= n; ++z)
    for (int x = 0; x <= n; ++x) {
      m.positions.push_back({x0 + s * float(x) / float(n), 0.0f, z0 + s * float(z) / float(n)});
      m.normals.push_back({0, 1, 0});
    }
  for (int z = 0; z < n; ++z)
    for (int x = 0; x < n; ++x) {
      const std::uint32_t a = base + std::uint32_t(z * (n + 1) + x), b = a + 1, c = a + std::uint32_t(n + 1), d = c + 1;
      m.indices.insert(m.indices.end(), {a, c, b, b, c, d});
    }
}

using test_geometry::add_quad;

constexpr float kWall = 100.0f;  // the walls: 100 long and high against the unit floor

// The floor [0.01, 1.01]^2 (cluster 0) and, with walls, the planes x = 0 and z = 0
// (clusters 1 and 2) around it.
Mesh corner_scene(bool walls) {
  Mesh m;
  add_floor(m, 12, 0.01f, 0.01f, 1.0f);
  if (walls) {
    add_quad(m, {0, 0, 0}, {0, kWall, 0}, {0, kWall, kWall}, {0, 0, kWall}, {1, 0, 0});  // x = 0, facing +x
    add_quad(m, {0, 0, 0}, {kWall, 0, 0}, {kWall, kWall, 0}, {0, kWall, 0}, {0, 0, 1});  // z = 0, facing +z
  }
  return m;
}

// Small textures for 3 LODs with AO.
constexpr TextureLayout kSmall{.lod_count = 3, .occlusion = true, .texel_budget = 1 << 14, .max_size = 128};

Result<ChartSet> charts_of(const Mesh& m, const TextureLayout& layout = kSmall) {
  std::vector<std::uint32_t> clusters(m.triangle_count(), 0);
  for (std::size_t t = 288; t < clusters.size(); ++t)
    clusters[t] = 1 + std::uint32_t(t - 288) / 2;  // 12^2 * 2 floor triangles
  ChartOptions options;
  options.texture = layout;
  return build_charts(m, clusters, clusters.empty() ? 1 : clusters.back() + 1, options);
}

BakeOptions small_bake() {
  BakeOptions o;
  o.lod_count = kSmall.lod_count;
  o.threads = 2;
  return o;
}

// The chart's texels (centres inside a UV triangle) of a side x side texture, with
// the surface point there: the reference for the AO texels.
std::vector<std::pair<int, vec3>> chart_texels(const Mesh& m, const Chart& chart, int side) {
  std::vector<std::pair<int, vec3>> out;
  for (int y = 0; y < side; ++y)
    for (int x = 0; x < side; ++x) {
      const vec2 q((float(x) + 0.5f) / float(side), (float(y) + 0.5f) / float(side));
      for (std::uint32_t t : chart.triangles) {
        const std::uint32_t* i = &m.indices[3 * t];
        const vec2 a = chart.uv_of(i[0]), b = chart.uv_of(i[1]), c = chart.uv_of(i[2]);
        const float area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
        const float wa = ((b.x - q.x) * (c.y - q.y) - (b.y - q.y) * (c.x - q.x)) / area;
        const float wb = ((c.x - q.x) * (a.y - q.y) - (c.y - q.y) * (a.x - q.x)) / area;
        const float wc = 1.0f - wa - wb;
        // Strictly inside (away from edges, where two triangles could claim the centre).
        if (wa > 1e-4f && wb > 1e-4f && wc > 1e-4f) {
          out.emplace_back(y * side + x, m.positions[i[0]] * wa + m.positions[i[1]] * wb + m.positions[i[2]] * wc);
          break;
        }
      }
    }
  return out;
}

}  // namespace

TEST(PbTextureAo, TexelsHoldTheCallbacksValueAtTheirSurfacePointAndMipDown) {
  const Mesh m = corner_scene(false);
  auto charts = charts_of(m);
  ASSERT_TRUE(charts.ok()) << charts.error().message;
  BakeOptions o = small_bake();
  std::size_t calls = 0, points = 0;
  std::uint32_t expected_first = 0;
  o.ambient_occlusion = [&](std::span<const vec3> p, std::span<const vec3> n,
                            std::uint32_t first) -> Result<std::vector<float>> {
    EXPECT_EQ(first, expected_first);
    expected_first += std::uint32_t(p.size());
    ++calls;
    points += p.size();
    std::vector<float> ao(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
      EXPECT_NEAR(glm::length(n[i]), 1.0f, 1e-5f);
      EXPECT_GT(n[i].y, 0.999f);
      ao[i] = 0.2f + 0.6f * std::clamp(p[i].x, 0.0f, 1.0f);  // a known function of the point
    }
    return ao;
  };
  auto textures = bake_textures(m, *charts, o);
  ASSERT_TRUE(textures.ok()) << textures.error().message;
  EXPECT_EQ(calls, charts->charts.size());
  EXPECT_GT(points, 0u);
  for (std::size_t c = 0; c < textures->clusters.size(); ++c) {
    const ClusterTexture& t = textures->clusters[c];
    EXPECT_GE(t.size, 1 << o.lod_count) << "the coarsest AO level needs a texel";
    ASSERT_EQ(t.occlusion.size(), std::size_t(o.lod_count));
    for (int lod = 0; lod < o.lod_count; ++lod) {
      const Image8& level = t.occlusion[std::size_t(lod)];
      EXPECT_EQ(level.width, (t.size >> lod) / 2);
      EXPECT_EQ(level.height, (t.size >> lod) / 2);
      EXPECT_EQ(level.channels, 1);
      if (lod == 0) continue;
      // 2x2 box filter of the finer level (8-bit: within the rounding of both).
      const Image8& finer = t.occlusion[std::size_t(lod - 1)];
      int worst = 0;
      for (int y = 0; y < level.height; ++y)
        for (int x = 0; x < level.width; ++x) {
          const double mean = 0.25 * (finer.at(2 * x, 2 * y, 0) + finer.at(2 * x + 1, 2 * y, 0) +
                                      finer.at(2 * x, 2 * y + 1, 0) + finer.at(2 * x + 1, 2 * y + 1, 0));
          worst = std::max(worst, int(std::lround(std::abs(mean - level.at(x, y, 0)) * 4.0)));
        }
      EXPECT_LE(worst, 4) << "cluster " << c << " LOD " << lod << " (in quarter steps)";
    }
    // LOD 0: the function at the texel's surface point, within 8-bit rounding.
    const int side = t.size / 2;
    std::size_t checked = 0;
    for (const auto& [index, p] : chart_texels(m, charts->charts[c], side)) {
      const float expected = 0.2f + 0.6f * std::clamp(p.x, 0.0f, 1.0f);
      EXPECT_NEAR(t.occlusion[0].pixels[std::size_t(index)] / 255.0f, expected, 0.6f / 255.0f + 1e-4f)
          << "cluster " << c << " texel " << index;
      ++checked;
    }
    EXPECT_GT(checked, std::size_t(side * side / 3));
  }
  // No callback: no occlusion textures.
  auto plain = bake_textures(m, *charts, small_bake());
  ASSERT_TRUE(plain.ok());
  for (const ClusterTexture& t : plain->clusters) EXPECT_TRUE(t.occlusion.empty());
}

TEST(PbTextureAo, BadCallbackRepliesAreOneClearError) {
  const Mesh m = corner_scene(false);
  auto charts = charts_of(m);
  ASSERT_TRUE(charts.ok());
  BakeOptions o = small_bake();
  o.ambient_occlusion = [](std::span<const vec3> p, std::span<const vec3>,
                           std::uint32_t) -> Result<std::vector<float>> {
    return std::vector<float>(p.size() + 1, 1.0f);
  };
  auto wrong_size = bake_textures(m, *charts, o);
  ASSERT_FALSE(wrong_size.ok());
  EXPECT_NE(wrong_size.error().message.find("ambient occlusion"), std::string::npos) << wrong_size.error().message;
  o.ambient_occlusion = [](std::span<const vec3> p, std::span<const vec3>,
                           std::uint32_t) -> Result<std::vector<float>> { return std::vector<float>(p.size(), 1.5f); };
  auto out_of_range = bake_textures(m, *charts, o);
  ASSERT_FALSE(out_of_range.ok());
  EXPECT_NE(out_of_range.error().message.find("outside [0, 1]"), std::string::npos) << out_of_range.error().message;
  o.ambient_occlusion = [](std::span<const vec3>, std::span<const vec3>, std::uint32_t) -> Result<std::vector<float>> {
    return make_error("caster", "broken");
  };
  auto failed = bake_textures(m, *charts, o);
  ASSERT_FALSE(failed.ok());
  EXPECT_NE(failed.error().message.find("caster: broken"), std::string::npos) << failed.error().message;
  TextureLayout tiny = kSmall;
  tiny.max_size = 4;  // below 2^lod_count = 8
  auto small = charts_of(m, tiny);
  ASSERT_FALSE(small.ok());
  EXPECT_NE(small.error().message.find("max_size"), std::string::npos) << small.error().message;
  // Textures laid out without AO are too small for it.
  TextureLayout no_ao = kSmall;
  no_ao.occlusion = false;
  no_ao.texel_budget = 1;
  auto without = charts_of(m, no_ao);
  ASSERT_TRUE(without.ok()) << without.error().message;
  o = small_bake();
  o.ambient_occlusion = [](std::span<const vec3> p, std::span<const vec3>,
                           std::uint32_t) -> Result<std::vector<float>> { return std::vector<float>(p.size(), 1.0f); };
  auto below = bake_textures(m, *without, o);
  ASSERT_FALSE(below.ok());
  EXPECT_NE(below.error().message.find("for AO textures"), std::string::npos) << below.error().message;
}

// The floor in the inside corner of two tall walls: AO 1/4 at every floor texel
// (the walls are 100 long and high, so 1/4 up to about 1e-4); alone: 1. Within
// 0.02 (2 % of the AO range) per texel with 512 rays.
TEST(PbTextureAo, EmbreeAoTexelsMatchTheAnalyticCorner) {
  for (const bool walls : {true, false}) {
    const Mesh m = corner_scene(walls);
    TextureLayout layout = kSmall;
    layout.texel_budget = 1 << 24;  // the walls' 20000x area share, capped at max_size: the floor gets 32^2
    auto charts = charts_of(m, layout);
    ASSERT_TRUE(charts.ok()) << charts.error().message;
    shlight::AoBakeOptions ao_options;
    ao_options.rays_per_vertex = 512;
    ao_options.bias = 1e-6f;
    auto caster = shlight::AoCaster::create(m, ao_options);
    ASSERT_TRUE(caster.ok()) << caster.error().message;
    BakeOptions o = small_bake();
    o.ambient_occlusion = [&](std::span<const vec3> p, std::span<const vec3> n, std::uint32_t first) {
      return caster->occlusion(p, n, nullptr, first);
    };
    auto textures = bake_textures(m, *charts, o);
    ASSERT_TRUE(textures.ok()) << textures.error().message;
    // The floor is chart 0 (its triangles come first).
    std::size_t floor_chart = charts->triangle_chart[0];
    const ClusterTexture& t = textures->clusters[floor_chart];
    const float expected = walls ? 0.25f : 1.0f;
    double worst = 0.0, sum = 0.0;
    std::size_t n = 0;
    for (const auto& [index, p] : chart_texels(m, charts->charts[floor_chart], t.size / 2)) {
      const double value = t.occlusion[0].pixels[std::size_t(index)] / 255.0;
      worst = std::max(worst, std::abs(value - expected));
      sum += value;
      ++n;
    }
    ASSERT_GT(n, 10u);
    std::printf("%s: %zu floor AO texels, mean %.4f, worst |AO - %.2f| = %.4f\n",
                walls ? "inside corner" : "open floor", n, sum / double(n), expected, worst);
    // 2 % of the AO range, as shlight's own analytic AO tests; the mean (ray noise averages out) 4x tighter.
    EXPECT_LE(worst, 0.02) << (walls ? "inside corner" : "open floor");
    EXPECT_NEAR(sum / double(n), expected, 0.005) << (walls ? "inside corner" : "open floor");
  }
}
