// Charts with straight boundaries (charts.hpp): disk regions, boundary loops,
// corners, the convex outline, Tutte's embedding; stretch.cpp optimizes it.
//
// Why these corners make Tutte's embedding valid (Floater 2003, "One-to-one
// piecewise linear mappings over triangulations", Theorem 1): the outline is a
// convex polygon, and no interior edge may join two boundary vertices of one
// straight side (a "dividing edge": the triangles between it and the side would
// be flat). The corners lie on a strictly convex curve, so the polygon is strictly
// convex at each of them, and for every interior edge whose two ends are on the
// boundary we make sure each of the two boundary arcs between them has a corner
// strictly inside it. That also covers the "ear" (a triangle with two boundary
// edges): its third edge is such an edge and the ear's tip becomes a corner.
#include <ictinus/core/mesh_ops.hpp>
#include <ictinus/core/parallel.hpp>
#include <ictinus/pb_texture/charts.hpp>

#include "internal.hpp"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <numeric>
#include <string>
#include <unordered_map>

namespace ictinus::pb_texture {
namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
constexpr double kPi = 3.14159265358979323846;
// A chart is split for its stretch only if each half would have at least this many triangles.
constexpr std::size_t kMinSplitTriangles = 32;
// Exponent p of the outline curve |x|^p + |y|^p = 1: strictly convex for any p > 1,
// closer to the square (better packing) as p grows.
constexpr double kSuperellipse = 4.0;

// Per half-edge 3t + k (the edge from corner k to corner k + 1 of triangle t): the
// triangle across it, or kNone on the mesh border.
Result<std::vector<std::uint32_t>> triangle_neighbours(const Mesh& mesh) {
  const std::size_t triangles = mesh.triangle_count();
  struct HalfEdge {
    std::uint64_t key;  // (min, max) vertex ids
    std::uint32_t half;
    bool forward;  // min -> max
  };
  std::vector<HalfEdge> edges(3 * triangles);
  for (std::size_t h = 0; h < 3 * triangles; ++h) {
    const std::uint32_t a = mesh.indices[h], b = mesh.indices[3 * (h / 3) + (h % 3 + 1) % 3];
    edges[h] = {(std::uint64_t(std::min(a, b)) << 32) | std::max(a, b), std::uint32_t(h), a < b};
  }
  std::sort(edges.begin(), edges.end(),
            [](const HalfEdge& x, const HalfEdge& y) { return x.key < y.key || (x.key == y.key && x.half < y.half); });
  std::vector<std::uint32_t> across(3 * triangles, kNone);
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j].key == edges[i].key) ++j;
    const std::string name = std::to_string(edges[i].key >> 32) + "-" + std::to_string(edges[i].key & 0xffffffffu);
    if (j - i > 2) return make_error("mesh", "edge " + name + " has " + std::to_string(j - i) + " triangles");
    if (j - i == 2) {
      if (edges[i].forward == edges[i + 1].forward)
        return make_error("mesh", "edge " + name + " has two triangles of inconsistent orientation");
      across[edges[i].half] = edges[i + 1].half / 3;
      across[edges[i + 1].half] = edges[i].half / 3;
    }
    i = j;
  }
  return across;
}

// Disk-preserving region growing (charts.hpp step 1). A triangle joins the
// current region, a topological disk, only if the result is still one: it shares
// one edge with the region and its third vertex is not yet in the region, or it
// shares two edges (closing the fan of their common vertex). Breadth first from a
// seed near the cluster's centroid; what a region cannot take seeds the next.
std::vector<std::uint32_t> grow_disks(const Mesh& mesh, std::span<const std::uint32_t> triangle_cluster,
                                      std::uint32_t cluster_count, const std::vector<std::uint32_t>& across,
                                      std::uint32_t& region_count) {
  const std::size_t triangles = mesh.triangle_count();
  std::vector<std::vector<std::uint32_t>> by_cluster(cluster_count);
  for (std::uint32_t t = 0; t < triangles; ++t) by_cluster[triangle_cluster[t]].push_back(t);
  std::vector<std::uint32_t> region(triangles, kNone);
  std::vector<std::uint32_t> stamp(mesh.vertex_count(), kNone);  // last region holding the vertex
  region_count = 0;
  auto centroid = [&](std::uint32_t t) {
    const std::uint32_t* i = &mesh.indices[3 * t];
    return (mesh.positions[i[0]] + mesh.positions[i[1]] + mesh.positions[i[2]]) / 3.0f;
  };
  std::deque<std::uint32_t> queue;
  for (std::uint32_t c = 0; c < cluster_count; ++c) {
    const std::vector<std::uint32_t>& list = by_cluster[c];
    if (list.empty()) continue;
    vec3 center(0.0f);
    for (std::uint32_t t : list) center += centroid(t);
    center /= float(list.size());
    std::vector<std::uint32_t> order(list);
    std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
      return glm::length(centroid(a) - center) < glm::length(centroid(b) - center);
    });
    for (std::uint32_t seed : order) {
      if (region[seed] != kNone) continue;
      const std::uint32_t r = region_count++;
      auto add = [&](std::uint32_t t) {
        region[t] = r;
        for (int k = 0; k < 3; ++k) stamp[mesh.indices[3 * t + k]] = r;
        for (int k = 0; k < 3; ++k) {
          const std::uint32_t n = across[3 * t + k];
          if (n != kNone && region[n] == kNone && triangle_cluster[n] == c) queue.push_back(n);
        }
      };
      add(seed);
      while (!queue.empty()) {
        const std::uint32_t t = queue.front();
        queue.pop_front();
        if (region[t] != kNone) continue;
        int shared = 0, shared_edge = 0;
        for (int k = 0; k < 3; ++k) {
          const std::uint32_t n = across[3 * t + k];
          if (n != kNone && region[n] == r) ++shared, shared_edge = k;
        }
        const std::uint32_t opposite = mesh.indices[3 * t + (shared_edge + 2) % 3];
        if (shared == 2 || (shared == 1 && stamp[opposite] != r)) add(t);
        // Otherwise it waits until another neighbour joins and queues it again.
      }
    }
  }
  return region;
}

// The triangles around each vertex: those of v are triangles[begin[v] .. begin[v + 1]).
struct VertexFans {
  std::vector<std::uint32_t> begin, triangles;

  explicit VertexFans(const Mesh& mesh) : begin(mesh.vertex_count() + 1, 0), triangles(mesh.indices.size()) {
    for (std::uint32_t v : mesh.indices) ++begin[v + 1];
    for (std::size_t v = 0; v < mesh.vertex_count(); ++v) begin[v + 1] += begin[v];
    std::vector<std::uint32_t> fill(begin.begin(), begin.end() - 1);
    for (std::size_t i = 0; i < mesh.indices.size(); ++i) triangles[fill[mesh.indices[i]]++] = std::uint32_t(i / 3);
  }
  std::span<const std::uint32_t> of(std::uint32_t v) const {
    return std::span<const std::uint32_t>(triangles).subspan(begin[v], begin[v + 1] - begin[v]);
  }
};

// Boundary smoothing: an "ear" of region R (a triangle attached to R by one edge
// whose other two edges both border the same region Q, its tip in no other
// triangle of R) moves to Q. Both stay disks: R loses a triangle whose tip leaves
// it, Q gains one sharing two edges that closes the fan of the tip (Q's one fan
// piece there spans every other triangle of the tip). Each ear would otherwise be
// a chart corner (charts.cpp: the ear's tip) and a vertex the simplifier must keep.
void smooth_boundaries(const Mesh& mesh, const std::vector<std::uint32_t>& across, const VertexFans& fans,
                       std::vector<std::uint32_t>& region, std::uint32_t region_count) {
  const std::size_t triangles = mesh.triangle_count();
  std::vector<std::uint32_t> size(region_count, 0);
  for (std::uint32_t r : region) ++size[r];
  for (int pass = 0; pass < 8; ++pass) {
    std::size_t moved = 0;
    for (std::uint32_t t = 0; t < triangles; ++t) {
      const std::uint32_t r = region[t];
      if (size[r] <= 1) continue;
      std::uint32_t other[3];
      for (int k = 0; k < 3; ++k) other[k] = across[3 * t + k] == kNone ? kNone : region[across[3 * t + k]];
      for (int k = 0; k < 3; ++k) {
        // Edge k attaches t to R; edges k+1 and k+2 border the same Q; the tip is
        // the vertex shared by edges k+1 and k+2: corner k+2.
        const std::uint32_t q = other[(k + 1) % 3];
        if (other[k] != r || q == kNone || q == r || other[(k + 2) % 3] != q) continue;
        const std::uint32_t tip = mesh.indices[3 * t + (k + 2) % 3];
        // The tip in no other triangle of R.
        bool alone = true;
        for (std::uint32_t f : fans.of(tip)) alone = alone && (f == t || region[f] != r);
        if (!alone) continue;
        region[t] = q;
        --size[r];
        ++size[q];
        ++moved;
        break;
      }
    }
    if (moved == 0) break;
  }
}

// Sliver merging: a region of at most kSliverTriangles triangles (left over where
// growing closed around a part, or where a cluster cut a part's edge off) joins the
// neighbour it shares most edges with, if the union is still a disk: the two
// disks then meet along one path of boundary edges, i.e. their shared vertices
// and edges form one connected piece with one vertex more than edges (a tree on
// a boundary curve is a path), and the sliver keeps some boundary of its own (else
// the union would close up). Each sliver would otherwise be a chart with at least
// three corners (vertices no LOD removes) and, sharing a cluster's texture, a
// gutter as wide as a coarsest texel. A sliver joins a region of another cluster
// only if that cluster's box then keeps half its diagonal (the clustering's
// radius, pb_geometry) within `max_half_diagonal`, the input clusters' largest:
// a sliver reaching out of its neighbour would raise the largest cluster radius,
// and with it the smallest safe LOD band of the whole mesh (pb_geometry/lod.hpp).
// `region_cluster`: per region, the cluster it belongs to. Returns the new region
// count (ids compacted).
constexpr std::size_t kSliverTriangles = 16;

float half_diagonal(const Aabb& box) { return 0.5f * glm::length(box.extent()); }

std::uint32_t merge_slivers(const Mesh& mesh, const std::vector<std::uint32_t>& across, const VertexFans& fans,
                            std::vector<std::uint32_t>& region, std::uint32_t region_count,
                            std::span<const std::uint32_t> region_cluster, float max_half_diagonal) {
  if (region_count == 0) return 0;
  const std::size_t triangles = mesh.triangle_count();
  std::vector<std::vector<std::uint32_t>> members(region_count);
  for (std::uint32_t t = 0; t < triangles; ++t) members[region[t]].push_back(t);
  const auto expand = [&](Aabb& box, std::span<const std::uint32_t> ts) {
    for (std::uint32_t t : ts)
      for (int k = 0; k < 3; ++k) box.expand(mesh.positions[mesh.indices[3 * std::size_t(t) + std::size_t(k)]]);
  };
  std::vector<Aabb> cluster_box(*std::max_element(region_cluster.begin(), region_cluster.end()) + 1);
  for (std::uint32_t r = 0; r < region_count; ++r) expand(cluster_box[region_cluster[r]], members[r]);
  auto in_region = [&](std::uint32_t v, std::uint32_t q) {
    for (std::uint32_t f : fans.of(v))
      if (region[f] == q) return true;
    return false;
  };
  for (std::uint32_t r = 0; r < region_count; ++r) {
    std::vector<std::uint32_t>& sliver = members[r];
    if (sliver.empty() || sliver.size() > kSliverTriangles) continue;
    // Its boundary edges, by the region across (kNone: the mesh border).
    std::map<std::uint32_t, std::vector<std::pair<std::uint32_t, std::uint32_t>>> shared;
    std::size_t boundary = 0;
    for (std::uint32_t t : sliver)
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t n = across[3 * t + k];
        if (n != kNone && region[n] == r) continue;
        ++boundary;
        if (n != kNone) shared[region[n]].emplace_back(mesh.indices[3 * t + k], mesh.indices[3 * t + (k + 1) % 3]);
      }
    std::uint32_t best = kNone;
    std::size_t best_edges = 0;
    for (const auto& [q, edges] : shared) {
      if (edges.size() <= best_edges || edges.size() >= boundary) continue;
      if (region_cluster[q] != region_cluster[r]) {
        Aabb grown = cluster_box[region_cluster[q]];
        expand(grown, sliver);
        if (half_diagonal(grown) > max_half_diagonal) continue;
      }
      // The shared vertices: the sliver's vertices that are also q's.
      std::vector<std::uint32_t> vertices;
      for (std::uint32_t t : sliver)
        for (int k = 0; k < 3; ++k) vertices.push_back(mesh.indices[3 * t + k]);
      std::sort(vertices.begin(), vertices.end());
      vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
      std::vector<std::uint32_t> common;
      for (std::uint32_t v : vertices)
        if (in_region(v, q)) common.push_back(v);
      if (common.size() != edges.size() + 1) continue;
      // Connected: a walk over the shared edges from one shared vertex reaches all.
      std::vector<std::uint32_t> reached{edges.front().first};
      for (bool grew = true; grew;) {
        grew = false;
        for (const auto& [a, b] : edges) {
          const bool ha = std::find(reached.begin(), reached.end(), a) != reached.end();
          const bool hb = std::find(reached.begin(), reached.end(), b) != reached.end();
          if (ha != hb) reached.push_back(ha ? b : a), grew = true;
        }
      }
      if (reached.size() != common.size()) continue;
      best = q;
      best_edges = edges.size();
    }
    if (best == kNone) continue;
    expand(cluster_box[region_cluster[best]], sliver);
    for (std::uint32_t t : sliver) region[t] = best;
    members[best].insert(members[best].end(), sliver.begin(), sliver.end());
    sliver.clear();
  }
  std::vector<std::uint32_t> dense(region_count, kNone);
  std::uint32_t next_id = 0;
  for (std::uint32_t r = 0; r < region_count; ++r)
    if (!members[r].empty()) dense[r] = next_id++;
  for (std::uint32_t& r : region) r = dense[r];
  return next_id;
}

// Per region, the cluster it belongs to: itself (a chart is a cluster), or with
// several charts per cluster the input cluster most of its triangles come from (an
// ear may have moved in from a neighbour; ties to the lowest id).
std::vector<std::uint32_t> region_clusters(std::span<const std::uint32_t> triangle_cluster,
                                           const std::vector<std::uint32_t>& region, std::uint32_t region_count,
                                           const ChartOptions& options) {
  std::vector<std::uint32_t> cluster(region_count);
  if (!options.several_charts_per_cluster) {
    std::iota(cluster.begin(), cluster.end(), 0u);
    return cluster;
  }
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;  // (region, input cluster) per triangle
  pairs.reserve(region.size());
  for (std::size_t t = 0; t < region.size(); ++t) pairs.emplace_back(region[t], triangle_cluster[t]);
  std::sort(pairs.begin(), pairs.end());
  std::vector<std::size_t> best(region_count, 0);
  for (std::size_t i = 0; i < pairs.size();) {
    std::size_t j = i;
    while (j < pairs.size() && pairs[j] == pairs[i]) ++j;
    if (j - i > best[pairs[i].first]) best[pairs[i].first] = j - i, cluster[pairs[i].first] = pairs[i].second;
    i = j;
  }
  return cluster;
}

vec2 superellipse_point(double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  const double r =
      std::pow(std::pow(std::abs(c), kSuperellipse) + std::pow(std::abs(s), kSuperellipse), -1.0 / kSuperellipse);
  return vec2(float(0.5 + 0.5 * r * c), float(0.5 + 0.5 * r * s));
}

// One chart from its triangles: loop, corners, outline, Tutte (steps 2 to 4).
Result<void> embed_chart(const Mesh& mesh, const std::vector<std::uint32_t>& across,
                         const std::vector<std::uint32_t>& region, const std::vector<std::uint32_t>& vertex_regions,
                         std::span<const std::uint8_t> avoid, std::uint32_t id, Chart& chart) {
  for (std::uint32_t t : chart.triangles)
    for (int k = 0; k < 3; ++k) chart.vertices.push_back(mesh.indices[3 * t + k]);
  std::sort(chart.vertices.begin(), chart.vertices.end());
  chart.vertices.erase(std::unique(chart.vertices.begin(), chart.vertices.end()), chart.vertices.end());
  const std::size_t n = chart.vertices.size();

  // Boundary half-edges a -> b (the chart on their left) and what lies across each.
  std::vector<std::uint32_t> next(n, kNone), label(n, kNone);
  std::size_t boundary_edges = 0;
  chart.area = 0.0;
  for (std::uint32_t t : chart.triangles) {
    const std::uint32_t* i = &mesh.indices[3 * t];
    chart.area += 0.5 * glm::length(glm::cross(glm::dvec3(mesh.positions[i[1]] - mesh.positions[i[0]]),
                                               glm::dvec3(mesh.positions[i[2]] - mesh.positions[i[0]])));
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t other = across[3 * t + k];
      if (other != kNone && region[other] == id) continue;
      const std::uint32_t a = chart.local(i[k]);
      if (next[a] != kNone) return make_error("mesh", "chart " + std::to_string(id) + " is not a disk");
      next[a] = chart.local(i[(k + 1) % 3]);
      label[a] = other == kNone ? kNone - 1 : region[other];
      ++boundary_edges;
    }
  }
  std::uint32_t start = kNone;
  for (std::uint32_t v = 0; v < n && start == kNone; ++v)
    if (next[v] != kNone) start = v;
  if (start == kNone) return make_error("mesh", "chart " + std::to_string(id) + " has no boundary (a closed surface)");
  std::vector<std::uint32_t> loop;  // local ids
  for (std::uint32_t v = start; loop.size() <= boundary_edges; v = next[v]) {
    loop.push_back(v);
    if (next[v] == start) break;
  }
  if (loop.size() != boundary_edges || loop.size() < 3)
    return make_error("mesh", "chart " + std::to_string(id) + " has more than one boundary loop");
  const std::size_t m = loop.size();
  std::vector<int> position(n, -1);
  for (std::size_t j = 0; j < m; ++j) position[loop[j]] = int(j);
  std::vector<double> arc(m + 1, 0.0);  // 3D arc length from loop[0]
  for (std::size_t j = 0; j < m; ++j)
    arc[j + 1] = arc[j] + glm::length(glm::dvec3(mesh.positions[chart.vertices[loop[(j + 1) % m]]] -
                                                 mesh.positions[chart.vertices[loop[j]]]));
  const double length = arc[m];

  // Corners: where the neighbour across the boundary changes, or 3+ clusters meet.
  std::vector<std::uint8_t> corner(m, 0);
  for (std::size_t j = 0; j < m; ++j) {
    const std::uint32_t in = label[loop[(j + m - 1) % m]], out = label[loop[j]];
    corner[j] = in != out || vertex_regions[chart.vertices[loop[j]]] >= 3;
  }
  // The corners chosen below go where they are wanted, or to the nearest loop
  // vertex within `reach` steps that is not one to avoid (ChartOptions::avoid_corners).
  const auto avoided = [&](std::size_t j) { return !avoid.empty() && avoid[chart.vertices[loop[j]]]; };
  const auto place = [&](std::size_t j, std::size_t reach) {
    for (std::size_t d = 0; d <= reach; ++d)
      for (const std::size_t k : {(j + d) % m, (j + m - d % m) % m})
        if (!avoided(k)) return k;
    return j;
  };
  // Four square-like corners, at the arc positions that land on the diagonals.
  for (int q = 0; q < 4; ++q) {
    const double target = (0.125 + 0.25 * q) * length;
    const std::size_t j = std::size_t(std::lower_bound(arc.begin(), arc.end() - 1, target) - arc.begin());
    const std::size_t best =
        j > 0 && target - arc[j - 1] < arc[std::min(j, m - 1)] - target ? j - 1 : std::min(j, m - 1);
    corner[place(best, m / 8)] = 1;
  }
  // Every interior edge between two boundary vertices: a corner strictly inside each arc.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> chords;
  for (std::uint32_t t : chart.triangles)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t other = across[3 * t + k];
      if (other == kNone || region[other] != id) continue;
      const std::uint32_t a = chart.local(mesh.indices[3 * t + k]), b = chart.local(mesh.indices[3 * t + (k + 1) % 3]);
      if (a < b && position[a] >= 0 && position[b] >= 0) chords.emplace_back(a, b);
    }
  for (bool changed = true; changed;) {
    changed = false;
    std::vector<int> before(m + 1, 0);  // corners in loop[0, j)
    for (std::size_t j = 0; j < m; ++j) before[j + 1] = before[j] + corner[j];
    auto corners_strictly_inside = [&](int from, int to) {  // open arc (from, to) walking forward
      if (from < to) return before[to] - before[from + 1];
      return (before[m] - before[from + 1]) + before[to];
    };
    for (const auto& [a, b] : chords) {
      const int pa = position[a], pb = position[b];
      for (const auto& [from, to] : {std::pair{pa, pb}, std::pair{pb, pa}}) {
        if (corners_strictly_inside(from, to) > 0) continue;
        const int span = (to - from + int(m)) % int(m);
        // Strictly inside the arc: from + 1 .. to - 1 (span >= 2, the chord being no boundary edge).
        corner[place(std::size_t((from + span / 2) % int(m)), std::size_t((span - 2) / 2))] = 1;
        changed = true;
      }
    }
  }
  for (int count = int(std::count(corner.begin(), corner.end(), 1)); count < 3; ++count) {
    // At least a triangle: the vertex farthest (in loop steps) from every corner,
    // one not to avoid if there is one.
    std::size_t best = 0;
    int best_gap = -1;
    bool best_avoided = true;
    for (std::size_t j = 0; j < m; ++j) {
      if (corner[j]) continue;
      int gap = int(m);
      for (std::size_t i = 0; i < m; ++i)
        if (corner[i]) gap = std::min(gap, std::min(int((j - i + m) % m), int((i - j + m) % m)));
      if (std::pair{!avoided(j), gap} > std::pair{!best_avoided, best_gap})
        best_gap = gap, best = j, best_avoided = avoided(j);
    }
    corner[best] = 1;
  }

  // Outline: corners on the superellipse by arc length, the rest on the segments.
  chart.uvs.assign(n, vec2(0.5f));
  std::vector<std::size_t> corner_at;
  for (std::size_t j = 0; j < m; ++j)
    if (corner[j]) corner_at.push_back(j);
  std::vector<vec2> corner_uv(corner_at.size());
  for (std::size_t c = 0; c < corner_at.size(); ++c)
    corner_uv[c] = superellipse_point(2.0 * kPi * arc[corner_at[c]] / length);
  for (std::size_t c = 0; c < corner_at.size(); ++c) {
    const std::size_t j0 = corner_at[c], j1 = corner_at[(c + 1) % corner_at.size()];
    const double s0 = arc[j0], s1 = j1 > j0 ? arc[j1] : arc[j1] + length;
    const vec2 p0 = corner_uv[c], p1 = corner_uv[(c + 1) % corner_at.size()];
    for (std::size_t j = j0;; j = (j + 1) % m) {  // [j0, j1)
      const double s = j >= j0 ? arc[j] : arc[j] + length;
      chart.uvs[loop[j]] = p0 + (p1 - p0) * float((s - s0) / (s1 - s0));
      if ((j + 1) % m == j1) break;
    }
  }
  chart.boundary.clear();
  chart.corners.clear();
  for (std::size_t j = 0; j < m; ++j) {
    chart.boundary.push_back(chart.vertices[loop[j]]);
    if (corner[j]) chart.corners.push_back(chart.vertices[loop[j]]);
  }

  // Tutte: each interior vertex at the average of its neighbours.
  std::vector<int> unknown(n, -1);
  int interior = 0;
  for (std::uint32_t v = 0; v < n; ++v)
    if (position[v] < 0) unknown[v] = interior++;
  chart.interior_vertices = interior;
  if (interior == 0) return {};
  std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
  for (std::uint32_t t : chart.triangles)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = chart.local(mesh.indices[3 * t + k]), b = chart.local(mesh.indices[3 * t + (k + 1) % 3]);
      edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  std::vector<Eigen::Triplet<double>> entries;
  std::vector<double> degree(std::size_t(interior), 0.0);
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(interior, 2);
  for (const auto& [a, b] : edges) {
    for (const auto& [x, y] : {std::pair{a, b}, std::pair{b, a}}) {
      if (unknown[x] < 0) continue;
      degree[std::size_t(unknown[x])] += 1.0;
      if (unknown[y] >= 0)
        entries.emplace_back(unknown[x], unknown[y], -1.0);
      else
        rhs.row(unknown[x]) += Eigen::RowVector2d(chart.uvs[y].x, chart.uvs[y].y);
    }
  }
  for (int i = 0; i < interior; ++i) entries.emplace_back(i, i, degree[std::size_t(i)]);
  Eigen::SparseMatrix<double> laplacian(interior, interior);
  laplacian.setFromTriplets(entries.begin(), entries.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(laplacian);
  if (solver.info() != Eigen::Success)
    return make_error("mesh", "chart " + std::to_string(id) + ": the Tutte system could not be factored");
  const Eigen::MatrixXd solution = solver.solve(rhs);
  if (solver.info() != Eigen::Success)
    return make_error("mesh", "chart " + std::to_string(id) + ": the Tutte system could not be solved");
  for (std::uint32_t v = 0; v < n; ++v)
    if (unknown[v] >= 0) chart.uvs[v] = vec2(float(solution(unknown[v], 0)), float(solution(unknown[v], 1)));
  return {};
}

// Splits the triangles `piece` (all of region id region[piece[0]]) in two: the
// two triangles farthest apart by breadth-first steps over shared edges (the far
// end of a search from the first, then the far end of a search from that) seed
// two halves, and each triangle joins the nearer seed. The second half gets
// cluster id `fresh` in `clusters`; grow_disks makes each half a disk later.
void split_in_two(const std::vector<std::uint32_t>& across, const std::vector<std::uint32_t>& piece,
                  const std::vector<std::uint32_t>& region, std::uint32_t fresh, std::vector<std::uint32_t>& clusters) {
  const std::uint32_t id = region[piece.front()];
  std::unordered_map<std::uint32_t, std::uint32_t> steps_a, steps_b;
  auto search = [&](std::uint32_t seed, std::unordered_map<std::uint32_t, std::uint32_t>& steps) {
    steps.clear();
    std::deque<std::uint32_t> queue{seed};
    steps[seed] = 0;
    std::uint32_t last = seed;
    while (!queue.empty()) {
      const std::uint32_t t = queue.front();
      queue.pop_front();
      last = t;
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t n = across[3 * t + k];
        if (n == kNone || region[n] != id || steps.count(n)) continue;
        steps[n] = steps[t] + 1;
        queue.push_back(n);
      }
    }
    return last;
  };
  const std::uint32_t a = search(piece.front(), steps_a);
  const std::uint32_t b = search(a, steps_a);  // steps_a: from a
  search(b, steps_b);
  for (std::uint32_t t : piece) {
    const auto da = steps_a.find(t), db = steps_b.find(t);
    const std::uint32_t sa = da == steps_a.end() ? kNone : da->second, sb = db == steps_b.end() ? kNone : db->second;
    clusters[t] = sb < sa ? fresh : id;
  }
}

}  // namespace

std::uint32_t Chart::local(std::uint32_t vertex) const {
  return std::uint32_t(std::lower_bound(vertices.begin(), vertices.end(), vertex) - vertices.begin());
}

double uv_overlap(const Mesh& mesh, const Chart& chart) {
  std::vector<std::uint32_t> tri, loop;
  for (std::uint32_t t : chart.triangles)
    for (int k = 0; k < 3; ++k) tri.push_back(chart.local(mesh.indices[3 * std::size_t(t) + std::size_t(k)]));
  for (std::uint32_t v : chart.boundary) loop.push_back(chart.local(v));
  const std::vector<glm::dvec2> uv(chart.uvs.begin(), chart.uvs.end());
  return detail::uv_overlap(tri, uv, loop);
}

std::size_t flipped_uv_triangles(const Mesh& mesh, const ChartSet& charts) {
  std::size_t flipped = 0;
  for (const Chart& chart : charts.charts)
    for (std::uint32_t t : chart.triangles) {
      const std::uint32_t* i = &mesh.indices[3 * t];
      const vec2 a = chart.uv_of(i[0]), b = chart.uv_of(i[1]), c = chart.uv_of(i[2]);
      flipped += !((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x) > 0.0f);
    }
  return flipped;
}

double l2_stretch(const Mesh& mesh, std::span<const std::uint32_t> triangles, std::span<const vec2> corner_uvs) {
  double weighted = 0.0, area_3d = 0.0, area_uv = 0.0;
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    const std::uint32_t* v = &mesh.indices[3 * triangles[i]];
    const detail::StretchTerms s =
        detail::stretch_terms(mesh.positions[v[0]], mesh.positions[v[1]], mesh.positions[v[2]], corner_uvs[3 * i],
                              corner_uvs[3 * i + 1], corner_uvs[3 * i + 2]);
    if (!(s.area_uv > 0.0)) return std::numeric_limits<double>::infinity();
    weighted += s.area_3d * s.l2_squared;
    area_3d += s.area_3d;
    area_uv += s.area_uv;
  }
  if (!(area_3d > 0.0)) return 1.0;
  return std::sqrt(weighted / area_3d) * std::sqrt(area_uv / area_3d);
}

Result<ChartSet> build_charts(const Mesh& mesh, std::span<const std::uint32_t> triangle_cluster,
                              std::uint32_t cluster_count, const ChartOptions& options, const Reporter& reporter) {
  const auto start = std::chrono::steady_clock::now();
  if (auto ok = validate_mesh(mesh, "mesh"); !ok) return ok.error();
  const std::size_t triangles = mesh.triangle_count();
  if (triangle_cluster.size() != triangles)
    return make_error("mesh", std::to_string(triangle_cluster.size()) + " cluster ids for " +
                                  std::to_string(triangles) + " triangles");
  for (std::size_t t = 0; t < triangles; ++t)
    if (triangle_cluster[t] >= cluster_count)
      return make_error("mesh", "triangle " + std::to_string(t) + " has cluster " +
                                    std::to_string(triangle_cluster[t]) + " of " + std::to_string(cluster_count));
  if (options.stretch_passes < 0)
    return make_error("options", "stretch_passes " + std::to_string(options.stretch_passes) + " is negative");
  auto across = triangle_neighbours(mesh);
  if (!across) return across.error();

  if (!(options.max_stretch > 1.0))
    return make_error("options", "max_stretch " + std::to_string(options.max_stretch) + " is not above 1");
  if (options.max_split_rounds < 0)
    return make_error("options", "max_split_rounds " + std::to_string(options.max_split_rounds) + " is negative");

  reporter.report("charts", 0.0f);
  const int threads = worker_threads(options.threads);
  // Triangles per vertex: ears' tips, slivers' shared vertices, the charts a chart's embedding depends on.
  const VertexFans fans(mesh);
  std::vector<std::uint8_t> avoid;  // per vertex: ChartOptions::avoid_corners
  if (!options.avoid_corners.empty()) {
    avoid.assign(mesh.vertex_count(), 0);
    for (std::uint32_t v : options.avoid_corners)
      if (v < avoid.size()) avoid[v] = 1;
  }

  // The input clusters' largest radius (pb_geometry's: half the diagonal of the box).
  std::vector<Aabb> input_box(cluster_count);
  for (std::size_t i = 0; i < mesh.indices.size(); ++i)
    input_box[triangle_cluster[i / 3]].expand(mesh.positions[mesh.indices[i]]);
  float max_half_diagonal = 0.0f;
  for (const Aabb& box : input_box) max_half_diagonal = std::max(max_half_diagonal, half_diagonal(box));

  ChartSet set;
  set.input_clusters = cluster_count;
  std::vector<std::uint32_t> clusters(triangle_cluster.begin(), triangle_cluster.end());
  std::uint32_t cluster_ids = cluster_count;
  // Per triangle: the optimized stretch of the chart it was in when that chart
  // was first split (NaN: never split).
  std::vector<double> unsplit(triangles, std::numeric_limits<double>::quiet_NaN());
  std::vector<Chart> previous;
  for (int round = 0;; ++round) {
    std::uint32_t region_count = 0;
    std::vector<std::uint32_t> region = grow_disks(mesh, clusters, cluster_ids, *across, region_count);
    smooth_boundaries(mesh, *across, fans, region, region_count);
    region_count = merge_slivers(mesh, *across, fans, region, region_count,
                                 region_clusters(triangle_cluster, region, region_count, options), max_half_diagonal);
    std::vector<Chart> charts(region_count);
    for (std::uint32_t t = 0; t < triangles; ++t) charts[region[t]].triangles.push_back(t);

    // Distinct regions around each vertex (3 or more make it a corner).
    std::vector<std::uint32_t> vertex_regions(mesh.vertex_count(), 0);
    {
      std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
      pairs.reserve(3 * triangles);
      for (std::uint32_t t = 0; t < triangles; ++t)
        for (int k = 0; k < 3; ++k) pairs.emplace_back(mesh.indices[3 * t + k], region[t]);
      std::sort(pairs.begin(), pairs.end());
      pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
      for (const auto& [v, r] : pairs) ++vertex_regions[v];
    }

    // A chart of the last round is kept as it is if its triangles and those of
    // every chart touching it (by a vertex) are unchanged: its loop, corners and
    // embedding would come out the same.
    std::vector<std::int64_t> same(region_count, -1);
    if (!previous.empty()) {
      std::map<std::vector<std::uint32_t>, std::size_t> by_triangles;
      for (std::size_t c = 0; c < previous.size(); ++c) by_triangles.emplace(previous[c].triangles, c);
      for (std::size_t c = 0; c < region_count; ++c)
        if (auto it = by_triangles.find(charts[c].triangles); it != by_triangles.end())
          same[c] = std::int64_t(it->second);
      std::vector<std::uint8_t> keep(region_count, 0);
      for (std::size_t c = 0; c < region_count; ++c) {
        bool ok = same[c] >= 0;
        for (std::size_t i = 0; i < charts[c].triangles.size() && ok; ++i)
          for (int k = 0; k < 3 && ok; ++k) {
            const std::uint32_t v = mesh.indices[3 * std::size_t(charts[c].triangles[i]) + std::size_t(k)];
            for (std::uint32_t f : fans.of(v)) ok = ok && same[region[f]] >= 0;
          }
        keep[c] = ok;
      }
      for (std::size_t c = 0; c < region_count; ++c)
        if (!keep[c]) same[c] = -1;
    }

    std::vector<Result<void>> results(region_count);
    std::atomic<std::size_t> done{0};
    parallel_for(region_count, threads, [&](std::size_t c) {
      Chart& chart = charts[c];
      if (same[c] >= 0) {
        chart = std::move(previous[std::size_t(same[c])]);
      } else {
        results[c] = embed_chart(mesh, *across, region, vertex_regions, avoid, std::uint32_t(c), chart);
        if (results[c])
          detail::optimize_stretch(mesh, chart, options.stretch_passes, options.hierarchical,
                                   options.seed + std::uint32_t(c));
      }
      reporter.report("charts", float(++done) / float(std::max<std::size_t>(region_count, 1)));
    });
    for (const Result<void>& r : results)
      if (!r) return r.error();

    // Charts over the stretch bound are split in two for the next round.
    std::vector<std::uint32_t> over;
    if (round < options.max_split_rounds)
      for (std::uint32_t c = 0; c < region_count; ++c)
        if (charts[c].stretch > options.max_stretch && charts[c].triangles.size() >= 2 * kMinSplitTriangles)
          over.push_back(c);
    if (over.empty()) {
      set.charts = std::move(charts);
      set.triangle_chart = std::move(region);
      break;
    }
    clusters = region;
    cluster_ids = region_count;
    for (std::uint32_t c : over) {
      for (std::uint32_t t : charts[c].triangles)
        if (std::isnan(unsplit[t])) unsplit[t] = charts[c].stretch;
      split_in_two(*across, charts[c].triangles, region, cluster_ids++, clusters);
    }
    previous = std::move(charts);
    ++set.split_rounds;
  }
  for (Chart& chart : set.charts) {
    const double first = unsplit[chart.triangles.front()];
    chart.stretch_unsplit = std::isnan(first) ? chart.stretch : first;
    chart.split = !std::isnan(first);
  }
  // Clusters: the charts themselves, or the input clusters most of their triangles
  // come from, numbered densely in input order.
  set.chart_cluster = region_clusters(triangle_cluster, set.triangle_chart, std::uint32_t(set.charts.size()), options);
  if (options.several_charts_per_cluster) {
    std::vector<std::uint32_t> dense(cluster_count, kNone);
    for (std::uint32_t c : set.chart_cluster) dense[c] = 0;
    std::uint32_t next_id = 0;
    for (std::uint32_t& d : dense)
      if (d != kNone) d = next_id++;
    for (std::uint32_t& c : set.chart_cluster) c = dense[c];
  }
  reporter.report("chart layout", 0.0f);
  if (auto laid = detail::layout_textures(mesh, set, options.texture, threads); !laid) return laid.error();
  reporter.report("chart layout", 1.0f);
  set.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return set;
}

pb_geometry::ChartUvs to_chart_uvs(const Mesh& mesh, const ChartSet& charts) {
  pb_geometry::ChartUvs out;
  out.triangle_chart = charts.triangle_chart;
  out.chart_count = std::uint32_t(charts.charts.size());
  out.chart_cluster = charts.chart_cluster;
  out.corner_uvs.resize(mesh.indices.size());
  for (const Chart& chart : charts.charts) {
    for (std::uint32_t t : chart.triangles)
      for (int k = 0; k < 3; ++k) out.corner_uvs[3 * t + k] = chart.uv_of(mesh.indices[3 * t + k]);
    out.pinned.insert(out.pinned.end(), chart.corners.begin(), chart.corners.end());
  }
  std::sort(out.pinned.begin(), out.pinned.end());
  out.pinned.erase(std::unique(out.pinned.begin(), out.pinned.end()), out.pinned.end());
  return out;
}

pb_geometry::ChartUvProvider chart_uv_provider(std::shared_ptr<ChartSet> out, ChartOptions options, Reporter reporter) {
  return [out, options, reporter](const Mesh& mesh, std::span<const std::uint32_t> triangle_cluster,
                                  std::uint32_t cluster_count) -> Result<pb_geometry::ChartUvs> {
    auto charts = build_charts(mesh, triangle_cluster, cluster_count, options, reporter);
    if (!charts) return charts.error();
    pb_geometry::ChartUvs uvs = to_chart_uvs(mesh, *charts);
    if (out) *out = std::move(*charts);
    return uvs;
  };
}

}  // namespace ictinus::pb_texture
