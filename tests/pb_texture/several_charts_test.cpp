// Several charts per cluster (ChartOptions::several_charts_per_cluster): a scene
// of small closed parts keeps its clusters, each cluster's charts are packed into
// its one texture, and no texel any LOD may sample for a chart holds another
// chart's colour.
#include <ictinus/pb_geometry/build.hpp>
#include <ictinus/pb_texture/bake.hpp>
#include <ictinus/pb_texture/charts.hpp>
#include <ictinus/pb_texture/pack.hpp>

#include "../pb_geometry/test_meshes.hpp"

#include <gtest/gtest.h>

#include <cstdlib>

using namespace ictinus;
using namespace ictinus::pb_texture;

namespace {

constexpr int kParts = 6;
const vec4 kColours[kParts] = {{1, 0, 0, 1}, {0, 1, 0, 1}, {0, 0, 1, 1}, {1, 1, 0, 1}, {0, 1, 1, 1}, {1, 0, 1, 1}};

// Six closed spheres in a row, each in its own colour: none is a disk, so each
// needs two charts or more.
Mesh spheres() {
  Mesh out;
  const Mesh sphere = pb_geometry::testing_meshes::icosphere(3);
  for (int p = 0; p < kParts; ++p) {
    const std::uint32_t base = std::uint32_t(out.positions.size());
    for (const vec3& v : sphere.positions) {
      out.positions.push_back(v + vec3(3.0f * float(p), 0.0f, 0.0f));
      out.colors.push_back(kColours[p]);
    }
    for (std::uint32_t i : sphere.indices) out.indices.push_back(base + i);
  }
  return out;
}

struct Built {
  Mesh mesh = spheres();
  std::shared_ptr<ChartSet> charts = std::make_shared<ChartSet>();
  std::uint32_t input_clusters = 0;
  pb_geometry::ProgressiveMesh pm;
  std::string error;
};

Built build(bool several) {
  Built b;
  ChartOptions options;
  options.several_charts_per_cluster = several;
  options.texture = {.lod_count = 3, .texel_budget = 1 << 16};
  options.threads = 2;
  const pb_geometry::ChartUvProvider charts = chart_uv_provider(b.charts, options);
  pb_geometry::BuildOptions build;
  build.lod_count = 3;
  build.cluster_triangles = 2 * 1280;  // about two spheres per cluster
  build.threads = 2;
  build.chart_uvs = [&](const Mesh& mesh, std::span<const std::uint32_t> ids, std::uint32_t count) {
    b.input_clusters = count;
    return charts(mesh, ids, count);
  };
  auto pm = pb_geometry::build_progressive_mesh(b.mesh, build);
  if (!pm)
    b.error = pm.error().message;
  else
    b.pm = std::move(*pm);
  return b;
}

std::vector<vec2> uv_triangles(const Mesh& mesh, const Chart& chart) {
  std::vector<vec2> out;
  for (std::uint32_t t : chart.triangles)
    for (int k = 0; k < 3; ++k) out.push_back(chart.uv_of(mesh.indices[3 * std::size_t(t) + k]));
  return out;
}

}  // namespace

TEST(PbTextureSeveralCharts, ClustersStayWholeAndShareOneTexture) {
  const Built split = build(false), whole = build(true);
  ASSERT_TRUE(split.error.empty()) << split.error;
  ASSERT_TRUE(whole.error.empty()) << whole.error;
  ASSERT_GE(whole.input_clusters, 2u);
  // One cluster per chart by default; with several, the input clusters, each
  // holding charts of more than one sphere.
  EXPECT_EQ(split.pm.clusters.size(), split.charts->charts.size());
  EXPECT_EQ(whole.pm.clusters.size(), whole.input_clusters);
  EXPECT_EQ(whole.charts->cluster_count(), whole.input_clusters);
  EXPECT_GE(whole.charts->charts.size(), 2u * kParts);
  EXPECT_EQ(flipped_uv_triangles(whole.mesh, *whole.charts), 0u);
  // Every LOD's buffers: UVs in [0, 1], none flipped, and the LODs get coarser.
  std::size_t flipped = 0, outside = 0;
  for (const pb_geometry::Cluster& cluster : whole.pm.clusters) {
    EXPECT_LT(cluster.lods.back().fine.size(), cluster.lods.front().fine.size() / 2);
    for (const pb_geometry::ClusterLod& lod : cluster.lods) {
      for (const pb_geometry::PbVertex& v : lod.fine) outside += !(v.u >= 0 && v.u <= 1 && v.v >= 0 && v.v <= 1);
      for (std::size_t i = 0; i < lod.indices.size(); i += 3) {
        const auto &a = lod.fine[lod.indices[i]], &b = lod.fine[lod.indices[i + 1]], &d = lod.fine[lod.indices[i + 2]];
        flipped += !((b.u - a.u) * (d.v - a.v) - (b.v - a.v) * (d.u - a.u) > 0.0f);
      }
    }
  }
  EXPECT_EQ(flipped, 0u);
  EXPECT_EQ(outside, 0u);
  // The layout: no texel of a cluster's coarsest grid in two charts' footprints.
  for (std::size_t k = 0; k < whole.charts->cluster_count(); ++k) {
    const int grid = whole.charts->texture_sizes[k] >> (whole.charts->texture.lod_count - 1);
    std::vector<int> users(std::size_t(grid + 2) * std::size_t(grid + 2), 0);
    for (std::size_t c = 0; c < whole.charts->charts.size(); ++c) {
      if (whole.charts->chart_cluster[c] != k) continue;
      const ChartMask m = bilinear_footprint(uv_triangles(whole.mesh, whole.charts->charts[c]), grid);
      for (int y = 0; y < m.height; ++y)
        for (int x = 0; x < m.width; ++x)
          if (m.at(x, y))
            ++users[std::size_t(y + m.origin_y + 1) * std::size_t(grid + 2) + std::size_t(x + m.origin_x + 1)];
    }
    EXPECT_LE(*std::max_element(users.begin(), users.end()), 1) << "cluster " << k << ", grid " << grid;
  }
}

// Every texel bilinear filtering may read for a chart, at every LOD's mip, has the
// colour of that chart's sphere: nothing bled in from a neighbouring chart.
TEST(PbTextureSeveralCharts, NoMipLevelMixesTwoCharts) {
  const Built whole = build(true);
  ASSERT_TRUE(whole.error.empty()) << whole.error;
  BakeOptions bake;
  bake.lod_count = 3;
  bake.material = MaterialSource::kVertexColors;
  bake.threads = 2;
  auto textures = bake_textures(whole.mesh, *whole.charts, bake);
  ASSERT_TRUE(textures.ok()) << textures.error().message;
  ASSERT_EQ(textures->clusters.size(), whole.pm.clusters.size());
  const std::size_t part_vertices = whole.mesh.vertex_count() / kParts;
  std::size_t checked = 0, wrong = 0;
  for (std::size_t c = 0; c < whole.charts->charts.size(); ++c) {
    const Chart& chart = whole.charts->charts[c];
    const vec4 colour = kColours[chart.vertices.front() / part_vertices];
    const ClusterTexture& texture = textures->clusters[whole.charts->chart_cluster[c]];
    for (int lod = 0; lod < bake.lod_count; ++lod) {
      const Image8& image = texture.albedo[std::size_t(lod)];
      const ChartMask m = bilinear_footprint(uv_triangles(whole.mesh, chart), image.width);
      for (int y = 0; y < m.height; ++y)
        for (int x = 0; x < m.width; ++x) {
          const int tx = std::clamp(x + m.origin_x, 0, image.width - 1),
                    ty = std::clamp(y + m.origin_y, 0, image.height - 1);
          if (!m.at(x, y)) continue;
          ++checked;
          for (int ch = 0; ch < 3; ++ch)
            wrong += std::abs(int(image.at(tx, ty, ch)) - int(std::lround(colour[ch] * 255.0f))) > 1;
        }
    }
  }
  EXPECT_GT(checked, 1000u);
  EXPECT_EQ(wrong, 0u) << "of " << checked;
}

TEST(PbTextureSeveralCharts, MoreLodsThanTheLayoutIsOneClearError) {
  const Built whole = build(true);
  ASSERT_TRUE(whole.error.empty()) << whole.error;
  BakeOptions bake;
  bake.lod_count = 4;  // laid out for 3
  bake.material = MaterialSource::kVertexColors;
  auto textures = bake_textures(whole.mesh, *whole.charts, bake);
  ASSERT_FALSE(textures.ok());
  EXPECT_NE(textures.error().message.find("laid out for 3 LODs"), std::string::npos) << textures.error().message;
}
