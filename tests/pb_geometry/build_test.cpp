// build_progressive_mesh against the paper's promises (docs/architecture.md
// "Invariants"): each coarser LOD has ~1/4 of the vertices per cluster, parents are
// consistent (no pop in geometry), closed input stays closed at any mix of LODs
// (no cracks), the two buffers agree at every switch distance (no pops), no LOD has
// flipped triangles or UVs, and bad input gives an error that says what is wrong.
#include "test_meshes.hpp"

#include <ictinus/core/lod.hpp>
#include <ictinus/pb_geometry/build.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <map>
#include <random>
#include <set>
#include <tuple>

namespace ictinus::pb_geometry {
namespace {

using testing_meshes::icosphere;
using testing_meshes::real_mesh;
using testing_meshes::uv_grid;
using testing_meshes::uv_sphere;

struct Built {
  ProgressiveMesh pm;
  BuildReport report;
};

// One build per (mesh, cluster size), shared by the tests that look at it.
const Built& built(const std::string& name, int cluster_triangles) {
  static std::map<std::pair<std::string, int>, Built> cache;
  const auto key = std::make_pair(name, cluster_triangles);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  Mesh mesh;
  if (name == "icosphere")
    mesh = icosphere(5);
  else if (name == "uv_grid")
    mesh = uv_grid(90);
  else if (name == "uv_sphere")
    mesh = uv_sphere(64, 128);
  else
    mesh = real_mesh(name);
  BuildOptions options;
  options.cluster_triangles = cluster_triangles;
  Built b;
  auto pm = build_progressive_mesh(mesh, options, {}, &b.report);
  EXPECT_TRUE(pm.ok()) << name << ": " << (pm.ok() ? "" : pm.error().message);
  if (pm.ok()) b.pm = std::move(pm.value());
  return cache[key] = std::move(b);
}

bool same_bits(const vec3& a, const vec3& b) { return std::memcmp(&a, &b, sizeof(vec3)) == 0; }
bool same_bits(const PbVertex& a, const PbVertex& b) { return std::memcmp(&a, &b, sizeof(PbVertex)) == 0; }

using PositionKey = std::array<float, 3>;
PositionKey key_of(const vec3& p) { return {p.x, p.y, p.z}; }

// A triangle by its corner positions, rotated so the smallest corner comes first
// (keeps orientation).
using TriangleKey = std::array<PositionKey, 3>;
TriangleKey triangle_key(const vec3& a, const vec3& b, const vec3& c) {
  TriangleKey t{key_of(a), key_of(b), key_of(c)};
  const int first = int(std::min_element(t.begin(), t.end()) - t.begin());
  std::rotate(t.begin(), t.begin() + first, t.end());
  return t;
}
bool degenerate(const TriangleKey& t) { return t[0] == t[1] || t[1] == t[2] || t[2] == t[0]; }

// ---- LOD chain ---------------------------------------------------------------

// Every cluster: LOD i+1 has 1/4 (in [0.2, 0.3]) of LOD i's vertices, until the
// cluster can go no further; from there on its LODs repeat (same positions, UVs,
// indices; parents are the identity). Where a cluster stops is set by its corners
// (vertices of three clusters, or of a cluster boundary and the mesh border, never
// move): every cluster must make at least `all_steps` quarter steps, three in four
// clusters at least `most_steps`.
void expect_quarter_ratios(const std::string& name, int cluster_triangles, int all_steps, int most_steps) {
  const ProgressiveMesh& pm = built(name, cluster_triangles).pm;
  ASSERT_FALSE(pm.clusters.empty());
  std::size_t most = 0;
  for (std::size_t c = 0; c < pm.clusters.size(); ++c) {
    const auto& lods = pm.clusters[c].lods;
    ASSERT_EQ(lods.size(), std::size_t(pm.lod_count));
    bool floored = false;
    int quarter_steps = 0;
    for (std::size_t i = 0; i + 1 < lods.size(); ++i) {
      const double ratio = double(lods[i + 1].fine.size()) / double(lods[i].fine.size());
      if (floored) {
        ASSERT_EQ(lods[i + 1].fine.size(), lods[i].fine.size()) << name << " cluster " << c << " LOD " << i;
        EXPECT_EQ(lods[i + 1].indices, lods[i].indices) << name << " cluster " << c << " LOD " << i;
        for (std::size_t j = 0; j < lods[i].fine.size(); ++j) {
          EXPECT_TRUE(same_bits(lods[i].fine[j].position, lods[i + 1].fine[j].position));
          EXPECT_EQ(lods[i].parent[j], j);
        }
        continue;
      }
      if (ratio >= 0.2 && ratio <= 0.3) {
        ++quarter_steps;
      } else {
        // The step where a cluster stops may reduce less; all later ones repeat.
        EXPECT_GT(ratio, 0.3) << name << " cluster " << c << " LOD " << i;
        floored = true;
      }
    }
    EXPECT_GE(quarter_steps, all_steps) << name << " cluster " << c;
    most += quarter_steps >= most_steps;
  }
  EXPECT_GE(4 * most, 3 * pm.clusters.size()) << name;
}

TEST(PbBuild, QuarterVerticesPerLodIcosphere) { expect_quarter_ratios("icosphere", 2048, 3, 3); }
TEST(PbBuild, QuarterVerticesPerLodBunny) { expect_quarter_ratios("bunny00.off", 4096, 2, 3); }
TEST(PbBuild, QuarterVerticesPerLodOpenLionHead) { expect_quarter_ratios("lion-head.off", 2048, 2, 2); }
TEST(PbBuild, QuarterVerticesPerLodUvGrid) { expect_quarter_ratios("uv_grid", 2048, 2, 2); }

// First step of every cluster of a large-enough mesh is a quarter step.
TEST(PbBuild, EveryClusterReducesAtFirstStep) {
  const ProgressiveMesh& pm = built("bunny00.off", 4096).pm;
  for (std::size_t c = 0; c < pm.clusters.size(); ++c) {
    const double ratio = double(pm.clusters[c].lods[1].fine.size()) / double(pm.clusters[c].lods[0].fine.size());
    EXPECT_GE(ratio, 0.2) << c;
    EXPECT_LE(ratio, 0.3) << c;
  }
}

// Parents: coarse[j] is bitwise LOD i+1's fine[parent[j]]; mapping LOD i's
// triangles through the parents gives exactly LOD i+1's triangles plus degenerate
// ones (geometry does not pop when a cluster switches buffers).
void expect_parents_consistent(const std::string& name, int cluster_triangles) {
  const ProgressiveMesh& pm = built(name, cluster_triangles).pm;
  for (std::size_t c = 0; c < pm.clusters.size(); ++c) {
    const auto& lods = pm.clusters[c].lods;
    for (std::size_t i = 0; i < lods.size(); ++i) {
      const ClusterLod& fine = lods[i];
      ASSERT_EQ(fine.coarse.size(), fine.fine.size());
      ASSERT_EQ(fine.parent.size(), fine.fine.size());
      const ClusterLod& next = i + 1 < lods.size() ? lods[i + 1] : lods[i];
      for (std::size_t j = 0; j < fine.fine.size(); ++j) {
        ASSERT_LT(fine.parent[j], next.fine.size());
        ASSERT_TRUE(same_bits(fine.coarse[j], next.fine[fine.parent[j]]))
            << name << " c" << c << " LOD " << i << " v" << j;
      }
      if (i + 1 == lods.size()) {
        for (std::size_t j = 0; j < fine.fine.size(); ++j) EXPECT_EQ(fine.parent[j], j);
        continue;
      }
      std::multiset<TriangleKey> mapped, expected;
      for (std::size_t t = 0; t < fine.indices.size(); t += 3) {
        const TriangleKey k =
            triangle_key(fine.coarse[fine.indices[t]].position, fine.coarse[fine.indices[t + 1]].position,
                         fine.coarse[fine.indices[t + 2]].position);
        if (!degenerate(k)) mapped.insert(k);
      }
      for (std::size_t t = 0; t < next.indices.size(); t += 3)
        expected.insert(triangle_key(next.fine[next.indices[t]].position, next.fine[next.indices[t + 1]].position,
                                     next.fine[next.indices[t + 2]].position));
      ASSERT_EQ(mapped, expected) << name << " cluster " << c << " LOD " << i;
    }
  }
}

TEST(PbBuild, ParentsConsistentBunny) { expect_parents_consistent("bunny00.off", 4096); }
TEST(PbBuild, ParentsConsistentOpenLionHead) { expect_parents_consistent("lion-head.off", 2048); }
TEST(PbBuild, ParentsConsistentUvGrid) { expect_parents_consistent("uv_grid", 2048); }

// Cluster bounds hold every LOD's vertices, and max_cluster_radius is their maximum.
TEST(PbBuild, BoundsHoldAllLods) {
  const ProgressiveMesh& pm = built("bunny00.off", 4096).pm;
  float max_radius = 0.0f;
  for (const Cluster& cluster : pm.clusters) {
    max_radius = std::max(max_radius, cluster.bounds.radius);
    for (const ClusterLod& lod : cluster.lods)
      for (const PbVertex& v : lod.fine)
        EXPECT_LE(glm::length(v.position - cluster.bounds.center), cluster.bounds.radius * (1.0f + 1e-6f));
  }
  EXPECT_EQ(pm.max_cluster_radius, max_radius);
  // Compact clusters: far smaller than the model.
  EXPECT_LT(pm.max_cluster_radius, 0.3f * pm.bounds.diagonal());
}

// ---- geomorphing ---------------------------------------------------------------

// The runtime's expression (shaders/pb_geometry and lod.hpp): cluster LOD from its
// sphere, per-vertex t from the fine position's distance.
PbVertex geomorph(const PbVertex& fine, const PbVertex& coarse, float t) {
  PbVertex v;
  v.position = glm::mix(fine.position, coarse.position, t);
  v.normal = glm::mix(fine.normal, coarse.normal, t);
  v.u = glm::mix(fine.u, coarse.u, t);
  v.v = glm::mix(fine.v, coarse.v, t);
  return v;
}

// Draws every cluster at its LOD for `eye`, welds by exact position and checks the
// result is watertight: every directed edge of a non-degenerate triangle is matched
// by as many uses of its reverse (a crack or T-junction leaves an edge unmatched).
// Counting undirected uses == 2 would be too strict: mid-morph, a vertex at t = 1
// sits exactly on its parent, which the weld merges with the parent's own copy, so
// an edge can legitimately carry four triangles (two of them slivers about to
// collapse). Returns the LODs used.
std::set<int> expect_closed_at(const ProgressiveMesh& pm, const LodBands& bands, const vec3& eye,
                               std::size_t* open_edges = nullptr) {
  std::map<PositionKey, std::uint32_t> weld;
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> balance;  // (lo, hi): uses lo->hi minus hi->lo
  std::set<int> used;
  std::size_t triangles = 0;
  for (const Cluster& cluster : pm.clusters) {
    const int lod = bands.cluster_lod(cluster.bounds, eye);
    used.insert(lod);
    const ClusterLod& buffers = cluster.lods[std::size_t(lod)];
    for (std::size_t t = 0; t < buffers.indices.size(); t += 3) {
      std::array<std::uint32_t, 3> id;
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t j = buffers.indices[t + std::size_t(k)];
        const float w = bands.morph_weight(lod, glm::length(eye - buffers.fine[j].position));
        const vec3 p = glm::mix(buffers.fine[j].position, buffers.coarse[j].position, w);
        id[std::size_t(k)] = weld.emplace(key_of(p), std::uint32_t(weld.size())).first->second;
      }
      if (id[0] == id[1] || id[1] == id[2] || id[2] == id[0]) continue;
      ++triangles;
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a = id[std::size_t(k)], b = id[std::size_t(k + 1) % 3];
        balance[std::minmax(a, b)] += a < b ? 1 : -1;
      }
    }
  }
  std::size_t open = 0;
  for (const auto& [edge, uses] : balance) open += uses != 0;
  if (open_edges)
    *open_edges += open;
  else
    EXPECT_EQ(open, 0u) << "eye " << eye.x << " " << eye.y << " " << eye.z << ", k " << bands.k;
  EXPECT_GT(triangles, 0u);
  return used;
}

void expect_no_cracks(const std::string& name, int cluster_triangles) {
  const ProgressiveMesh& pm = built(name, cluster_triangles).pm;
  LodBands bands;
  bands.s = 0.5f;
  bands.k = LodBands::min_k(pm.max_cluster_radius, bands.s);
  bands.lod_count = pm.lod_count;
  std::mt19937 random(7);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  const vec3 center = pm.bounds.center();
  const float size = pm.bounds.diagonal();
  std::set<int> used;
  for (int camera = 0; camera < 50; ++camera) {
    // From inside the model out to where everything is coarse.
    const vec3 direction = glm::normalize(vec3(unit(random), unit(random), unit(random)) + vec3(1e-3f));
    const float distance = size * (0.05f + 2.0f * float(camera) / 50.0f);
    const std::set<int> lods = expect_closed_at(pm, bands, center + direction * distance);
    used.insert(lods.begin(), lods.end());
  }
  // The test means something only if LODs really mix.
  EXPECT_GE(used.size(), 3u) << name;
}

// The check above can see a crack: with k below min_k (clusters too large for
// their bands) neighbours disagree somewhere.
TEST(PbGeomorph, CracksAppearWhenTheRadiusConstraintIsBroken) {
  const ProgressiveMesh& pm = built("fandisk_large.off", 1024).pm;
  LodBands bands;
  bands.s = 0.5f;
  bands.k = 0.25f * LodBands::min_k(pm.max_cluster_radius, bands.s);
  bands.lod_count = pm.lod_count;
  std::size_t open = 0;
  for (int camera = 0; camera < 20; ++camera) {
    const vec3 direction = glm::normalize(vec3(std::sin(float(camera)), 0.5f, std::cos(float(camera))));
    expect_closed_at(pm, bands, pm.bounds.center() + direction * pm.bounds.diagonal() * (0.2f + 0.1f * float(camera)),
                     &open);
  }
  EXPECT_GT(open, 0u);
}

TEST(PbGeomorph, NoCracksClosedFandisk) { expect_no_cracks("fandisk_large.off", 1024); }
TEST(PbGeomorph, NoCracksClosedIcosphere) { expect_no_cracks("icosphere", 1024); }
// A UV seam: the two sides are separate mesh borders at the same positions. They
// must never drift apart (seam vertices never collapse), so the surface stays closed.
TEST(PbGeomorph, NoCracksAcrossUvSeam) { expect_no_cracks("uv_sphere", 1024); }

TEST(PbGeomorph, NoCracksClosedElephant) { expect_no_cracks("refined_elephant.off", 2048); }

// At each switch distance, LOD i (every vertex at t = 1, its parent) and LOD i+1
// (every vertex at t = 0, itself) are the same surface: same positions, normals
// and UVs, within 1e-6 of the model size.
void expect_no_pops(const std::string& name, int cluster_triangles) {
  const ProgressiveMesh& pm = built(name, cluster_triangles).pm;
  LodBands bands;
  bands.s = 0.5f;
  bands.k = LodBands::min_k(pm.max_cluster_radius, bands.s);
  bands.lod_count = pm.lod_count;
  const float tolerance = 1e-6f * pm.bounds.diagonal();
  for (std::size_t c = 0; c < pm.clusters.size(); c += 3) {
    const Cluster& cluster = pm.clusters[c];
    for (int i = 0; i + 1 < pm.lod_count; ++i) {
      const vec3 direction = glm::normalize(vec3(0.3f, 1.0f, -0.5f + 0.1f * float(c % 10)));
      const vec3 eye = cluster.bounds.center + direction * (cluster.bounds.radius + bands.band_start(i + 1));
      const ClusterLod& fine = cluster.lods[std::size_t(i)];
      const ClusterLod& coarse = cluster.lods[std::size_t(i + 1)];
      auto at = [&](const ClusterLod& lod, int level, std::size_t j) {
        return geomorph(lod.fine[j], lod.coarse[j], bands.morph_weight(level, glm::length(eye - lod.fine[j].position)));
      };
      for (std::size_t j = 0; j < fine.fine.size(); ++j) {
        const PbVertex a = at(fine, i, j), b = at(coarse, i + 1, fine.parent[j]);
        ASSERT_LE(glm::length(a.position - b.position), tolerance) << name << " c" << c << " LOD " << i << " v" << j;
        ASSERT_LE(glm::length(a.normal - b.normal), 1e-6f) << name << " c" << c << " LOD " << i << " v" << j;
        ASSERT_LE(std::abs(a.u - b.u) + std::abs(a.v - b.v), 1e-6f) << name << " c" << c << " LOD " << i;
      }
      // And every LOD i+1 vertex is some LOD i vertex's parent, so LOD i+1 draws
      // nothing LOD i did not (the triangle sets are checked by the parents test).
      std::vector<bool> reached(coarse.fine.size(), false);
      for (std::uint32_t p : fine.parent) reached[p] = true;
      EXPECT_EQ(std::count(reached.begin(), reached.end(), false), 0);
    }
  }
}

TEST(PbGeomorph, NoPopsAtSwitchBunny) { expect_no_pops("bunny00.off", 4096); }
TEST(PbGeomorph, NoPopsAtSwitchUvGrid) { expect_no_pops("uv_grid", 2048); }

// No LOD has a triangle facing against the normals of its corners; with UVs, no
// triangle's UV orientation flips (the grid's UVs are all counter-clockwise).
void expect_no_flips(const std::string& name, int cluster_triangles) {
  const ProgressiveMesh& pm = built(name, cluster_triangles).pm;
  std::size_t checked = 0;
  for (std::size_t c = 0; c < pm.clusters.size(); ++c)
    for (std::size_t i = 0; i < pm.clusters[c].lods.size(); ++i) {
      const ClusterLod& lod = pm.clusters[c].lods[i];
      for (std::size_t t = 0; t < lod.indices.size(); t += 3) {
        const PbVertex& a = lod.fine[lod.indices[t]];
        const PbVertex& b = lod.fine[lod.indices[t + 1]];
        const PbVertex& d = lod.fine[lod.indices[t + 2]];
        const vec3 n = glm::cross(b.position - a.position, d.position - a.position);
        EXPECT_GT(glm::dot(n, a.normal + b.normal + d.normal), 0.0f)
            << name << " c" << c << " LOD " << i << " t" << t / 3;
        if (pm.has_uvs) {
          const float uv_area = (b.u - a.u) * (d.v - a.v) - (b.v - a.v) * (d.u - a.u);
          EXPECT_GT(uv_area, 0.0f) << name << " c" << c << " LOD " << i << " t" << t / 3;
        }
        ++checked;
      }
    }
  EXPECT_GT(checked, 0u);
}

TEST(PbBuild, NoFlippedTrianglesBunny) { expect_no_flips("bunny00.off", 4096); }
TEST(PbBuild, NoFlippedTrianglesFandisk) { expect_no_flips("fandisk_large.off", 1024); }
TEST(PbBuild, NoFlippedTrianglesOrUvsGrid) { expect_no_flips("uv_grid", 2048); }

// The open grid's border stays where it was: every vertex on x or y = 0 or 1 at
// LOD 0 has its parent on the same side (border vertices move only along the border).
TEST(PbBuild, MeshBorderStaysOnBorder) {
  const ProgressiveMesh& pm = built("uv_grid", 2048).pm;
  for (const Cluster& cluster : pm.clusters)
    for (const ClusterLod& lod : cluster.lods)
      for (std::size_t j = 0; j < lod.fine.size(); ++j) {
        const vec3 p = lod.fine[j].position, q = lod.coarse[j].position;
        for (int axis = 0; axis < 2; ++axis)
          for (float side : {0.0f, 1.0f})
            if (p[axis] == side) {
              EXPECT_EQ(q[axis], side);
            }
      }
}

// A boundary vertex of two clusters has the same data in both, at every LOD
// (both sides of a boundary are the same vertices: no cracks, no seams in shading).
TEST(PbBuild, SharedVerticesAgreeAcrossClusters) {
  const ProgressiveMesh& pm = built("bunny00.off", 4096).pm;
  for (int i = 0; i < pm.lod_count; ++i) {
    std::map<PositionKey, PbVertex> seen;
    std::map<PositionKey, PbVertex> seen_parent;
    std::size_t shared = 0;
    for (const Cluster& cluster : pm.clusters) {
      const ClusterLod& lod = cluster.lods[std::size_t(i)];
      for (std::size_t j = 0; j < lod.fine.size(); ++j) {
        auto [it, inserted] = seen.emplace(key_of(lod.fine[j].position), lod.fine[j]);
        auto [pit, pinserted] = seen_parent.emplace(key_of(lod.fine[j].position), lod.coarse[j]);
        if (inserted) continue;
        ++shared;
        EXPECT_TRUE(same_bits(it->second, lod.fine[j])) << "LOD " << i;
        EXPECT_TRUE(same_bits(pit->second, lod.coarse[j])) << "LOD " << i;
      }
    }
    EXPECT_GT(shared, 0u);
  }
}

// Threads only split per-cluster work: 1 and 3 threads give identical buffers.
TEST(PbBuild, ThreadCountDoesNotChangeResult) {
  const Mesh mesh = icosphere(4);
  BuildOptions one, three;
  one.threads = 1;
  three.threads = 3;
  one.cluster_triangles = three.cluster_triangles = 512;
  auto a = build_progressive_mesh(mesh, one), b = build_progressive_mesh(mesh, three);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->clusters.size(), b->clusters.size());
  for (std::size_t c = 0; c < a->clusters.size(); ++c)
    for (int i = 0; i < a->lod_count; ++i) {
      const ClusterLod &x = a->clusters[c].lods[std::size_t(i)], &y = b->clusters[c].lods[std::size_t(i)];
      ASSERT_EQ(x.indices, y.indices);
      ASSERT_EQ(x.parent, y.parent);
      ASSERT_EQ(std::memcmp(x.fine.data(), y.fine.data(), x.fine.size() * sizeof(PbVertex)), 0);
    }
}

// One LOD: nothing to morph to, the coarse buffer is the fine one and parents are
// the identity.
TEST(PbBuild, SingleLodIsItsOwnCoarse) {
  BuildOptions options;
  options.lod_count = 1;
  options.cluster_triangles = 256;
  auto pm = build_progressive_mesh(icosphere(3), options);
  ASSERT_TRUE(pm.ok()) << pm.error().message;
  ASSERT_EQ(pm->lod_count, 1);
  for (const Cluster& cluster : pm->clusters) {
    ASSERT_EQ(cluster.lods.size(), 1u);
    const ClusterLod& lod = cluster.lods[0];
    for (std::size_t j = 0; j < lod.fine.size(); ++j) {
      EXPECT_EQ(lod.parent[j], j);
      EXPECT_TRUE(same_bits(lod.fine[j], lod.coarse[j]));
    }
  }
}

// lod0_edge_length: LOD 0's area over its triangle count, as equilateral triangles;
// the coarser LODs do not count.
TEST(PbBuild, Lod0EdgeLengthIsLod0sEquilateralEdge) {
  // By hand: LOD 0 two equilateral triangles of edge 0.2 (a rhombus), LOD 1 a sliver.
  const float e = 0.2f, h = 0.5f * std::sqrt(3.0f) * e;
  ClusterLod fine, coarse;
  for (const vec3& p : {vec3(0, 0, 0), vec3(e, 0, 0), vec3(0.5f * e, h, 0), vec3(1.5f * e, h, 0)})
    fine.fine.push_back({p, 0.0f, {0, 0, 1}, 0.0f});
  fine.indices = {0, 1, 2, 1, 3, 2};
  for (const vec3& p : {vec3(0, 0, 0), vec3(10, 0, 0), vec3(0, 0.01f, 0)})
    coarse.fine.push_back({p, 0.0f, {0, 0, 1}, 0.0f});
  coarse.indices = {0, 1, 2};
  ProgressiveMesh pm;
  pm.lod_count = 2;
  pm.clusters.push_back({Sphere{}, {fine, coarse}});
  EXPECT_NEAR(lod0_edge_length(pm), e, 1e-6f);
  pm.clusters.push_back(pm.clusters.front());  // twice the area, twice the triangles
  EXPECT_NEAR(lod0_edge_length(pm), e, 1e-6f);
  EXPECT_EQ(lod0_edge_length(ProgressiveMesh{}), 0.0f);

  // Built: LOD 0 keeps the input's triangles, so its mean edge is the input's.
  const Mesh mesh = icosphere(5);
  double area = 0.0;
  for (std::size_t i = 0; i < mesh.indices.size(); i += 3) {
    const vec3 a = mesh.positions[mesh.indices[i]], b = mesh.positions[mesh.indices[i + 1]],
               c = mesh.positions[mesh.indices[i + 2]];
    area += 0.5 * double(glm::length(glm::cross(b - a, c - a)));
  }
  const double expected = std::sqrt(4.0 * area / (std::sqrt(3.0) * double(mesh.triangle_count())));
  EXPECT_NEAR(lod0_edge_length(built("icosphere", 2048).pm), expected, 1e-5 * expected);
}

// Report: sizes match the buffers, clusters are near-equal in size, stages timed.
TEST(PbBuild, ReportDescribesTheBuild) {
  const Built& b = built("bunny00.off", 4096);
  EXPECT_EQ(b.report.input_triangles, 75408u);
  ASSERT_EQ(b.report.clusters.size(), b.pm.clusters.size());
  std::size_t triangles = 0, smallest = SIZE_MAX, largest = 0;
  for (std::size_t c = 0; c < b.report.clusters.size(); ++c) {
    const auto& rc = b.report.clusters[c];
    EXPECT_EQ(rc.radius, b.pm.clusters[c].bounds.radius);
    ASSERT_EQ(rc.lods.size(), std::size_t(b.pm.lod_count));
    EXPECT_EQ(rc.lods[0].vertices, b.pm.clusters[c].lods[0].fine.size());
    triangles += rc.lods[0].triangles;
    smallest = std::min(smallest, rc.lods[0].triangles);
    largest = std::max(largest, rc.lods[0].triangles);
    EXPECT_LT(rc.lods[0].acmr, 1.0f);  // cache-ordered: well below one miss per triangle
  }
  EXPECT_EQ(triangles, 75408u);
  EXPECT_LE(largest, 4096u);
  EXPECT_LE(largest - smallest, 1u);
  EXPECT_GT(b.report.simplification_seconds, 0.0);
  EXPECT_GT(b.report.peak_memory_bytes, 0u);
}

// Progress: every stage reported, fractions in [0, 1] never decreasing per stage.
TEST(PbBuild, ProgressIsMonotonePerStage) {
  std::map<std::string, float> last;
  bool ok = true;
  Reporter reporter;
  reporter.progress = [&](std::string_view stage, float fraction) {
    auto [it, inserted] = last.emplace(std::string(stage), fraction);
    ok = ok && fraction >= 0.0f && fraction <= 1.0f && (inserted || fraction >= it->second);
    it->second = fraction;
  };
  BuildOptions options;
  options.cluster_triangles = 512;
  ASSERT_TRUE(build_progressive_mesh(icosphere(3), options, reporter).ok());
  EXPECT_TRUE(ok);
  for (const char* stage : {"clustering", "simplifying", "buffers"}) {
    ASSERT_TRUE(last.count(stage)) << stage;
    EXPECT_EQ(last[stage], 1.0f) << stage;
  }
}

// ---- bad input -------------------------------------------------------------------

std::string build_error(const Mesh& mesh, const BuildOptions& options = {}) {
  auto result = build_progressive_mesh(mesh, options);
  return result.ok() ? std::string("(no error)") : result.error().message;
}

TEST(PbBuildErrors, NonManifoldEdgeIsNamed) {
  Mesh m = icosphere(1);
  m.normals.clear();
  // A fin: a third triangle on the edge the first two vertices of triangle 0 share.
  const std::uint32_t a = m.indices[0], b = m.indices[1];
  m.positions.push_back({2.0f, 2.0f, 2.0f});
  m.indices.insert(m.indices.end(), {a, b, std::uint32_t(m.positions.size() - 1)});
  const std::string error = build_error(m);
  EXPECT_NE(error.find("mesh: 1 non-manifold edges"), std::string::npos) << error;
  EXPECT_NE(error.find(std::to_string(std::min(a, b)) + "-" + std::to_string(std::max(a, b))), std::string::npos)
      << error;
}

TEST(PbBuildErrors, NonManifoldVertexIsNamed) {
  // Two closed tetrahedra touching at vertex 0: every edge is fine, vertex 0 has two fans.
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {-1, 0, 0}, {0, -1, 0}, {0, 0, -1}};
  m.indices = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3, 0, 5, 4, 0, 4, 6, 0, 6, 5, 4, 5, 6};
  const std::string error = build_error(m);
  EXPECT_NE(error.find("non-manifold vertices (first: vertex 0"), std::string::npos) << error;
}

TEST(PbBuildErrors, InconsistentOrientationIsNamed) {
  Mesh m = icosphere(1);
  std::swap(m.indices[0], m.indices[1]);
  const std::string error = build_error(m);
  EXPECT_NE(error.find("inconsistently oriented"), std::string::npos) << error;
}

TEST(PbBuildErrors, EmptyAndInvalidMeshes) {
  EXPECT_EQ(build_error(Mesh{}), "mesh: no triangles");
  Mesh nan = icosphere(1);
  nan.positions[3].y = std::nanf("");
  EXPECT_NE(build_error(nan).find("mesh:"), std::string::npos);
  EXPECT_NE(build_error(nan), "(no error)");
  Mesh out_of_range = icosphere(1);
  out_of_range.indices[4] = 100000;
  EXPECT_NE(build_error(out_of_range), "(no error)");
  Mesh repeated = icosphere(1);
  repeated.indices[1] = repeated.indices[0];
  EXPECT_NE(build_error(repeated).find("repeats vertex"), std::string::npos) << build_error(repeated);
}

TEST(PbBuildErrors, OptionsOutOfRange) {
  const Mesh m = icosphere(1);
  BuildOptions o;
  o.lod_count = 0;
  EXPECT_NE(build_error(m, o).find("options: lod_count 0"), std::string::npos);
  o = {};
  o.cluster_triangles = 3;
  EXPECT_NE(build_error(m, o).find("options: cluster_triangles 3"), std::string::npos);
  o = {};
  o.threads = -1;
  EXPECT_NE(build_error(m, o).find("options: threads"), std::string::npos);
}

}  // namespace
}  // namespace ictinus::pb_geometry

namespace ictinus::pb_geometry {
namespace {

// The ambient stream (bent normal + AO per input vertex): every LOD vertex carries
// its own input vertex's value (surviving vertices keep their positions, so the
// position says which one), and beside it exactly its parent's.
vec4 ambient_of(const vec3& p) { return {glm::normalize(p + vec3(0.1f, 0.2f, 0.3f)), 0.5f + 0.25f * p.y}; }

TEST(PbAmbient, EveryLodCarriesItsVerticesAmbientAndItsParents) {
  const Mesh mesh = testing_meshes::icosphere(4);
  std::vector<vec4> ambient;
  for (const vec3& p : mesh.positions) ambient.push_back(ambient_of(p));
  BuildOptions options;
  options.lod_count = 4;
  options.cluster_triangles = 512;
  options.vertex_ambient = ambient;
  auto pm = build_progressive_mesh(mesh, options);
  ASSERT_TRUE(pm) << pm.error().message;
  for (const Cluster& c : pm->clusters)
    for (int lod = 0; lod < pm->lod_count; ++lod) {
      const ClusterLod& l = c.lods[std::size_t(lod)];
      ASSERT_EQ(l.ambient.size(), l.fine.size());
      ASSERT_EQ(l.ambient_coarse.size(), l.fine.size());
      const ClusterLod& next = c.lods[std::size_t(std::min(lod + 1, pm->lod_count - 1))];
      for (std::size_t j = 0; j < l.fine.size(); ++j) {
        EXPECT_EQ(l.ambient[j], ambient_of(l.fine[j].position));
        EXPECT_EQ(l.ambient_coarse[j], ambient_of(l.coarse[j].position));
        EXPECT_EQ(l.ambient_coarse[j], next.ambient[l.parent[j]]) << "LOD " << lod << " vertex " << j;
      }
    }
}

TEST(PbAmbient, WrongSizeOrNotFiniteIsAnError) {
  const Mesh mesh = testing_meshes::icosphere(2);
  std::vector<vec4> ambient(mesh.positions.size() - 1, vec4(0, 1, 0, 1));
  BuildOptions options;
  options.vertex_ambient = ambient;
  auto short_stream = build_progressive_mesh(mesh, options);
  ASSERT_FALSE(short_stream);
  EXPECT_NE(short_stream.error().message.find("vertex ambient: " + std::to_string(ambient.size()) + " values for"),
            std::string::npos)
      << short_stream.error().message;
  ambient.push_back(vec4(NAN));
  options.vertex_ambient = ambient;
  auto nan = build_progressive_mesh(mesh, options);
  ASSERT_FALSE(nan);
  EXPECT_NE(nan.error().message.find("vertex ambient: not finite"), std::string::npos);
  // Without a stream, none in the buffers.
  options.vertex_ambient = {};
  auto none = build_progressive_mesh(mesh, options);
  ASSERT_TRUE(none);
  EXPECT_TRUE(none->clusters[0].lods[0].ambient.empty());
}

}  // namespace
}  // namespace ictinus::pb_geometry

namespace ictinus::pb_geometry {
namespace {

TEST(PbBuild, ARadiusBoundSplitsSprawlingClustersOnly) {
  // A unit grid (40 x 40 quads, 3200 triangles): by count alone it is one cluster of
  // radius ~0.7; bounded to 0.2, every cluster fits and every triangle is still drawn once.
  const Mesh grid = uv_grid(40);
  auto one = build_progressive_mesh(grid, {.lod_count = 2, .cluster_triangles = 4096});
  ASSERT_TRUE(one) << one.error().message;
  ASSERT_EQ(one->clusters.size(), 1u);
  EXPECT_GT(one->clusters[0].bounds.radius, 0.6f);
  auto bounded = build_progressive_mesh(grid, {.lod_count = 2, .cluster_triangles = 4096, .max_cluster_radius = 0.2f});
  ASSERT_TRUE(bounded) << bounded.error().message;
  EXPECT_GE(bounded->clusters.size(), 8u);
  std::size_t triangles = 0;
  for (const Cluster& c : bounded->clusters) {
    EXPECT_LE(c.bounds.radius, 0.2f * 1.001f);
    triangles += c.lods[0].indices.size() / 3;
  }
  EXPECT_EQ(triangles, grid.triangle_count());
  EXPECT_FALSE(build_progressive_mesh(grid, {.max_cluster_radius = -1.0f}));
}

}  // namespace
}  // namespace ictinus::pb_geometry
