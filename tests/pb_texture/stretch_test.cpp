// Coarse-to-fine stretch minimization and the stretch bound that splits charts
// (charts.hpp steps 5 and 6), on procedural surfaces with known behaviour:
//   - a hemisphere as one chart: the hierarchy is really used (several levels,
//     no fallback), never flips a triangle, and with 2 sweeps per level gets
//     closer to the converged optimum (600 single-level sweeps) than 8
//     single-level sweeps do;
//   - a sphere with a small hole (a "near-closed cap", a disk that one chart
//     cannot flatten within a tight bound) is split for its stretch; each piece
//     ends below the bound, and its record names the stretch of the chart it
//     came from;
//   - a gently curved flat patch is not split at the same bound;
//   - uv_overlap, the check that an optimized chart is still an embedding, sees a
//     vertex moved out of its outline.
#include <ictinus/core/mesh_ops.hpp>
#include <ictinus/pb_texture/charts.hpp>

#include "../pb_geometry/test_meshes.hpp"

#include <gtest/gtest.h>

#include <cstdio>

using namespace ictinus;
using namespace ictinus::pb_texture;

namespace {

// The icosphere's triangles whose centroid has y below `y_max` (unreferenced
// vertices stay), turned so that an icosahedron vertex is its top.
Mesh sphere_below(int subdivisions, float y_max) {
  Mesh sphere = pb_geometry::testing_meshes::icosphere(subdivisions);
  const vec3 top = sphere.positions[0];  // (-1, golden ratio, 0) normalized: rotate it onto +y about z
  const float c = top.y, s = top.x;      // cos and sin of the turn from top to +y
  for (vec3& p : sphere.positions) p = vec3(c * p.x - s * p.y, s * p.x + c * p.y, p.z);
  std::vector<std::uint32_t> kept;
  for (std::size_t i = 0; i < sphere.indices.size(); i += 3) {
    const vec3 centroid = (sphere.positions[sphere.indices[i]] + sphere.positions[sphere.indices[i + 1]] +
                           sphere.positions[sphere.indices[i + 2]]) /
                          3.0f;
    if (centroid.y < y_max)
      kept.insert(kept.end(), sphere.indices.begin() + std::ptrdiff_t(i),
                  sphere.indices.begin() + std::ptrdiff_t(i) + 3);
  }
  sphere.indices = std::move(kept);
  compute_vertex_normals(sphere);
  return sphere;
}

Result<ChartSet> one_cluster(const Mesh& mesh, const ChartOptions& options) {
  return build_charts(mesh, std::vector<std::uint32_t>(mesh.triangle_count(), 0), 1, options);
}

}  // namespace

TEST(PbTextureStretch, CoarseToFineGetsCloserToTheOptimumThanSingleLevelAtEqualCost) {
  const Mesh hemisphere = sphere_below(3, 0.0f);  // 640 triangles, one disk
  ChartOptions base;
  base.threads = 1;
  base.max_split_rounds = 0;
  ChartOptions tutte = base, single = base, converged = base, coarse_to_fine = base;
  tutte.stretch_passes = 0;
  single.hierarchical = false;
  single.stretch_passes = 8;
  converged.hierarchical = false;
  converged.stretch_passes = 600;
  coarse_to_fine.hierarchical = true;
  coarse_to_fine.stretch_passes = 2;
  auto a = one_cluster(hemisphere, tutte), b = one_cluster(hemisphere, single), c = one_cluster(hemisphere, converged),
       d = one_cluster(hemisphere, coarse_to_fine);
  for (const auto* r : {&a, &b, &c, &d}) {
    ASSERT_TRUE(r->ok()) << r->error().message;
    ASSERT_EQ((*r)->charts.size(), 1u);
    EXPECT_EQ(flipped_uv_triangles(hemisphere, **r), 0u);
    EXPECT_LT(uv_overlap(hemisphere, (*r)->charts[0]), 1e-7) << "the chart folds over itself";
  }
  const Chart& h = d->charts[0];
  EXPECT_GT(h.levels, 4) << "the hierarchy was not used (or fell back to one level)";
  EXPECT_EQ(b->charts[0].levels, 1);
  const double start = a->charts[0].stretch, optimum = c->charts[0].stretch;
  const double single_gap = b->charts[0].stretch - optimum, hierarchical_gap = h.stretch - optimum;
  std::printf(
      "hemisphere L2 stretch: Tutte %.4f, 8 single-level sweeps %.4f, coarse-to-fine (%d levels, 2 each) %.4f, "
      "600 single-level sweeps %.4f\n",
      start, b->charts[0].stretch, h.levels, h.stretch, optimum);
  EXPECT_EQ(h.stretch_initial, start);
  EXPECT_LT(optimum, start);
  EXPECT_GT(single_gap, 0.0) << "8 sweeps already converged: the test would not tell the methods apart";
  EXPECT_LT(hierarchical_gap, 0.5 * single_gap);
}

// A square outline and its centre, four triangles: an embedding covers the square
// once. The centre moved out of the square flips one triangle and stretches the
// others over the outside; moved to a corner's far side, it folds.
TEST(PbTextureStretch, UvOverlapSeesAChartThatNoLongerCoversItsOutlineOnce) {
  Mesh square;
  square.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5f, 0.5f, 0}};
  square.indices = {0, 1, 4, 1, 2, 4, 2, 3, 4, 3, 0, 4};
  Chart chart;
  chart.triangles = {0, 1, 2, 3};
  chart.vertices = {0, 1, 2, 3, 4};
  chart.boundary = {0, 1, 2, 3};
  chart.corners = {0, 1, 2, 3};
  chart.uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.3f, 0.6f}};
  EXPECT_NEAR(uv_overlap(square, chart), 0.0, 1e-9);
  chart.uvs[4] = {128.8f, 0.43f};  // the escape seen on a 100M-triangle scan
  EXPECT_GT(uv_overlap(square, chart), 1.0);
  chart.uvs[4] = {1.01f, 0.5f};  // just outside: one triangle flipped, barely
  EXPECT_GT(uv_overlap(square, chart), 1e-3);
}

TEST(PbTextureStretch, NearClosedCapIsSplitBelowTheBound) {
  const Mesh cap = sphere_below(3, 0.9f);  // a sphere with a small hole at the top: a disk
  // A tight bound (the default, 6, is for real scans' charts): the whole cap has
  // L2 stretch about 1.3, a hemisphere about 1.06.
  ChartOptions bounded;
  bounded.max_stretch = 1.2;
  ChartOptions never = bounded;
  never.max_split_rounds = 0;
  auto whole = one_cluster(cap, never);
  ASSERT_TRUE(whole.ok()) << whole.error().message;
  ASSERT_EQ(whole->charts.size(), 1u) << "the cap is one disk";
  const double unsplit = whole->charts[0].stretch;
  ASSERT_GT(unsplit, bounded.max_stretch) << "premise: one chart cannot flatten the cap within the bound";
  EXPECT_FALSE(whole->charts[0].split);
  EXPECT_EQ(whole->charts[0].stretch_unsplit, unsplit);

  auto split = one_cluster(cap, bounded);
  ASSERT_TRUE(split.ok()) << split.error().message;
  EXPECT_GE(split->charts.size(), 2u);
  EXPECT_GE(split->split_rounds, 1);
  EXPECT_EQ(flipped_uv_triangles(cap, *split), 0u);
  std::size_t triangles = 0;
  for (const Chart& chart : split->charts) {
    triangles += chart.triangles.size();
    EXPECT_TRUE(chart.split);
    EXPECT_EQ(chart.stretch_unsplit, unsplit) << "the same first round as the unsplit build";
    EXPECT_LE(chart.stretch, bounded.max_stretch);
    std::printf("cap piece: %zu triangles, stretch %.3f (the whole cap: %.3f)\n", chart.triangles.size(), chart.stretch,
                unsplit);
  }
  EXPECT_EQ(triangles, cap.triangle_count());
  for (std::size_t t = 0; t < cap.triangle_count(); ++t) {
    const Chart& chart = split->charts[split->triangle_chart[t]];
    EXPECT_TRUE(std::binary_search(chart.triangles.begin(), chart.triangles.end(), std::uint32_t(t)));
  }
}

TEST(PbTextureStretch, FlatPatchIsNotSplit) {
  const Mesh patch = pb_geometry::testing_meshes::uv_grid(32);
  ChartOptions bounded;
  bounded.max_stretch = 1.2;  // as tight as for the cap
  auto charts = one_cluster(patch, bounded);
  ASSERT_TRUE(charts.ok()) << charts.error().message;
  ASSERT_EQ(charts->charts.size(), 1u);
  EXPECT_EQ(charts->split_rounds, 0);
  EXPECT_FALSE(charts->charts[0].split);
  EXPECT_LT(charts->charts[0].stretch, bounded.max_stretch);
}

TEST(PbTextureStretch, BadBoundIsOneClearError) {
  const Mesh patch = pb_geometry::testing_meshes::uv_grid(4);
  ChartOptions options;
  options.max_stretch = 1.0;
  auto r = one_cluster(patch, options);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("max_stretch"), std::string::npos) << r.error().message;
  options = {};
  options.max_split_rounds = -1;
  r = one_cluster(patch, options);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("max_split_rounds"), std::string::npos) << r.error().message;
}
