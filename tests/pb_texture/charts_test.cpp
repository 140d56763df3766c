// pb_texture charts through pb_geometry's simplifier: zero flipped UV triangles
// at every LOD of every fetched test mesh, chart outlines that never move (every LOD's
// cluster boundary lies on the LOD 0 outline polygon), Tutte's barycentric
// property, disk splitting, stretch against analytic values and its optimization.
#include <ictinus/core/mesh_ops.hpp>
#include <ictinus/pb_geometry/build.hpp>
#include <ictinus/pb_texture/charts.hpp>

#include "../pb_geometry/test_meshes.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <numeric>
#include <set>

namespace fs = std::filesystem;
using namespace ictinus;
using namespace ictinus::pb_texture;
using pb_geometry::ProgressiveMesh;

namespace {

struct Built {
  Mesh mesh;
  std::shared_ptr<ChartSet> charts = std::make_shared<ChartSet>();
  ProgressiveMesh pm;
};

// Real meshes are cached per process (one ctest process per TEST).
const Built& build(const std::string& name, int cluster_triangles = 8192) {
  static std::map<std::string, Built> cache;
  const std::string key = name + "/" + std::to_string(cluster_triangles);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  Built b;
  b.mesh = pb_geometry::testing_meshes::real_mesh(name);
  pb_geometry::BuildOptions options;
  options.cluster_triangles = cluster_triangles;
  options.threads = 2;
  ChartOptions chart_options;
  chart_options.threads = 2;
  options.chart_uvs = chart_uv_provider(b.charts, chart_options);
  auto pm = pb_geometry::build_progressive_mesh(b.mesh, options);
  EXPECT_TRUE(pm.ok()) << name << ": " << (pm.ok() ? "" : pm.error().message);
  if (pm.ok()) b.pm = std::move(*pm);
  return cache[key] = std::move(b);
}

bool have_data(const std::string& name) { return fs::exists(fs::path(ICTINUS_DATA_DIR) / "meshes" / name); }

float uv_area(const pb_geometry::PbVertex& a, const pb_geometry::PbVertex& b, const pb_geometry::PbVertex& c) {
  return (b.u - a.u) * (c.v - a.v) - (b.v - a.v) * (c.u - a.u);
}

float distance_to_segment(vec2 p, vec2 a, vec2 b) {
  const vec2 d = b - a;
  const float s = std::clamp(glm::dot(p - a, d) / glm::dot(d, d), 0.0f, 1.0f);
  return glm::length(p - (a + d * s));
}

// The LOD 0 outline of a chart: its corners' UVs in loop order.
std::vector<vec2> outline(const Chart& chart) {
  std::vector<vec2> polygon;
  for (std::uint32_t v : chart.corners) polygon.push_back(chart.uv_of(v));
  return polygon;
}

float distance_to_outline(vec2 p, const std::vector<vec2>& polygon) {
  float best = 1e30f;
  for (std::size_t i = 0; i < polygon.size(); ++i)
    best = std::min(best, distance_to_segment(p, polygon[i], polygon[(i + 1) % polygon.size()]));
  return best;
}

// Every LOD of every cluster: no UV triangle with signed area <= 0, and every
// boundary edge (an edge of one triangle of the cluster's LOD) on the outline.
void expect_valid_uvs_at_every_lod(const std::string& name) {
  if (!have_data(name)) GTEST_SKIP() << name << " missing: run scripts/setup.sh";
  const Built& b = build(name);
  ASSERT_FALSE(b.pm.clusters.empty());
  ASSERT_EQ(b.pm.clusters.size(), b.charts->charts.size());
  EXPECT_TRUE(b.pm.has_uvs);
  EXPECT_EQ(flipped_uv_triangles(b.mesh, *b.charts), 0u) << name << ": flipped at the charts";
  for (int lod = 0; lod < b.pm.lod_count; ++lod) {
    std::size_t flipped = 0, off_outline = 0, triangles = 0;
    for (std::size_t c = 0; c < b.pm.clusters.size(); ++c) {
      const pb_geometry::ClusterLod& l = b.pm.clusters[c].lods[std::size_t(lod)];
      const std::vector<vec2> polygon = outline(b.charts->charts[c]);
      std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
      for (std::size_t i = 0; i < l.indices.size(); i += 3) {
        ++triangles;
        flipped += !(uv_area(l.fine[l.indices[i]], l.fine[l.indices[i + 1]], l.fine[l.indices[i + 2]]) > 0.0f);
        for (int k = 0; k < 3; ++k) {
          const std::uint32_t a = l.indices[i + k], e = l.indices[i + (k + 1) % 3];
          ++edges[{std::min(a, e), std::max(a, e)}];
        }
      }
      for (const auto& [edge, count] : edges) {
        if (count != 1) continue;
        const vec2 a(l.fine[edge.first].u, l.fine[edge.first].v), e(l.fine[edge.second].u, l.fine[edge.second].v);
        // Both ends and the midpoint on the outline: the edge runs along a straight side.
        off_outline += distance_to_outline(a, polygon) > 1e-4f || distance_to_outline(e, polygon) > 1e-4f ||
                       distance_to_outline(0.5f * (a + e), polygon) > 1e-4f;
      }
    }
    EXPECT_EQ(flipped, 0u) << name << " LOD " << lod << ": flipped UV triangles of " << triangles;
    EXPECT_EQ(off_outline, 0u) << name << " LOD " << lod << ": boundary edges off the LOD 0 chart outline";
  }
}

}  // namespace

TEST(PbTextureCharts, NoFlippedUvsAndFixedOutlinesBunny) { expect_valid_uvs_at_every_lod("bunny00.off"); }
TEST(PbTextureCharts, NoFlippedUvsAndFixedOutlinesElephant) { expect_valid_uvs_at_every_lod("refined_elephant.off"); }
TEST(PbTextureCharts, NoFlippedUvsAndFixedOutlinesFandisk) { expect_valid_uvs_at_every_lod("fandisk_large.off"); }
TEST(PbTextureCharts, NoFlippedUvsAndFixedOutlinesDragon) { expect_valid_uvs_at_every_lod("ChineseDragon-10kv.off"); }
TEST(PbTextureCharts, NoFlippedUvsAndFixedOutlinesLionHead) { expect_valid_uvs_at_every_lod("lion-head.off"); }

// The LOD 0 UVs of a cluster's buffer are the chart's: a vertex shared by two
// clusters has one UV per cluster, the UV of its own chart.
TEST(PbTextureCharts, BuffersCarryEachClustersOwnChartUvs) {
  if (!have_data("bunny00.off")) GTEST_SKIP() << "bunny00.off missing";
  const Built& b = build("bunny00.off");
  std::map<std::tuple<float, float, float>, std::uint32_t> vertex_at;
  for (std::uint32_t v = 0; v < b.mesh.vertex_count(); ++v)
    vertex_at[{b.mesh.positions[v].x, b.mesh.positions[v].y, b.mesh.positions[v].z}] = v;
  std::size_t wrong = 0, checked = 0;
  for (std::size_t c = 0; c < b.pm.clusters.size(); ++c)
    for (const pb_geometry::PbVertex& v : b.pm.clusters[c].lods[0].fine) {
      const std::uint32_t id = vertex_at.at({v.position.x, v.position.y, v.position.z});
      const vec2 uv = b.charts->charts[c].uv_of(id);
      wrong += uv.x != v.u || uv.y != v.v;
      ++checked;
    }
  EXPECT_EQ(wrong, 0u) << "of " << checked;
}

// Tutte's embedding: with no stretch passes, every interior vertex is exactly the
// average of its neighbours (up to float rounding), and the outline is convex.
TEST(PbTextureCharts, TutteEmbeddingIsTheNeighbourAverageOnAConvexOutline) {
  const Mesh grid = pb_geometry::testing_meshes::uv_grid(24);
  const std::vector<std::uint32_t> one_cluster(grid.triangle_count(), 0);
  ChartOptions options;
  options.stretch_passes = 0;
  auto charts = build_charts(grid, one_cluster, 1, options);
  ASSERT_TRUE(charts.ok()) << charts.error().message;
  ASSERT_EQ(charts->charts.size(), 1u);
  const Chart& chart = charts->charts[0];
  EXPECT_EQ(chart.boundary.size(), 4u * 24u);
  EXPECT_EQ(chart.interior_vertices, 23 * 23);
  EXPECT_EQ(flipped_uv_triangles(grid, *charts), 0u);
  std::map<std::uint32_t, std::set<std::uint32_t>> neighbours;
  for (std::size_t i = 0; i < grid.indices.size(); i += 3)
    for (int k = 0; k < 3; ++k) {
      neighbours[grid.indices[i + k]].insert(grid.indices[i + (k + 1) % 3]);
      neighbours[grid.indices[i + (k + 1) % 3]].insert(grid.indices[i + k]);
    }
  const std::set<std::uint32_t> boundary(chart.boundary.begin(), chart.boundary.end());
  for (const auto& [v, ring] : neighbours) {
    if (boundary.count(v)) continue;
    vec2 mean(0.0f);
    for (std::uint32_t w : ring) mean += chart.uv_of(w);
    mean /= float(ring.size());
    EXPECT_LT(glm::length(mean - chart.uv_of(v)), 1e-5f) << "vertex " << v;
  }
  // Convex, counter-clockwise outline: every corner turns left.
  const std::vector<vec2> polygon = outline(chart);
  ASSERT_GE(polygon.size(), 3u);
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const vec2 a = polygon[i], b = polygon[(i + 1) % polygon.size()], c = polygon[(i + 2) % polygon.size()];
    EXPECT_GT((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x), 0.0f) << "corner " << i;
  }
  // Non-corner boundary vertices lie on the outline's sides.
  for (std::uint32_t v : chart.boundary) EXPECT_LT(distance_to_outline(chart.uv_of(v), polygon), 1e-5f);
}

// ChartOptions::avoid_corners: on a grid in one chart (every corner one the chart
// places freely), the corners leave the listed vertices, the side of the grid
// from x = 0.25 to x = 0.75 along y = 0, where some are without the list; the
// outline stays convex, no UV flips, and every boundary vertex lies on it.
TEST(PbTextureCharts, CornersKeepOffTheVerticesToAvoid) {
  const Mesh grid = pb_geometry::testing_meshes::uv_grid(24);
  const std::vector<std::uint32_t> one_cluster(grid.triangle_count(), 0);
  std::vector<std::uint32_t> side;  // (x, 0) for x in 6..18 of 0..24
  for (std::uint32_t x = 6; x <= 18; ++x) side.push_back(x);
  auto corners_on_side = [&](const Chart& chart) {
    std::size_t on = 0;
    for (std::uint32_t v : chart.corners) on += std::binary_search(side.begin(), side.end(), v);
    return on;
  };
  ChartOptions options;
  auto free = build_charts(grid, one_cluster, 1, options);
  ASSERT_TRUE(free.ok()) << free.error().message;
  ASSERT_EQ(free->charts.size(), 1u);
  ASSERT_GT(corners_on_side(free->charts[0]), 0u) << "no corner on the side to begin with: pick another side";

  options.avoid_corners = side;
  auto avoiding = build_charts(grid, one_cluster, 1, options);
  ASSERT_TRUE(avoiding.ok()) << avoiding.error().message;
  ASSERT_EQ(avoiding->charts.size(), 1u);
  const Chart& chart = avoiding->charts[0];
  EXPECT_EQ(corners_on_side(chart), 0u);
  EXPECT_GE(chart.corners.size(), 4u);
  EXPECT_EQ(flipped_uv_triangles(grid, *avoiding), 0u);
  const std::vector<vec2> polygon = outline(chart);
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const vec2 a = polygon[i], b = polygon[(i + 1) % polygon.size()], c = polygon[(i + 2) % polygon.size()];
    EXPECT_GT((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x), 0.0f) << "corner " << i;
  }
  for (std::uint32_t v : chart.boundary) EXPECT_LT(distance_to_outline(chart.uv_of(v), polygon), 1e-5f);
}

// An open tube (an annulus) is not a disk: it must become several charts, each a
// topological disk (V - E + F = 1), with no flipped triangle.
TEST(PbTextureCharts, NonDiskClusterIsSplitIntoDisks) {
  Mesh tube;
  const int rings = 12, segments = 32;
  for (int r = 0; r <= rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const float a = 6.2831853f * float(s) / float(segments);
      tube.positions.push_back({std::cos(a), float(r) / float(rings) * 2.0f, -std::sin(a)});
    }
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const std::uint32_t i = std::uint32_t(r * segments + s), j = std::uint32_t(r * segments + (s + 1) % segments);
      tube.indices.insert(tube.indices.end(), {i, j, j + segments, i, j + std::uint32_t(segments), i + segments});
    }
  const std::vector<std::uint32_t> one_cluster(tube.triangle_count(), 0);
  auto charts = build_charts(tube, one_cluster, 1);
  ASSERT_TRUE(charts.ok()) << charts.error().message;
  EXPECT_GE(charts->charts.size(), 2u);
  EXPECT_EQ(charts->input_clusters, 1u);
  EXPECT_EQ(flipped_uv_triangles(tube, *charts), 0u);

  for (const Chart& chart : charts->charts) {
    std::set<std::pair<std::uint32_t, std::uint32_t>> edges;
    for (std::uint32_t t : chart.triangles)
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a = tube.indices[3 * t + k], b = tube.indices[3 * t + (k + 1) % 3];
        edges.insert({std::min(a, b), std::max(a, b)});
      }
    EXPECT_EQ(long(chart.vertices.size()) - long(edges.size()) + long(chart.triangles.size()), 1L);
  }
}

// A cluster's stray piece (a few triangles of cluster 1 at the border of cluster
// 0's half, as where a cluster box cuts a part's edge off) is a sliver: it joins the
// neighbouring chart, whose union with it is a disk, instead of becoming a chart of
// its own with three corners or more.
TEST(PbTextureCharts, SliversJoinANeighbouringChart) {
  const Mesh grid = pb_geometry::testing_meshes::uv_grid(20);
  std::vector<std::uint32_t> ids(grid.triangle_count());
  std::size_t stray = 0;
  for (std::size_t t = 0; t < ids.size(); ++t) {
    const vec3 c = (grid.positions[grid.indices[3 * t]] + grid.positions[grid.indices[3 * t + 1]] +
                    grid.positions[grid.indices[3 * t + 2]]) /
                   3.0f;
    const bool piece = c.x > 0.1f && c.x < 0.2f && c.y < 0.05f;
    ids[t] = c.x >= 0.5f || piece ? 1u : 0u;
    stray += piece;
  }
  ASSERT_GE(stray, 2u);
  auto charts = build_charts(grid, ids, 2);
  ASSERT_TRUE(charts.ok()) << charts.error().message;
  EXPECT_EQ(charts->charts.size(), 2u);
  for (const Chart& chart : charts->charts) EXPECT_GT(chart.triangles.size(), 16u);
  EXPECT_EQ(flipped_uv_triangles(grid, *charts), 0u);
}

// A sliver that would reach out of its only neighbour's box stays a chart (and a
// cluster) of its own: a sliver joining a cluster may not make that cluster larger
// than the largest input cluster (half its box's diagonal, pb_geometry's cluster
// radius), which sets the smallest safe LOD band of the whole mesh. Two clusters
// of 10 x 19 cells side by side and a strip of 8 cells under the left one only.
TEST(PbTextureCharts, SliversNeverRaiseTheLargestClusterRadius) {
  constexpr int kCells = 20;
  Mesh mesh;
  std::vector<std::uint32_t> ids;
  std::map<std::pair<int, int>, std::uint32_t> vertex;
  const auto at = [&](int x, int y) {
    auto [it, fresh] = vertex.try_emplace({x, y}, std::uint32_t(mesh.positions.size()));
    if (fresh) mesh.positions.push_back({float(x) / kCells, float(y) / kCells, 0.0f});
    return it->second;
  };
  for (int y = 0; y < kCells; ++y)
    for (int x = 0; x < kCells; ++x) {
      const bool strip = y == 0 && x >= 2 && x < 10;
      if (y == 0 && !strip) continue;
      const std::uint32_t cluster = strip ? 2u : x < kCells / 2 ? 0u : 1u;
      mesh.indices.insert(mesh.indices.end(), {at(x, y), at(x + 1, y), at(x + 1, y + 1)});
      mesh.indices.insert(mesh.indices.end(), {at(x, y), at(x + 1, y + 1), at(x, y + 1)});
      ids.insert(ids.end(), {cluster, cluster});
    }
  compute_vertex_normals(mesh);
  const auto half_diagonals = [&](std::span<const std::uint32_t> triangle_cluster, std::size_t clusters) {
    std::vector<Aabb> boxes(clusters);
    for (std::size_t i = 0; i < mesh.indices.size(); ++i)
      boxes[triangle_cluster[i / 3]].expand(mesh.positions[mesh.indices[i]]);
    std::vector<float> out;
    for (const Aabb& b : boxes) out.push_back(0.5f * glm::length(b.extent()));
    return out;
  };
  const std::vector<float> input = half_diagonals(ids, 3);
  const float largest = *std::max_element(input.begin(), input.end());
  for (bool several : {false, true}) {
    ChartOptions options;
    options.several_charts_per_cluster = several;
    auto charts = build_charts(mesh, ids, 3, options);
    ASSERT_TRUE(charts.ok()) << charts.error().message;
    std::vector<std::uint32_t> cluster(mesh.triangle_count());
    for (std::size_t t = 0; t < cluster.size(); ++t) cluster[t] = charts->chart_cluster[charts->triangle_chart[t]];
    for (float r : half_diagonals(cluster, charts->cluster_count()))
      EXPECT_LE(r, largest) << (several ? "several charts per cluster" : "a chart per cluster");
    EXPECT_EQ(charts->cluster_count(), 3u) << "the strip stays a cluster of its own";
    EXPECT_EQ(flipped_uv_triangles(mesh, *charts), 0u);
  }
}

// Sander et al. 2001: an isometric parametrization has normalized L2 stretch 1
// at any UV scale. uv = (x, 2y) on the unit square: Ss = dp/ds = (1, 0, 0),
// St = dp/dt = (0, 1/2, 0), so L2 = sqrt((1 + 1/4) / 2) = sqrt(5/8); normalized by
// sqrt(A_uv / A_3d) = sqrt(2): sqrt(5/4). A mirrored map is flipped: infinite.
TEST(PbTextureCharts, StretchMatchesAnalyticValues) {
  const Mesh grid = pb_geometry::testing_meshes::uv_grid(4);
  Mesh flat = grid;
  for (vec3& p : flat.positions) p.z = 0.0f;
  std::vector<std::uint32_t> triangles(flat.triangle_count());
  std::iota(triangles.begin(), triangles.end(), 0u);
  std::vector<vec2> same(flat.indices.size()), scaled(flat.indices.size()), squeezed(flat.indices.size()),
      flipped(flat.indices.size());
  for (std::size_t i = 0; i < flat.indices.size(); ++i) {
    const vec3 p = flat.positions[flat.indices[i]];
    same[i] = vec2(p.x, p.y);
    scaled[i] = vec2(p.x, p.y) * 0.01f;
    squeezed[i] = vec2(p.x, 2.0f * p.y);
    flipped[i] = vec2(p.y, p.x);
  }
  EXPECT_NEAR(l2_stretch(flat, triangles, same), 1.0, 1e-6);
  EXPECT_NEAR(l2_stretch(flat, triangles, scaled), 1.0, 1e-5);
  EXPECT_NEAR(l2_stretch(flat, triangles, squeezed), std::sqrt(1.25), 1e-6);
  EXPECT_TRUE(std::isinf(l2_stretch(flat, triangles, flipped)));
}

// Stretch minimization lowers the stretch of every chart that has a movable
// vertex, and never touches one that has none. Mean improvement printed.
TEST(PbTextureCharts, OptimizedStretchIsLowerOnEveryChart) {
  if (!have_data("bunny00.off")) GTEST_SKIP() << "bunny00.off missing";
  const Built& b = build("bunny00.off");
  double improvement = 0.0;
  int optimized = 0;
  for (std::size_t c = 0; c < b.charts->charts.size(); ++c) {
    const Chart& chart = b.charts->charts[c];
    ASSERT_TRUE(std::isfinite(chart.stretch_initial)) << "chart " << c;
    const bool movable = chart.corners.size() < chart.boundary.size() || chart.interior_vertices > 0;
    if (!movable) {
      EXPECT_EQ(chart.stretch, chart.stretch_initial) << "chart " << c;
      continue;
    }
    EXPECT_LT(chart.stretch, chart.stretch_initial) << "chart " << c;
    improvement += 1.0 - chart.stretch / chart.stretch_initial;
    ++optimized;
  }
  ASSERT_GT(optimized, 0);
  std::printf("mean L2 stretch reduction over %d charts: %.1f%%\n", optimized, 100.0 * improvement / optimized);
  RecordProperty("mean_stretch_reduction_percent", std::to_string(100.0 * improvement / optimized));
}

TEST(PbTextureCharts, BadInputIsOneClearError) {
  const Mesh grid = pb_geometry::testing_meshes::uv_grid(4);
  const std::vector<std::uint32_t> short_ids(3, 0);
  auto wrong_size = build_charts(grid, short_ids, 1);
  ASSERT_FALSE(wrong_size.ok());
  EXPECT_NE(wrong_size.error().message.find("cluster ids"), std::string::npos) << wrong_size.error().message;
  std::vector<std::uint32_t> ids(grid.triangle_count(), 0);
  ids[5] = 7;
  auto out_of_range = build_charts(grid, ids, 2);
  ASSERT_FALSE(out_of_range.ok());
  EXPECT_NE(out_of_range.error().message.find("triangle 5"), std::string::npos) << out_of_range.error().message;
  // A closed surface as one cluster is split (it is not a disk), never an error.
  const Mesh sphere = pb_geometry::testing_meshes::icosphere(2);
  auto closed = build_charts(sphere, std::vector<std::uint32_t>(sphere.triangle_count(), 0), 1);
  ASSERT_TRUE(closed.ok()) << closed.error().message;
  EXPECT_GE(closed->charts.size(), 2u);
  EXPECT_EQ(flipped_uv_triangles(sphere, *closed), 0u);
}
