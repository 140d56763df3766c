// BuildOptions::chart_uvs: per-(cluster, vertex) UVs through the simplifier and
// the buffers, pinned vertices, and the provider's errors.
#include <ictinus/pb_geometry/build.hpp>

#include "test_meshes.hpp"

#include <gtest/gtest.h>

#include <set>

using namespace ictinus;
using namespace ictinus::pb_geometry;

namespace {

// A different affine chart per cluster: uv_c(p) = (0.5 p.x + 0.25 c, 0.5 p.y + 0.1).
vec2 chart_uv(const vec3& p, std::uint32_t cluster) {
  return vec2(0.5f * p.x + 0.25f * float(cluster), 0.5f * p.y + 0.1f);
}

ChartUvProvider affine_provider(std::vector<std::uint32_t>* pinned_out = nullptr) {
  return [pinned_out](const Mesh& mesh, std::span<const std::uint32_t> triangle_cluster,
                      std::uint32_t cluster_count) -> Result<ChartUvs> {
    ChartUvs out;
    out.triangle_chart.assign(triangle_cluster.begin(), triangle_cluster.end());
    out.chart_count = cluster_count;
    out.corner_uvs.resize(mesh.indices.size());
    for (std::size_t i = 0; i < mesh.indices.size(); ++i)
      out.corner_uvs[i] = chart_uv(mesh.positions[mesh.indices[i]], triangle_cluster[i / 3]);
    for (std::uint32_t v = 0; v < mesh.vertex_count(); v += 7) out.pinned.push_back(v);
    if (pinned_out) *pinned_out = out.pinned;
    return out;
  };
}

}  // namespace

// Every vertex of cluster c, fine and coarse, at every LOD carries uv_c of its own
// position: the cluster's chart, never a neighbour's, however it was collapsed.
TEST(PbChartUvs, EveryLodCarriesEachClustersOwnUvs) {
  const Mesh grid = testing_meshes::uv_grid(90);
  BuildOptions options;
  options.cluster_triangles = 2048;
  options.chart_uvs = affine_provider();
  auto pm = build_progressive_mesh(grid, options);
  ASSERT_TRUE(pm.ok()) << pm.error().message;
  ASSERT_GT(pm->clusters.size(), 2u);
  EXPECT_TRUE(pm->has_uvs);
  std::size_t wrong = 0, checked = 0, flipped = 0;
  for (std::size_t c = 0; c < pm->clusters.size(); ++c)
    for (const ClusterLod& lod : pm->clusters[c].lods) {
      for (std::size_t j = 0; j < lod.fine.size(); ++j)
        for (const PbVertex* v : {&lod.fine[j], &lod.coarse[j]}) {
          const vec2 want = chart_uv(v->position, std::uint32_t(c));
          wrong += want.x != v->u || want.y != v->v;
          ++checked;
        }
      for (std::size_t i = 0; i < lod.indices.size(); i += 3) {
        const PbVertex &a = lod.fine[lod.indices[i]], &b = lod.fine[lod.indices[i + 1]],
                       &d = lod.fine[lod.indices[i + 2]];
        flipped += !((b.u - a.u) * (d.v - a.v) - (b.v - a.v) * (d.u - a.u) > 0.0f);
      }
    }
  EXPECT_EQ(wrong, 0u) << "of " << checked;
  EXPECT_EQ(flipped, 0u);
}

// A pinned vertex never collapses: it is in every LOD of every cluster it starts in.
TEST(PbChartUvs, PinnedVerticesSurviveEveryLod) {
  const Mesh grid = testing_meshes::uv_grid(90);
  std::vector<std::uint32_t> pinned;
  BuildOptions options;
  options.cluster_triangles = 2048;
  options.chart_uvs = affine_provider(&pinned);
  auto pm = build_progressive_mesh(grid, options);
  ASSERT_TRUE(pm.ok()) << pm.error().message;
  ASSERT_FALSE(pinned.empty());
  std::size_t missing = 0;
  for (const Cluster& cluster : pm->clusters) {
    std::set<std::tuple<float, float, float>> at_lod0;
    for (const PbVertex& v : cluster.lods[0].fine) at_lod0.insert({v.position.x, v.position.y, v.position.z});
    for (std::size_t i = 1; i < cluster.lods.size(); ++i) {
      std::set<std::tuple<float, float, float>> here;
      for (const PbVertex& v : cluster.lods[i].fine) here.insert({v.position.x, v.position.y, v.position.z});
      for (std::uint32_t p : pinned) {
        const vec3 q = grid.positions[p];
        missing += at_lod0.count({q.x, q.y, q.z}) && !here.count({q.x, q.y, q.z});
      }
    }
  }
  EXPECT_EQ(missing, 0u);
}

// A scheduled collapse (an out-of-core seam's) of a chart corner: made where the
// corner is the tip of one triangle (an ear on the border, which goes with it),
// refused where it has more (moving it would bend the chart's outline). A 20x20
// grid in one chart with an ear below its bottom border, both the ear's tip and a
// bottom vertex of two triangles pinned corners, the bottom row locked.
TEST(PbChartUvs, AScheduledCollapseMovesACornerOnlyWhenItIsTheTipOfOneTriangle) {
  Mesh mesh = testing_meshes::uv_grid(20);
  const std::uint32_t a = 10, b = 11, ear = std::uint32_t(mesh.vertex_count()), corner = 5;
  mesh.positions.push_back({0.525f, -0.05f, 0.0f});
  mesh.uvs.push_back({0.525f, 0.0f});
  mesh.normals.push_back({0.0f, 0.0f, 1.0f});
  mesh.indices.insert(mesh.indices.end(), {b, a, ear});  // across the border edge a -> b
  std::vector<std::uint32_t> locked{ear};
  for (std::uint32_t x = 0; x <= 20; ++x) locked.push_back(x);
  const std::vector<ScheduledCollapse> scheduled{{ear, a, 0}, {corner, corner - 1, 0}};
  BuildOptions options;
  options.locked_vertices = locked;
  options.scheduled_collapses = scheduled;
  options.chart_uvs = [&](const Mesh& m, std::span<const std::uint32_t> triangle_cluster,
                          std::uint32_t cluster_count) -> Result<ChartUvs> {
    ChartUvs out;
    out.triangle_chart.assign(triangle_cluster.begin(), triangle_cluster.end());
    out.chart_count = cluster_count;
    for (std::uint32_t v : m.indices) out.corner_uvs.push_back(vec2(m.positions[v]));
    out.pinned = {0, corner, 20, ear, 440, 420};
    return out;
  };
  BuildReport report;
  auto pm = build_progressive_mesh(mesh, options, {}, &report);
  ASSERT_TRUE(pm.ok()) << pm.error().message;
  EXPECT_EQ(report.refused_collapses, std::vector<std::uint32_t>{corner});
  auto has = [&](const ClusterLod& lod, const vec3& p) {
    for (const PbVertex& v : lod.fine)
      if (v.position == p) return true;
    return false;
  };
  for (const Cluster& c : pm->clusters) {
    EXPECT_FALSE(has(c.lods[1], mesh.positions[ear])) << "the ear's tip is still there at LOD 1";
    for (const ClusterLod& lod : c.lods) EXPECT_TRUE(has(lod, mesh.positions[corner])) << "the corner collapsed";
    // At LOD 0 the tip morphs to where it collapses, a.
    const ClusterLod& lod0 = c.lods[0];
    for (std::size_t i = 0; i < lod0.fine.size(); ++i)
      if (lod0.fine[i].position == mesh.positions[ear]) EXPECT_EQ(lod0.coarse[i].position, mesh.positions[a]);
  }
}

TEST(PbChartUvs, ProviderErrorsAndBadAnswersAreOneClearError) {
  const Mesh grid = testing_meshes::uv_grid(20);
  BuildOptions options;
  options.cluster_triangles = 256;
  options.chart_uvs = [](const Mesh&, std::span<const std::uint32_t>, std::uint32_t) -> Result<ChartUvs> {
    return make_error("charts", "cluster 3 is not a disk");
  };
  auto failed = build_progressive_mesh(grid, options);
  ASSERT_FALSE(failed.ok());
  EXPECT_EQ(failed.error().message, "charts: cluster 3 is not a disk");

  // Two UVs for one vertex in one cluster.
  options.chart_uvs = [](const Mesh& mesh, std::span<const std::uint32_t> ids,
                         std::uint32_t count) -> Result<ChartUvs> {
    ChartUvs out{std::vector<std::uint32_t>(ids.begin(), ids.end()),
                 count,
                 {},
                 std::vector<vec2>(mesh.indices.size(), vec2(0.0f)),
                 {}};
    for (std::size_t i = 0; i < out.corner_uvs.size(); ++i) out.corner_uvs[i] = vec2(float(i), 0.0f);
    return out;
  };
  auto inconsistent = build_progressive_mesh(grid, options);
  ASSERT_FALSE(inconsistent.ok());
  EXPECT_NE(inconsistent.error().message.find("two different UVs"), std::string::npos) << inconsistent.error().message;

  options.chart_uvs = [](const Mesh&, std::span<const std::uint32_t> ids, std::uint32_t count) -> Result<ChartUvs> {
    return ChartUvs{std::vector<std::uint32_t>(ids.begin(), ids.end()), count, {}, {}, {}};
  };
  auto short_uvs = build_progressive_mesh(grid, options);
  ASSERT_FALSE(short_uvs.ok());
  EXPECT_NE(short_uvs.error().message.find("corner UVs"), std::string::npos) << short_uvs.error().message;

  options.chart_uvs = [](const Mesh& mesh, std::span<const std::uint32_t> ids, std::uint32_t) -> Result<ChartUvs> {
    return ChartUvs{std::vector<std::uint32_t>(ids.begin(), ids.end()),
                    1000,
                    {},
                    std::vector<vec2>(mesh.indices.size(), vec2(0.0f)),
                    {}};
  };
  auto empty_cluster = build_progressive_mesh(grid, options);
  ASSERT_FALSE(empty_cluster.ok());
  EXPECT_NE(empty_cluster.error().message.find("no triangles"), std::string::npos) << empty_cluster.error().message;
}

// Two charts per cluster (ChartUvs::chart_cluster): each cluster split in halves
// at its mean x, each half with its own affine UVs (chart_uv of the chart id). The
// buffers are the clusters', a seam vertex is one buffer vertex per chart, every
// triangle's corners and every vertex's coarse copy stay in one chart, no UV flips.
TEST(PbChartUvs, SeveralChartsPerClusterKeepEachChartsUvs) {
  const Mesh grid = testing_meshes::uv_grid(90);
  std::uint32_t clusters_given = 0;
  BuildOptions options;
  options.cluster_triangles = 2048;
  options.chart_uvs = [&](const Mesh& mesh, std::span<const std::uint32_t> triangle_cluster,
                          std::uint32_t cluster_count) -> Result<ChartUvs> {
    clusters_given = cluster_count;
    std::vector<double> sum_x(cluster_count, 0.0), count(cluster_count, 0.0);
    auto centroid_x = [&](std::size_t t) {
      return (mesh.positions[mesh.indices[3 * t]].x + mesh.positions[mesh.indices[3 * t + 1]].x +
              mesh.positions[mesh.indices[3 * t + 2]].x) /
             3.0;
    };
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t)
      sum_x[triangle_cluster[t]] += centroid_x(t), count[triangle_cluster[t]] += 1.0;
    ChartUvs out;
    out.chart_count = 2 * cluster_count;
    for (std::uint32_t c = 0; c < cluster_count; ++c) out.chart_cluster.insert(out.chart_cluster.end(), {c, c});
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
      const std::uint32_t c = triangle_cluster[t];
      out.triangle_chart.push_back(2 * c + (centroid_x(t) > sum_x[c] / count[c]));
    }
    for (std::size_t i = 0; i < mesh.indices.size(); ++i)
      out.corner_uvs.push_back(chart_uv(mesh.positions[mesh.indices[i]], out.triangle_chart[i / 3]));
    return out;
  };
  auto pm = build_progressive_mesh(grid, options);
  ASSERT_TRUE(pm.ok()) << pm.error().message;
  ASSERT_GT(clusters_given, 2u);
  EXPECT_EQ(pm->clusters.size(), clusters_given);
  // The chart a vertex's UV was made in (-1: none of its cluster's two).
  auto chart_of = [](const PbVertex& v, std::uint32_t cluster) {
    for (std::uint32_t k : {2 * cluster, 2 * cluster + 1}) {
      const vec2 want = chart_uv(v.position, k);
      if (want.x == v.u && want.y == v.v) return int(k);
    }
    return -1;
  };
  std::size_t foreign = 0, mixed = 0, parent_elsewhere = 0, flipped = 0, seam_copies = 0;
  for (std::uint32_t c = 0; c < pm->clusters.size(); ++c)
    for (const ClusterLod& lod : pm->clusters[c].lods) {
      std::set<std::tuple<float, float, float>> positions;
      for (std::size_t j = 0; j < lod.fine.size(); ++j) {
        const int fine = chart_of(lod.fine[j], c), coarse = chart_of(lod.coarse[j], c);
        foreign += fine < 0 || coarse < 0;
        parent_elsewhere += fine != coarse;
        const vec3 p = lod.fine[j].position;
        seam_copies += !positions.insert({p.x, p.y, p.z}).second;
      }
      for (std::size_t i = 0; i < lod.indices.size(); i += 3) {
        const PbVertex &a = lod.fine[lod.indices[i]], &b = lod.fine[lod.indices[i + 1]],
                       &d = lod.fine[lod.indices[i + 2]];
        mixed += chart_of(a, c) != chart_of(b, c) || chart_of(a, c) != chart_of(d, c);
        flipped += !((b.u - a.u) * (d.v - a.v) - (b.v - a.v) * (d.u - a.u) > 0.0f);
      }
    }
  EXPECT_EQ(foreign, 0u);
  EXPECT_EQ(mixed, 0u);
  EXPECT_EQ(parent_elsewhere, 0u);
  EXPECT_EQ(flipped, 0u);
  EXPECT_GT(seam_copies, pm->clusters.size() * pm->lod_count);  // every cluster LOD has a seam
}

TEST(PbChartUvs, ChartClustersThatLeaveAGapAreOneClearError) {
  const Mesh grid = testing_meshes::uv_grid(20);
  BuildOptions options;
  options.cluster_triangles = 256;
  options.chart_uvs = [](const Mesh& mesh, std::span<const std::uint32_t> ids,
                         std::uint32_t count) -> Result<ChartUvs> {
    ChartUvs out{std::vector<std::uint32_t>(ids.begin(), ids.end()),
                 count,
                 std::vector<std::uint32_t>(count, 0),
                 std::vector<vec2>(mesh.indices.size(), vec2(0.0f)),
                 {}};
    out.chart_cluster.back() = 2;  // cluster 1 gets no chart
    return out;
  };
  auto gap = build_progressive_mesh(grid, options);
  ASSERT_FALSE(gap.ok());
  EXPECT_EQ(gap.error().message, "chart uvs: cluster 1 has no chart");
}
