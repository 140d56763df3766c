// cbh: tree invariants, greedy quality against an all-pairs reference, the cut
// against a per-cluster brute force over random cameras, the coarse buffer.
#include <ictinus/cbh/build.hpp>
#include <ictinus/cbh/hierarchy.hpp>
#include <ictinus/core/camera.hpp>
#include <ictinus/pb_geometry/build.hpp>

#include "../pb_geometry/test_meshes.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace ictinus::cbh {
namespace {

std::vector<Sphere> random_spheres(std::size_t n, unsigned seed, float min_radius = 0.2f, float max_radius = 1.0f) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> position(-50.0f, 50.0f), radius(min_radius, max_radius);
  std::vector<Sphere> out(n);
  for (Sphere& s : out) s = {{position(rng), position(rng) * 0.2f, position(rng)}, radius(rng)};
  return out;
}

bool contains(const Sphere& outer, const Sphere& inner) {
  return glm::length(inner.center - outer.center) + inner.radius <= outer.radius;
}

// Every structural promise of build_hierarchy, for any input.
void expect_invariants(const Hierarchy& h, std::span<const Sphere> spheres, std::span<const std::uint32_t> counts) {
  const std::size_t n = spheres.size();
  if (n == 0) {
    EXPECT_EQ(h.root, -1);
    EXPECT_TRUE(h.nodes.empty());
    return;
  }
  ASSERT_EQ(h.nodes.size(), 2 * n - 1);
  ASSERT_EQ(h.cluster_order.size(), n);
  // Each cluster exactly once in leaf order, and leaf c is cluster c's.
  std::vector<int> seen(n, 0);
  for (std::uint32_t c : h.cluster_order) ++seen[c];
  EXPECT_TRUE(std::all_of(seen.begin(), seen.end(), [](int s) { return s == 1; }));
  std::vector<int> parents(h.nodes.size(), 0);
  std::vector<std::uint32_t> first_index(n, 0);
  std::uint32_t cursor = 0;
  for (std::uint32_t c : h.cluster_order) {
    first_index[c] = cursor;
    cursor += counts.empty() ? 0 : counts[c];
  }
  for (std::size_t i = 0; i < h.nodes.size(); ++i) {
    const Node& node = h.nodes[i];
    if (i < n) {
      ASSERT_TRUE(node.leaf()) << "node " << i;
      EXPECT_EQ(h.cluster_order[node.first_cluster], i);
      EXPECT_EQ(node.cluster_count, 1u);
      EXPECT_EQ(node.bounds.center, spheres[i].center);
      EXPECT_EQ(node.bounds.radius, spheres[i].radius);
      EXPECT_EQ(node.first_index, first_index[i]);
      EXPECT_EQ(node.index_count, counts.empty() ? 0u : counts[i]);
      continue;
    }
    ASSERT_FALSE(node.leaf()) << "node " << i;
    const Node& l = h.nodes[static_cast<std::size_t>(node.left)];
    const Node& r = h.nodes[static_cast<std::size_t>(node.right)];
    ++parents[static_cast<std::size_t>(node.left)];
    ++parents[static_cast<std::size_t>(node.right)];
    EXPECT_TRUE(contains(node.bounds, l.bounds)) << "node " << i;
    EXPECT_TRUE(contains(node.bounds, r.bounds)) << "node " << i;
    // Contiguous: the left range, immediately followed by the right.
    EXPECT_EQ(node.first_cluster, l.first_cluster);
    EXPECT_EQ(r.first_cluster, l.first_cluster + l.cluster_count);
    EXPECT_EQ(node.cluster_count, l.cluster_count + r.cluster_count);
    EXPECT_EQ(node.first_index, l.first_index);
    EXPECT_EQ(r.first_index, l.first_index + l.index_count);
    EXPECT_EQ(node.index_count, l.index_count + r.index_count);
  }
  for (std::size_t i = 0; i < h.nodes.size(); ++i)
    EXPECT_EQ(parents[i], static_cast<int>(i) == h.root ? 0 : 1) << "node " << i;
  EXPECT_EQ(h.nodes[static_cast<std::size_t>(h.root)].cluster_count, n);
  EXPECT_EQ(h.nodes[static_cast<std::size_t>(h.root)].index_count, cursor);
}

TEST(CbhTree, InvariantsOnRandomSpheres) {
  for (std::size_t n : {2u, 3u, 17u, 1000u}) {
    const auto spheres = random_spheres(n, static_cast<unsigned>(n));
    std::vector<std::uint32_t> counts(n);
    for (std::size_t i = 0; i < n; ++i) counts[i] = 3 * static_cast<std::uint32_t>(1 + i % 7);
    SCOPED_TRACE(n);
    expect_invariants(build_hierarchy(spheres, counts), spheres, counts);
  }
}

TEST(CbhTree, DegenerateInputs) {
  expect_invariants(build_hierarchy({}), {}, {});
  const std::vector<Sphere> one{{{1, 2, 3}, 0.5f}};
  const Hierarchy single = build_hierarchy(one);
  expect_invariants(single, one, {});
  EXPECT_EQ(single.root, 0);
  // All spheres at one point (instanced geometry at one place), and a sphere inside another.
  const std::vector<Sphere> same(64, Sphere{{5, 5, 5}, 1.0f});
  expect_invariants(build_hierarchy(same), same, {});
  const std::vector<Sphere> nested{{{0, 0, 0}, 10.0f}, {{1, 0, 0}, 1.0f}, {{-1, 0, 0}, 1.0f}};
  const Hierarchy h = build_hierarchy(nested);
  expect_invariants(h, nested, {});
  // The big sphere already holds the others: the root is it (up to the few-ulp growth).
  EXPECT_NEAR(h.nodes[static_cast<std::size_t>(h.root)].bounds.radius, 10.0f, 1e-3f);
}

TEST(CbhTree, ReconnectsWhenNeighbourGraphIsDisconnected) {
  // Two far groups and one neighbour per node: the candidate graph splits.
  std::vector<Sphere> spheres;
  for (int i = 0; i < 20; ++i) spheres.push_back({{float(i), 0, 0}, 0.3f});
  for (int i = 0; i < 20; ++i) spheres.push_back({{1000.0f + float(i), 0, 0}, 0.3f});
  const Hierarchy h = build_hierarchy(spheres, {}, {.neighbours = 1});
  expect_invariants(h, spheres, {});
}

// The talk's greedy merge done the slow way: every step scans all pairs.
float reference_total_radius(std::vector<Sphere> nodes) {
  auto merged = [](const Sphere& a, const Sphere& b) {
    const float d = glm::length(b.center - a.center);
    if (d + b.radius <= a.radius) return a;
    if (d + a.radius <= b.radius) return b;
    const float r = 0.5f * (d + a.radius + b.radius);
    return Sphere{a.center + (b.center - a.center) * ((r - a.radius) / d), r};
  };
  float total = 0.0f;
  while (nodes.size() > 1) {
    std::size_t best_a = 0, best_b = 1;
    float best = INFINITY;
    for (std::size_t a = 0; a < nodes.size(); ++a)
      for (std::size_t b = a + 1; b < nodes.size(); ++b)
        if (const float r = merged(nodes[a], nodes[b]).radius; r < best) best = r, best_a = a, best_b = b;
    const Sphere m = merged(nodes[best_a], nodes[best_b]);
    total += m.radius;
    nodes.erase(nodes.begin() + static_cast<std::ptrdiff_t>(best_b));
    nodes[best_a] = m;
  }
  return total;
}

TEST(CbhTree, NearNeighbourGreedyMatchesAllPairsGreedy) {
  // Equal radii: the smallest merged sphere is the closest pair, so the first
  // merge must be exactly the globally closest pair.
  const auto spheres = random_spheres(150, 7, 0.5f, 0.5f);
  const Hierarchy h = build_hierarchy(spheres);
  float closest = INFINITY;
  std::pair<int, int> pair;
  for (int a = 0; a < 150; ++a)
    for (int b = a + 1; b < 150; ++b)
      if (const float d = glm::length(spheres[a].center - spheres[b].center); d < closest) closest = d, pair = {a, b};
  const Node& first = h.nodes[150];
  EXPECT_EQ(std::minmax(first.left, first.right), std::minmax(pair.first, pair.second));

  // Quality: the sum of inner-node radii (what the cut pays for loose nodes) is
  // that of the all-pairs greedy within 5%.
  const auto varied = random_spheres(150, 11);
  const Hierarchy fast = build_hierarchy(varied);
  float total = 0.0f;
  for (std::size_t i = varied.size(); i < fast.nodes.size(); ++i) total += fast.nodes[i].bounds.radius;
  const float reference = reference_total_radius(varied);
  EXPECT_LE(total, reference * 1.05f) << "near-neighbour greedy " << total << " vs all pairs " << reference;
}

TEST(CbhCut, MatchesPerClusterSelectionOverRandomCameras) {
  const std::size_t n = 3000;
  const auto spheres = random_spheres(n, 3);
  std::vector<std::uint32_t> counts(n, 6);
  const Hierarchy h = build_hierarchy(spheres, counts);
  // Map an index back to its cluster.
  std::vector<std::uint32_t> cluster_of_index(n * 6);
  for (std::uint32_t c = 0; c < n; ++c)
    for (std::uint32_t i = 0; i < 6; ++i) cluster_of_index[h.nodes[c].first_index + i] = c;

  LodBands bands{.k = 4.0f, .s = 0.5f, .lod_count = 5};  // coarsest from 32 units on
  Cut cut;
  cut.reserve(h);
  const auto* ranges_data = cut.ranges.data();
  const auto* fine_data = cut.fine_clusters.data();
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> position(-150.0f, 150.0f), unit(-1.0f, 1.0f);
  std::size_t coarse_total = 0, fine_total = 0;
  for (int trial = 0; trial < 200; ++trial) {
    Camera camera;
    camera.eye = {position(rng), position(rng) * 0.3f, position(rng)};
    camera.target = camera.eye + vec3{unit(rng), 0.3f * unit(rng), unit(rng)};
    camera.z_near = 0.1f;
    camera.z_far = 500.0f;
    const Frustum frustum = camera.frustum();
    select_cut(h, frustum, bands, camera.eye, cut);

    std::vector<int> drawn(n, 0);
    std::vector<bool> through_cbh(n, false);
    for (const DrawRange& r : cut.ranges)
      for (std::uint32_t i = r.first_index; i < r.first_index + r.index_count; i += 6) {
        ++drawn[cluster_of_index[i]];
        through_cbh[cluster_of_index[i]] = true;
      }
    for (std::uint32_t c : cut.fine_clusters) ++drawn[c];
    std::uint32_t coarse = 0;
    for (std::uint32_t c = 0; c < n; ++c) {
      const bool visible = frustum.visible(spheres[c]);
      const bool coarsest = bands.cluster_lod(spheres[c], camera.eye) == bands.lod_count - 1;
      EXPECT_LE(drawn[c], 1) << "cluster " << c << " drawn twice";
      if (visible) {
        EXPECT_EQ(drawn[c], 1) << "visible cluster " << c << " missing";
      }
      if (through_cbh[c]) {
        EXPECT_TRUE(coarsest) << "cluster " << c << " drawn from the CBH at a finer LOD";
      } else if (drawn[c]) {
        EXPECT_TRUE(visible && !coarsest) << "cluster " << c << " drawn individually";
      }
      coarse += through_cbh[c];
    }
    EXPECT_EQ(coarse, cut.coarse_clusters);
    EXPECT_EQ(cut.coarse_clusters + cut.fine_clusters.size() + cut.culled_clusters, n);
    // Merged ranges never touch: otherwise they would have been one draw.
    for (std::size_t i = 1; i < cut.ranges.size(); ++i)
      EXPECT_LT(cut.ranges[i - 1].first_index + cut.ranges[i - 1].index_count, cut.ranges[i].first_index);
    coarse_total += cut.coarse_clusters;
    fine_total += cut.fine_clusters.size();
  }
  // Both kinds of cluster occurred, and the cut never reallocated its storage.
  EXPECT_GT(coarse_total, 0u);
  EXPECT_GT(fine_total, 0u);
  EXPECT_EQ(cut.ranges.data(), ranges_data);
  EXPECT_EQ(cut.fine_clusters.data(), fine_data);
}

TEST(CbhCut, FarViewDrawsFewRanges) {
  const auto spheres = random_spheres(3000, 9);
  std::vector<std::uint32_t> counts(spheres.size(), 3);
  const Hierarchy h = build_hierarchy(spheres, counts);
  Camera camera;
  camera.eye = {0, 100, 2000};
  camera.target = {0, 0, 0};
  camera.z_far = 5000.0f;
  Cut cut;
  select_cut(h, camera.frustum(), {.k = 4.0f, .s = 0.5f, .lod_count = 5}, camera.eye, cut);
  // Everything is coarse and in view: the root alone.
  ASSERT_EQ(cut.ranges.size(), 1u);
  EXPECT_EQ(cut.ranges[0].index_count, 3u * 3000u);
  EXPECT_TRUE(cut.fine_clusters.empty());
}

TEST(CbhCut, EmptyHierarchyDrawsNothing) {
  Cut cut;
  Camera camera;
  select_cut(Hierarchy{}, camera.frustum(), {}, camera.eye, cut);
  EXPECT_TRUE(cut.ranges.empty());
  EXPECT_TRUE(cut.fine_clusters.empty());
}

TEST(CbhCoarseBuffer, HoldsEachClustersCoarsestLodInItsRange) {
  auto pm = pb_geometry::build_progressive_mesh(pb_geometry::testing_meshes::icosphere(4),
                                                {.lod_count = 3, .cluster_triangles = 256});
  ASSERT_TRUE(pm) << pm.error().message;
  auto coarse = build_coarse_buffer(*pm);
  ASSERT_TRUE(coarse) << coarse.error().message;
  std::vector<Sphere> spheres;
  std::vector<std::uint32_t> counts;
  for (const auto& c : pm->clusters) {
    spheres.push_back(c.bounds);
    counts.push_back(static_cast<std::uint32_t>(c.lods.back().indices.size()));
  }
  expect_invariants(coarse->tree, spheres, counts);
  ASSERT_GT(pm->clusters.size(), 4u);
  for (std::size_t c = 0; c < pm->clusters.size(); ++c) {
    const pb_geometry::ClusterLod& lod = pm->clusters[c].lods.back();
    ASSERT_EQ(coarse->cluster_index_count[c], lod.indices.size());
    EXPECT_EQ(coarse->cluster_first_index[c], coarse->tree.nodes[c].first_index);
    for (std::size_t i = 0; i < lod.indices.size(); ++i) {
      const pb_geometry::PbVertex& want = lod.fine[lod.indices[i]];
      const pb_geometry::PbVertex& got = coarse->vertices[coarse->indices[coarse->cluster_first_index[c] + i]];
      ASSERT_EQ(got.position, want.position) << "cluster " << c << " index " << i;
      ASSERT_EQ(got.normal, want.normal);
      ASSERT_EQ(got.u, want.u);
      ASSERT_EQ(got.v, want.v);
    }
  }
}

TEST(CbhCoarseBuffer, RejectsBadClusters) {
  pb_geometry::ProgressiveMesh pm;
  pm.lod_count = 1;
  pm.clusters.resize(2);
  pm.clusters[0].lods.resize(1);
  auto no_lods = build_coarse_buffer(pm);
  ASSERT_FALSE(no_lods);
  EXPECT_NE(no_lods.error().message.find("cluster 1 has no LODs"), std::string::npos) << no_lods.error().message;
  pm.clusters[1].lods.resize(1);
  pm.clusters[1].bounds.radius = NAN;
  auto nan = build_coarse_buffer(pm);
  ASSERT_FALSE(nan);
  EXPECT_NE(nan.error().message.find("cluster 1 has non-finite bounds"), std::string::npos) << nan.error().message;
  pm.clusters.clear();
  auto empty = build_coarse_buffer(pm);
  ASSERT_TRUE(empty);
  EXPECT_EQ(empty->tree.root, -1);
}

}  // namespace
}  // namespace ictinus::cbh
