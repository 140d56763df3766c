// Simplification: the whole mesh, decimated level by level as ONE indexed triangle
// mesh whose triangles carry their cluster id, with half-edge collapses (every
// coarse vertex is a fine vertex; a fine vertex's parent is the vertex it collapsed
// into).
//
// Sander & Mitchell 2005 §3 simplify each chart from one LOD to the next "also
// simplifying the boundary vertices to its neighbor", respecting boundary
// constraints and preventing texture flips [Cohen 98, Sander 01]. Decimating the
// whole mesh at once is what makes a boundary simplified once for both clusters:
// both see the same vertices and parents at every level (docs/architecture.md "Invariants").
//
// The representation follows meshoptimizer's simplifier (src/simplifier.cpp): flat
// index buffer, per-vertex lists of incident triangles in one flat pool, no
// half-edge structure. One level is a greedy sequence of half-edge collapses u -> v
// taken cheapest first from a heap keyed by vertex (one entry per vertex):
//   cost        Garland & Heckbert 1997 quadric error of the half-edge collapse
//               (v stays where it is: "subset placement", §4), quadrics
//               accumulated over all levels;
//   validity    the cluster rules (collapse_allowed), the link condition (Dey,
//               Edelsbrunner, Guha, Nekhayev 1999, "Topology preserving edge
//               contraction"; Hoppe et al. 1993) and the normal and UV flip tests;
//   staleness   a vertex's heap key is the cost of its cheapest collapse, or a
//               lower bound of it: after each collapse u -> v, v and the neighbours
//               whose key was costed for u or v are re-costed at once (their
//               neighbourhood is still in cache; found out on pop, each was a
//               second look, cold, all over the mesh), the others' keys only lowered
//               by their new edge to v; on pop the vertex is costed and validated
//               afresh (the per-cluster quotas are global state no entry can see)
//               and either collapses, goes back at its true cost, or leaves the
//               heap until its ring changes.
#include "stages.hpp"

#include <ictinus/core/mesh_ops.hpp>

#include <algorithm>
#include <array>
#include <bit>
#include <compare>
#include <cstring>
#include <functional>
#include <limits>
#include <numeric>
#include <string>

namespace ictinus::pb_geometry::detail {
namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

// Largest change of a face normal one collapse may cause. 90 degrees would only
// forbid flips; a tighter bound also keeps faces from folding over several levels.
constexpr float kMaxNormalChangeCos = 0.5f;  // 60 degrees
// A face after a collapse must also face the same way as the input surface at its
// corners (within 80 degrees of their area-weighted normals).
constexpr float kMinOriginalNormalCos = 0.17f;
// A collapse may not leave a UV triangle whose angle at the moved corner has a
// sine below this (about 0.006 degrees): float cannot tell it from a flipped one.
constexpr float kMinUvSine = 1e-4f;
// A mesh-border vertex where the border turns by more than this keeps the outline's shape.
constexpr float kBorderCornerCos = 0.7f;  // 45 degrees
// Weight of the planes that hold mesh borders in place (Garland & Heckbert 1997 §6.1).
constexpr double kBorderPlaneWeight = 10.0;
// Fans of more triangles than this are searched sorted.
constexpr std::size_t kLargeFan = 16;
// Progress is reported every this many collapses.
constexpr std::size_t kProgressStep = 4096;

// A symmetric 4x4 quadric, upper triangle: error(p) = p'Ap + 2b'p + c.
struct Quadric {
  std::array<double, 10> q{};  // a00 a01 a02 a11 a12 a22 b0 b1 b2 c

  static Quadric plane(const glm::dvec3& n, double d, double weight) {
    Quadric r;
    r.q = {n.x * n.x, n.x * n.y, n.x * n.z, n.y * n.y, n.y * n.z, n.z * n.z, n.x * d, n.y * d, n.z * d, d * d};
    for (double& v : r.q) v *= weight;
    return r;
  }
  Quadric& operator+=(const Quadric& o) {
    for (std::size_t i = 0; i < q.size(); ++i) q[i] += o.q[i];
    return *this;
  }
  double error(const vec3& pf) const {
    const glm::dvec3 p(pf);
    return q[0] * p.x * p.x + 2.0 * q[1] * p.x * p.y + 2.0 * q[2] * p.x * p.z + q[3] * p.y * p.y +
           2.0 * q[4] * p.y * p.z + q[5] * p.z * p.z + 2.0 * (q[6] * p.x + q[7] * p.y + q[8] * p.z) + q[9];
  }
};

// The clusters of a vertex's faces; more than two make it a corner, so three slots do.
struct ClusterSet {
  std::array<std::uint32_t, 3> ids{};
  std::array<int, 3> surviving{};  // faces of each cluster that outlive the collapse
  int size = 0;
  int add(std::uint32_t id) {
    for (int i = 0; i < size; ++i)
      if (ids[i] == id) return i;
    if (size == 3) return -1;
    ids[size] = id;
    return size++;
  }
};

// Per vertex, the live triangles around it, in one flat pool (meshoptimizer's
// "adjacency", made editable): a list that outgrows its slot moves to the pool's
// end with room to spare.
class FaceLists {
 public:
  void build(std::size_t vertices, const std::vector<std::uint32_t>& indices) {
    lists_.assign(vertices, List{});
    for (std::uint32_t i : indices) ++lists_[i].capacity;
    std::uint32_t offset = 0;
    for (List& l : lists_) {
      l.begin = offset;
      offset += l.capacity;
    }
    pool_.assign(offset, 0);
    for (std::size_t i = 0; i < indices.size(); ++i) {
      List& l = lists_[indices[i]];
      pool_[l.begin + l.size++] = static_cast<std::uint32_t>(i / 3);
    }
  }
  std::span<const std::uint32_t> of(std::uint32_t v) const {
    const List& l = lists_[v];
    return {pool_.data() + l.begin, l.size};
  }
  std::uint32_t count(std::uint32_t v) const { return lists_[v].size; }
  const void* list_of(std::uint32_t v) const { return &lists_[v]; }  // for prefetch_vertex
  // Keeps the order of the others (results must not depend on anything but the input).
  void remove(std::uint32_t v, std::uint32_t t) {
    List& l = lists_[v];
    std::uint32_t* list = pool_.data() + l.begin;
    std::uint32_t* end = list + l.size;
    std::uint32_t* it = std::find(list, end, t);
    if (it == end) return;
    std::copy(it + 1, end, it);
    --l.size;
  }
  void append(std::uint32_t v, std::span<const std::uint32_t> triangles) {
    List& l = lists_[v];
    const std::uint32_t needed = l.size + static_cast<std::uint32_t>(triangles.size());
    if (needed > l.capacity) {
      const std::uint32_t moved_to = static_cast<std::uint32_t>(pool_.size());
      l.capacity = 2 * needed;
      pool_.resize(pool_.size() + l.capacity);
      std::copy_n(pool_.begin() + l.begin, l.size, pool_.begin() + moved_to);
      l.begin = moved_to;
    }
    std::copy(triangles.begin(), triangles.end(), pool_.begin() + l.begin + l.size);
    l.size = needed;
  }
  void clear(std::uint32_t v) { lists_[v].size = 0; }

 private:
  // A list's place, length and room side by side: one cache line read per lookup.
  struct List {
    std::uint32_t begin = 0, size = 0, capacity = 0;
  };
  std::vector<List> lists_;
  std::vector<std::uint32_t> pool_;
};

// One triangle of a vertex u's fan, seen from u: (u, next, prev) counter-clockwise.
struct FanTriangle {
  std::uint32_t triangle, next, prev, cluster;
};

// What u's fan says about u: its clusters and how many of its edges lie on the
// mesh border or on a cluster boundary.
enum class VertexKind { Interior, ClusterBoundary, MeshBorder, Fixed };
struct Ring {
  std::vector<FanTriangle> fan;
  std::vector<std::uint32_t> neighbours;                                  // unique; sorted for a large fan
  std::vector<std::pair<std::uint32_t, std::uint32_t>> by_prev, by_next;  // (vertex, fan index), large fans only
  ClusterSet clusters;
  VertexKind kind = VertexKind::Fixed;
  int border_edges = 0, boundary_edges = 0;
  std::uint32_t border_next = kNone, border_prev = kNone;  // u -> border_next and border_prev -> u are border edges
  std::array<std::uint32_t, 2> boundary_to{};              // the first two cluster-boundary edges u -> w
};

// A candidate half-edge collapse u -> v: fl holds the directed edge u -> v and vl
// is its third vertex; fr holds v -> u and vr is its third vertex (OpenMesh's
// naming). Either face is kNone on the mesh border.
struct Edge {
  std::uint32_t v = kNone, fl = kNone, fr = kNone, vl = kNone, vr = kNone;
  std::uint32_t cl = kNone, cr = kNone;  // the clusters of fl and fr
};

// A heap entry: a lower bound of the cost of u's cheapest collapse.
struct Candidate {
  float error;
  std::uint32_t u;
};

// A collapse's (cost, vertex) as one integer that orders as the pair does: the bits
// of a float that is not negative order as the float (-0 made +0 first). One
// compare instead of a branch per field (the heap's compares were a tenth of the
// simplifier's mispredicted branches).
std::uint64_t cost_order(float cost, std::uint32_t v) {
  return std::uint64_t{std::bit_cast<std::uint32_t>(cost + 0.0f)} << 32 | v;
}
float cost_of(std::uint64_t order) { return std::bit_cast<float>(static_cast<std::uint32_t>(order >> 32)); }
std::uint32_t vertex_of(std::uint64_t order) { return static_cast<std::uint32_t>(order); }

// The vertices that may collapse, cheapest first (cost, then vertex id: a total
// order), each at most once: an indexed 4-ary heap, so a key changes in place
// (a heap that leaves the old entry behind was popped 3.8 times per collapse on
// refined_elephant, 2.1 of them stale). It pops what that heap popped.
class VertexHeap {
 public:
  void reset(std::size_t vertices) {
    slot_.assign(vertices, kNone);
    heap_.clear();
  }
  bool empty() const { return heap_.empty(); }
  // u's key: infinity when u is not in the heap.
  float key(std::uint32_t u) const {
    return slot_[u] == kNone ? std::numeric_limits<float>::infinity() : cost_of(heap_[slot_[u]]);
  }
  // Puts u in at `error` (not negative), or moves it there.
  void set(std::uint32_t u, float error) {
    const std::uint64_t e = cost_order(error, u);
    std::uint32_t i = slot_[u];
    if (i == kNone) {
      i = static_cast<std::uint32_t>(heap_.size());
      heap_.push_back(e);
      up(i);
    } else if (const std::uint64_t was = heap_[i]; e != was) {
      heap_[i] = e;
      if (e < was)
        up(i);
      else
        down(i);
    }
  }
  // Fills the empty heap with distinct vertices at once: Floyd's bottom-up
  // construction, O(n) where n sets take O(n log n). The pops are the same (the
  // order is total).
  void assign(std::span<const Candidate> candidates) {
    if (!heap_.empty()) {
      for (const Candidate& c : candidates) set(c.u, c.error);
      return;
    }
    for (const Candidate& c : candidates) {
      slot_[c.u] = static_cast<std::uint32_t>(heap_.size());
      heap_.push_back(cost_order(c.error, c.u));
    }
    if (heap_.size() > 1)
      for (std::uint32_t i = static_cast<std::uint32_t>((heap_.size() - 2) / kArity) + 1; i-- > 0;) down(i);
  }
  void erase(std::uint32_t u) {
    const std::uint32_t i = slot_[u];
    if (i == kNone) return;
    slot_[u] = kNone;
    const std::uint64_t last = heap_.back();
    heap_.pop_back();
    if (i == heap_.size()) return;
    const std::uint64_t was = heap_[i];
    place(i, last);
    if (last < was)
      up(i);
    else
      down(i);
  }
  Candidate pop() {
    const std::uint64_t e = heap_.front();
    erase(vertex_of(e));
    return {cost_of(e), vertex_of(e)};
  }
  std::uint32_t top() const { return vertex_of(heap_.front()); }
  // Whether (error, u) would pop before the top (true on an empty heap).
  bool before_top(float error, std::uint32_t u) const { return heap_.empty() || cost_order(error, u) < heap_.front(); }

 private:
  void place(std::uint32_t i, std::uint64_t e) {
    heap_[i] = e;
    slot_[vertex_of(e)] = i;
  }
  void up(std::uint32_t i) {
    const std::uint64_t e = heap_[i];
    while (i > 0) {
      const std::uint32_t parent = (i - 1) / kArity;
      if (!(e < heap_[parent])) break;
      place(i, heap_[parent]);
      i = parent;
    }
    place(i, e);
  }
  void down(std::uint32_t i) {
    const std::uint64_t e = heap_[i];
    const std::uint32_t n = static_cast<std::uint32_t>(heap_.size());
    for (;;) {
      const std::uint32_t first = kArity * i + 1;
      if (first >= n) break;
      std::uint32_t child = first;  // the cheapest child, chosen without a branch
      for (std::uint32_t j = first + 1; j < std::min(first + kArity, n); ++j)
        child = heap_[j] < heap_[child] ? j : child;
      if (!(heap_[child] < e)) break;
      place(i, heap_[child]);
      i = child;
    }
    place(i, e);
  }
  // Four children per node, side by side (32 bytes): half the levels of a
  // binary heap, each about one memory access.
  static constexpr std::uint32_t kArity = 4;
  std::vector<std::uint64_t> heap_;
  std::vector<std::uint32_t> slot_;  // per vertex: its index in heap_, or kNone
};

// Everything the simplifier keeps between levels.
struct DecimationState {
  const std::vector<vec3>* positions = nullptr;
  // 3 per triangle: each corner's UV in its triangle's cluster (one UV per
  // (cluster, vertex)); empty when there are none. A collapse u -> v gives u's
  // moved corners v's UV in their cluster. Dead triangles keep their last UVs.
  std::vector<vec2> corner_uvs;
  // 4 per triangle: its vertices and its cluster, in one cache line's quarter.
  // Dead triangles keep their last vertices.
  std::vector<std::uint32_t> indices;
  std::vector<std::uint8_t> alive;  // per triangle
  FaceLists faces;
  std::vector<Quadric> quadrics;              // per vertex, accumulated over levels
  std::vector<double> self_error;             // per vertex v: quadrics[v].error(position of v)
  std::vector<std::uint8_t> pinned;           // never collapses: a UV seam or a sharp turn of the mesh border
  std::vector<std::uint8_t> locked;           // pinned by the caller and left out of the cluster targets
  std::vector<std::uint8_t> corner;           // a chart corner (Simplifier::create's `pinned`)
  std::vector<vec3> original_normals;         // area-weighted normals of the input, per vertex
  std::vector<vec3> group_normal;             // sum of the live faces' cross products, per position group
  std::vector<std::uint32_t> position_group;  // vertices with bit-identical positions share a group
  std::uint32_t cluster_count = 0;
  std::vector<std::uint32_t> cluster_vertices;   // current vertex count per cluster
  std::vector<std::uint32_t> cluster_target;     // stop collapsing at this count
  std::vector<std::uint8_t> cluster_floored;     // could not reach a target: keeps its last LOD
  std::vector<std::uint32_t> collapsed_into;     // this level: u -> v of each collapse
  VertexHeap heap;                               // this pass's vertices that may collapse, by key
  std::vector<std::uint32_t> best;               // per vertex: the option its key was costed for
  std::vector<VertexKind> kind;                  // per vertex: its kind when last analysed, or Fixed: unknown
  std::vector<std::uint8_t> changed;             // per vertex: popped, or its ring changed, this level
  bool boundary_phase = false;                   // only boundary and border vertices may collapse
  std::vector<ScheduledCollapse> scheduled;      // by level (BuildOptions::scheduled_collapses)
  std::vector<std::uint32_t> scheduled_refused;  // the vertices of those not made
  // Scratch, reused so a collapse allocates nothing.
  Ring ring;
  std::vector<std::uint32_t> moved;
  std::vector<std::uint64_t> options;  // cost_order(cost, v) of each collapse u -> v
};

std::uint32_t cluster_of(const DecimationState& s, std::uint32_t t) { return s.indices[4 * t + 3]; }

// Which corner of triangle i (its three vertices) is w, and the corners after and
// before corner k counter-clockwise. Without a branch: which corner it is cannot be
// predicted.
int corner_of(const std::uint32_t* i, std::uint32_t w) { return int(i[1] == w) + 2 * int(i[2] == w); }
constexpr std::array<int, 3> kNext{1, 2, 0}, kPrev{2, 0, 1};

// The UV of triangle t's corner at vertex w (w must be one of t's vertices).
vec2 corner_uv(const DecimationState& s, std::uint32_t t, std::uint32_t w) {
  const std::uint32_t* i = &s.indices[4 * t];
  return s.corner_uvs[3 * t + corner_of(i, w)];
}

// v's UV in the cluster of u's face f after the collapse u -> v along e: v's
// corner in fl or fr, whichever is in f's cluster (u's clusters are those of fl and
// fr: collapse_allowed moves a boundary vertex only along its boundary).
vec2 target_uv(const DecimationState& s, const Edge& e, std::uint32_t cluster) {
  if (e.fl != kNone && e.cl == cluster) return corner_uv(s, e.fl, e.v);
  return corner_uv(s, e.fr != kNone ? e.fr : e.fl, e.v);
}

// Is w one of u's neighbours (r.neighbours: sorted when the fan is large)?
bool is_neighbour(const Ring& r, std::uint32_t w) {
  if (r.fan.size() > kLargeFan) return std::binary_search(r.neighbours.begin(), r.neighbours.end(), w);
  bool found = false;  // all of them, without an early exit (a branch that cannot be predicted)
  for (const std::uint32_t n : r.neighbours) found |= n == w;
  return found;
}

// u's fan, neighbours, clusters and kind.
// Shared boundaries (docs/architecture.md "Invariants": no cracks), by kind:
//   Interior         inside one cluster, off the mesh border: anywhere;
//   ClusterBoundary  on the boundary of exactly two clusters: only along it;
//   MeshBorder       on the mesh border inside one cluster: only along the border;
//   Fixed            anything else ("corners"), pinned vertices: never.
// A vertex known Interior (s.kind: from the setup or any analysis since) still is
// (see interior_cheapest; scheduled_collapse forgets the kinds it may change): its
// fan is closed and in one cluster, so its neighbours are the faces' next vertices
// and the search for the faces across its edges is skipped.
void analyse_vertex(const DecimationState& s, std::uint32_t u, Ring& r) {
  r.fan.clear();
  r.neighbours.clear();
  r.clusters = ClusterSet{};
  r.border_edges = r.boundary_edges = 0;
  r.border_next = r.border_prev = kNone;
  r.kind = VertexKind::Fixed;
  bool too_many_clusters = false;
  for (std::uint32_t t : s.faces.of(u)) {
    const std::uint32_t* i = &s.indices[4 * t];
    const int k = corner_of(i, u);
    const FanTriangle f{t, i[kNext[k]], i[kPrev[k]], i[3]};
    r.fan.push_back(f);
    too_many_clusters |= r.clusters.add(f.cluster) < 0;
  }
  if (s.kind[u] == VertexKind::Interior) {
    for (const FanTriangle& f : r.fan) r.neighbours.push_back(f.next);
    if (r.fan.size() > kLargeFan) std::sort(r.neighbours.begin(), r.neighbours.end());
    r.kind = VertexKind::Interior;
    return;
  }
  // Typical fans have about six triangles: linear scans. Large ones (a cone's
  // apex) are sorted first so a vertex costs O(k log k), not O(k^2).
  const bool large = r.fan.size() > kLargeFan;
  if (large) {
    r.by_prev.clear();
    r.by_next.clear();
    for (std::size_t j = 0; j < r.fan.size(); ++j) {
      r.by_prev.emplace_back(r.fan[j].prev, std::uint32_t(j));
      r.by_next.emplace_back(r.fan[j].next, std::uint32_t(j));
    }
    std::sort(r.by_prev.begin(), r.by_prev.end());
    std::sort(r.by_next.begin(), r.by_next.end());
  }
  auto find_in = [&](const std::vector<std::pair<std::uint32_t, std::uint32_t>>& sorted, std::uint32_t w,
                     bool by_prev) -> const FanTriangle* {
    if (large) {
      auto it = std::lower_bound(sorted.begin(), sorted.end(), std::make_pair(w, 0u));
      return it != sorted.end() && it->first == w ? &r.fan[it->second] : nullptr;
    }
    // At most one matches (a manifold fan): the whole fan is read, without an
    // early exit whose branch cannot be predicted.
    const FanTriangle* found = nullptr;
    for (const FanTriangle& g : r.fan) found = (by_prev ? g.prev : g.next) == w ? &g : found;
    return found;
  };
  // Each outgoing edge u -> w once: the face that holds it (next == w) and the one
  // across it (prev == w); a missing one is the mesh border. The neighbours are
  // the nexts, plus the prevs with no face across (one on the border).
  for (const FanTriangle& f : r.fan) {
    r.neighbours.push_back(f.next);
    const FanTriangle* across = find_in(r.by_prev, f.next, true);
    if (!across) {
      ++r.border_edges;
      r.border_next = f.next;
    } else if (f.cluster != across->cluster) {
      if (r.boundary_edges < 2) r.boundary_to[r.boundary_edges] = f.next;
      ++r.boundary_edges;
    }
  }
  for (const FanTriangle& f : r.fan) {
    if (!find_in(r.by_next, f.prev, false)) {
      ++r.border_edges;
      r.border_prev = f.prev;
      r.neighbours.push_back(f.prev);
    }
  }
  if (large) std::sort(r.neighbours.begin(), r.neighbours.end());
  if (too_many_clusters || s.pinned[u] || r.fan.empty()) return;
  const int n = r.clusters.size;
  if (n == 1 && r.border_edges == 0 && r.boundary_edges == 0)
    r.kind = VertexKind::Interior;
  else if (n == 2 && r.border_edges == 0 && r.boundary_edges == 2)
    r.kind = VertexKind::ClusterBoundary;
  else if (n == 1 && r.border_edges == 2 && r.boundary_edges == 0)
    r.kind = VertexKind::MeshBorder;
}

// The cost of a collapse into v of a vertex whose quadric is q: the error of v's
// position under the sum of both quadrics (Garland & Heckbert 1997 §4, subset
// placement; self_error is v's own part).
float collapse_cost(const DecimationState& s, const Quadric& q, std::uint32_t v) {
  return static_cast<float>(std::max(q.error((*s.positions)[v]) + s.self_error[v], 0.0));
}

// Are all of u's clusters still above their vertex targets? (Each loses one vertex.)
bool above_targets(const DecimationState& s, const Ring& r) {
  for (int i = 0; i < r.clusters.size; ++i)
    if (s.cluster_vertices[r.clusters.ids[i]] <= s.cluster_target[r.clusters.ids[i]]) return false;
  return true;
}

// The faces on edge u -> v, from u's fan.
Edge edge_to(const Ring& r, std::uint32_t v) {
  Edge e;
  e.v = v;
  for (const FanTriangle& f : r.fan) {
    if (f.next == v) e.fl = f.triangle, e.vl = f.prev, e.cl = f.cluster;
    if (f.prev == v) e.fr = f.triangle, e.vr = f.next, e.cr = f.cluster;
  }
  return e;
}

// Does w have a face of `cluster` other than `skip_a` and `skip_b`?
bool has_face_in(const DecimationState& s, std::uint32_t w, std::uint32_t cluster, std::uint32_t skip_a,
                 std::uint32_t skip_b) {
  for (std::uint32_t t : s.faces.of(w))
    if (t != skip_a && t != skip_b && cluster_of(s, t) == cluster) return true;
  return false;
}

// Does a triangle of u's fan other than `skip` hold w and lie in `cluster`? Such a
// triangle is one of w's faces, so this answers has_face_in from the fan at hand
// in the usual case, without reading w's faces.
bool fan_has_face_in(const Ring& r, std::uint32_t w, std::uint32_t cluster, std::uint32_t skip) {
  bool found = false;  // as in is_neighbour
  for (const FanTriangle& f : r.fan)
    found |= (f.triangle != skip) & ((f.next == w) | (f.prev == w)) & (f.cluster == cluster);
  return found;
}

// How many triangles of u's fan hold w: faces_on_edge(w, u), from the fan.
int fan_faces_on_edge(const Ring& r, std::uint32_t w) {
  int n = 0;
  for (const FanTriangle& f : r.fan) n += f.next == w || f.prev == w;
  return n;
}

// How many live triangles hold both a and b (1: a border edge).
int faces_on_edge(const DecimationState& s, std::uint32_t a, std::uint32_t b) {
  int n = 0;
  for (std::uint32_t t : s.faces.of(a)) {
    const std::uint32_t* i = &s.indices[4 * t];
    n += i[0] == b || i[1] == b || i[2] == b;
  }
  return n;
}

// Does the collapse u -> v keep the mesh a 2-manifold of the same topology? The
// link condition (Dey et al. 1999, Theorem 2; for triangle meshes Hoppe et al.
// 1993 "legal move"): the vertices adjacent to both u and v are exactly the
// opposite vertices vl, vr of the faces on uv (just one on a border edge). Plus
// the degenerate cases OpenMesh's is_collapse_ok and is_collapse_legal refuse:
// vl == vr, a face whose other two edges are both border edges (it would leave a
// dangling vertex), a tetrahedron, and a vertex with a single face.
bool topology_ok(const DecimationState& s, std::uint32_t u, const Ring& r, const Edge& e) {
  if (r.fan.size() < 2) return false;
  if (e.vl != kNone && e.vl == e.vr) return false;
  // u's side from the fan first: inside the mesh it is 2 (always, around an
  // Interior u) and v's side is not read.
  if (r.kind != VertexKind::Interior) {
    if (e.fl != kNone && fan_faces_on_edge(r, e.vl) == 1 && faces_on_edge(s, e.vl, e.v) == 1) return false;
    if (e.fr != kNone && fan_faces_on_edge(r, e.vr) == 1 && faces_on_edge(s, e.vr, e.v) == 1) return false;
  }
  // A neighbour of v that must not be one of u. Without branches, and all of v's
  // faces read (it rarely fails): which vertex is vl or vr cannot be predicted.
  auto shared = [&](std::uint32_t w) {
    return (w != u) & !((w == e.vl) & (e.fl != kNone)) & !((w == e.vr) & (e.fr != kNone)) & is_neighbour(r, w);
  };
  // Each of v's neighbours: an Interior v's fan is closed (see analyse_vertex), so
  // the faces' next vertices are all of them.
  const bool closed = s.kind[e.v] == VertexKind::Interior;
  bool linked = false;
  for (const std::uint32_t t : s.faces.of(e.v)) {
    const std::uint32_t* i = &s.indices[4 * t];
    const int k = corner_of(i, e.v);
    linked |= shared(i[kNext[k]]) | (!closed && shared(i[kPrev[k]]));
  }
  if (linked) return false;
  if (e.fl != kNone && e.fr != kNone && s.faces.count(e.vl) == 3 && s.faces.count(e.vr) == 3 &&
      faces_on_edge(s, e.vl, e.vr) > 0)
    return false;
  return true;
}

// Does the collapse u -> v along e keep every vertex in its clusters? v inherits
// u's surviving faces, and must end up with a face of each of u's clusters (so u's
// parent is in each of u's clusters at the next level, where the coarse buffer
// indexes it); vl and vr lose fl and fr, and must each keep a face of that face's
// cluster.
bool keeps_clusters(const DecimationState& s, const Ring& r, const Edge& e) {
  std::array<int, 3> surviving{};
  for (const FanTriangle& f : r.fan)
    if (f.triangle != e.fl && f.triangle != e.fr)
      for (int i = 0; i < r.clusters.size; ++i) surviving[i] += r.clusters.ids[i] == f.cluster;
  for (int i = 0; i < r.clusters.size; ++i)
    if (surviving[i] == 0 && !has_face_in(s, e.v, r.clusters.ids[i], e.fl, e.fr)) return false;
  if (e.fl != kNone && !fan_has_face_in(r, e.vl, e.cl, e.fl) && !has_face_in(s, e.vl, e.cl, e.fl, e.fl)) return false;
  if (e.fr != kNone && !fan_has_face_in(r, e.vr, e.cr, e.fr) && !has_face_in(s, e.vr, e.cr, e.fr, e.fr)) return false;
  return true;
}

// May u (analysed in r) collapse into e.v now? By u's kind (analyse_vertex): a
// cluster-boundary vertex only along its boundary (fl and fr in different
// clusters), a mesh-border vertex only along the border. No vertex may leave a
// cluster: v must have a face of each of u's clusters after the collapse (so u's
// parent is in each of u's clusters at the next level, where the coarse buffer
// indexes it), and vl, vr must keep a face of fl's and fr's cluster. Then each
// cluster of u loses exactly one vertex, and all of them must still be above their
// vertex target. No face may turn by more than 60 degrees, away from the input
// surface or away from the current one (the level's area-weighted vertex normals,
// which the buffers get), and no face's UV triangle may change orientation.
bool collapse_allowed(const DecimationState& s, std::uint32_t u, const Ring& r, const Edge& e) {
  const bool edge_on_border = e.fl == kNone || e.fr == kNone;
  switch (r.kind) {
    case VertexKind::Interior:
      if (s.boundary_phase) return false;  // free, but not while boundaries go first
      break;
    case VertexKind::ClusterBoundary:
      if (edge_on_border || e.cl == e.cr) return false;
      break;
    case VertexKind::MeshBorder:
      if (!edge_on_border) return false;
      break;
    case VertexKind::Fixed:
      return false;
  }
  if (!above_targets(s, r)) return false;
  // An Interior u always keeps its clusters: one cluster, a closed fan (at least
  // three faces, so one survives), and vl, vr each in a second face of it.
  if ((r.kind != VertexKind::Interior && !keeps_clusters(s, r, e)) || !topology_ok(s, u, r, e)) return false;

  const std::vector<vec3>& p = *s.positions;
  const vec3 p0 = p[u], p1 = p[e.v];
  const std::vector<vec3>& n0 = s.original_normals;
  for (const FanTriangle& f : r.fan) {
    if (f.triangle == e.fl || f.triangle == e.fr) continue;
    const std::uint32_t a = f.next, b = f.prev;
    const vec3 before = glm::cross(p[a] - p0, p[b] - p0);
    const vec3 after = glm::cross(p[a] - p1, p[b] - p1);
    const float lengths = glm::length(before) * glm::length(after);
    if (!(lengths > 0.0f) || glm::dot(before, after) < kMaxNormalChangeCos * lengths) return false;
    // Against the input surface too, so small turns cannot add up to a fold over levels.
    const vec3 n = after / glm::length(after);
    if (glm::dot(n, n0[e.v]) < kMinOriginalNormalCos || glm::dot(n, n0[a]) < kMinOriginalNormalCos ||
        glm::dot(n, n0[b]) < kMinOriginalNormalCos)
      return false;
    // And against the surface as it is now (the normals this level's buffers get):
    // a face must not end up facing away from any of its corners.
    const std::vector<vec3>& nc = s.group_normal;
    const std::vector<std::uint32_t>& g = s.position_group;
    if (!(glm::dot(after, nc[g[e.v]]) > 0.0f) || !(glm::dot(after, nc[g[a]]) > 0.0f) ||
        !(glm::dot(after, nc[g[b]]) > 0.0f))
      return false;
    if (!s.corner_uvs.empty()) {
      // In f's own chart (its cluster's UVs): u's corner moves to v's UV there.
      const vec2 ua = corner_uv(s, f.triangle, a), ub = corner_uv(s, f.triangle, b);
      auto signed_area = [&](vec2 o) {
        const vec2 e1 = ua - o, e2 = ub - o;
        return e1.x * e2.y - e1.y * e2.x;
      };
      const vec2 moved_to = target_uv(s, e, f.cluster);
      const float uv_before = signed_area(corner_uv(s, f.triangle, u));
      const float uv_after = signed_area(moved_to);
      if (uv_before != 0.0f && !(uv_before * uv_after > 0.0f)) return false;
      // Nor nearly flat: three chart-boundary vertices of one straight side are
      // collinear, and float rounding can give their triangle either sign.
      if (uv_before != 0.0f &&
          !(std::abs(uv_after) > kMinUvSine * glm::length(ua - moved_to) * glm::length(ub - moved_to)))
        return false;
    }
  }
  return true;
}

// The edges u may collapse along by its kind, each with its cost, the cheapest first
// (in s.options; u analysed in s.ring; collapse_cost). Only the direction rules
// are applied here: the rest of collapse_allowed is left to the moment the heap
// offers the collapse, since most entries are superseded before that.
//
// The options are left unsorted but for the cheapest, which is moved to the front:
// most callers need only that one, and the heap's pop usually takes it; it sorts
// the rest (sort_options) only when the cheapest is not allowed.
bool collapse_options(DecimationState& s, std::uint32_t u, bool check_targets = true) {
  Ring& r = s.ring;
  analyse_vertex(s, u, r);
  s.kind[u] = r.kind;
  s.options.clear();
  if (r.kind == VertexKind::Fixed || (s.boundary_phase && r.kind == VertexKind::Interior)) return false;
  if (check_targets && !above_targets(s, r)) return false;
  const Quadric q = s.quadrics[u];  // a local copy: the options' stores cannot alias it
  auto add = [&](std::uint32_t v) { s.options.push_back(cost_order(collapse_cost(s, q, v), v)); };
  if (r.kind == VertexKind::MeshBorder) {
    add(r.border_next);
    add(r.border_prev);
  } else if (r.kind == VertexKind::ClusterBoundary) {
    add(r.boundary_to[0]);
    add(r.boundary_to[1]);
  } else {
    for (std::uint32_t v : r.neighbours) add(v);
  }
  if (s.options.empty()) return false;
  std::iter_swap(s.options.begin(), std::min_element(s.options.begin(), s.options.end()));
  return true;
}

// The cheapest of u's options (cost_order), from u's faces alone, for a vertex last
// analysed Interior: collapses around a vertex never give it a second cluster or a
// border edge (the link condition keeps its fan closed), so it still is; its options
// are its neighbours, the faces' next vertices. The same (cost, vertex) minimum as
// collapse_options'.
std::uint64_t interior_cheapest_order(const DecimationState& s, std::uint32_t u) {
  const Quadric q = s.quadrics[u];
  std::uint64_t cheapest = std::numeric_limits<std::uint64_t>::max();
  for (const std::uint32_t t : s.faces.of(u)) {
    const std::uint32_t* i = &s.indices[4 * t];
    const std::uint32_t next = i[kNext[corner_of(i, u)]];
    cheapest = std::min(cheapest, cost_order(collapse_cost(s, q, next), next));
  }
  return cheapest;
}

// collapse_options' cheapest option of u (error, to), for a vertex last analysed
// Interior, with its rules: not in the boundary phase, its cluster above its quota.
bool interior_cheapest(const DecimationState& s, std::uint32_t u, float& error, std::uint32_t& to) {
  const std::span<const std::uint32_t> faces = s.faces.of(u);
  if (s.boundary_phase || faces.empty()) return false;
  const std::uint32_t cluster = cluster_of(s, faces.front());
  if (s.cluster_vertices[cluster] <= s.cluster_target[cluster]) return false;
  const std::uint64_t cheapest = interior_cheapest_order(s, u);
  error = cost_of(cheapest);
  to = vertex_of(cheapest);
  return true;
}

// The options after the cheapest in cost order (cost, then vertex id: a total order,
// since the neighbours are unique).
void sort_options(DecimationState& s) { std::sort(s.options.begin() + 1, s.options.end()); }

// collapse_options' cheapest option (error, to), from u's faces alone when u was
// last analysed Interior.
bool cheapest_option(DecimationState& s, std::uint32_t u, float& error, std::uint32_t& to) {
  if (s.kind[u] == VertexKind::Interior) return interior_cheapest(s, u, error, to);
  if (!collapse_options(s, u)) return false;
  error = cost_of(s.options.front());
  to = vertex_of(s.options.front());
  return true;
}

// After u's ring changed: a new entry if u may now collapse more cheaply than its
// entry says (a costlier or impossible collapse is found out when it pops).
void requeue(DecimationState& s, std::uint32_t u) {
  float error = 0.0f;
  std::uint32_t to = kNone;
  if (cheapest_option(s, u, error, to) && error < s.heap.key(u)) {
    s.heap.set(u, error);
    s.best[u] = to;
  }
}

// Adds (sign 1) or removes (-1) triangle t's area-weighted normal at its corners.
void update_group_normals(DecimationState& s, std::uint32_t t, float sign) {
  const std::vector<vec3>& p = *s.positions;
  const std::uint32_t* i = &s.indices[4 * t];
  const vec3 n = sign * glm::cross(p[i[1]] - p[i[0]], p[i[2]] - p[i[0]]);
  for (int k = 0; k < 3; ++k) s.group_normal[s.position_group[i[k]]] += n;
}

// Applies u -> v (u analysed in r): fl and fr die, u's other faces move to v.
void collapse(DecimationState& s, std::uint32_t u, const Ring& r, const Edge& e) {
  for (int i = 0; i < r.clusters.size; ++i) --s.cluster_vertices[r.clusters.ids[i]];
  for (const auto& [t, third] : {std::pair{e.fl, e.vl}, std::pair{e.fr, e.vr}}) {
    if (t == kNone) continue;
    s.alive[t] = 0;
    update_group_normals(s, t, -1.0f);
    s.faces.remove(e.v, t);
    s.faces.remove(third, t);
  }
  s.moved.clear();
  for (const FanTriangle& f : r.fan) {
    if (f.triangle == e.fl || f.triangle == e.fr) continue;
    std::uint32_t* i = &s.indices[4 * f.triangle];
    update_group_normals(s, f.triangle, -1.0f);
    const bool uvs = !s.corner_uvs.empty();
    const vec2 uv = uvs ? target_uv(s, e, f.cluster) : vec2(0.0f);
    const int k = corner_of(i, u);
    i[k] = e.v;
    if (uvs) s.corner_uvs[3 * f.triangle + k] = uv;
    update_group_normals(s, f.triangle, 1.0f);
    s.moved.push_back(f.triangle);
  }
  s.faces.clear(u);
  s.faces.append(e.v, s.moved);
  s.quadrics[e.v] += s.quadrics[u];
  s.self_error[e.v] = s.quadrics[e.v].error((*s.positions)[e.v]);
  s.collapsed_into[u] = e.v;
}

// A scheduled collapse u -> v (BuildOptions::scheduled_collapses): u is locked, so
// no rule of its kind applies, and the other side of a seam makes the same collapse
// blind to this side's geometry, so neither the cost nor the normal and UV tests
// may stop it. What may: an edge u-v that is not there, a change of topology (the
// link condition), a cluster left without u's parent, or a chart corner: moved, it
// would bend its chart's straight outline (its texture would no longer meet its
// neighbour's). A vertex with one face (an ear on the cell border, whose other two
// edges are the seam) is let go with its face when the face's third edge has a
// face across it, a chart corner too (the ear's tip is one): the outline then
// takes the face's third edge, which its chart's texture covers.
bool scheduled_collapse(DecimationState& s, std::uint32_t u, std::uint32_t v) {
  if (u == v || s.faces.count(u) == 0 || s.faces.count(v) == 0) return false;
  Ring& r = s.ring;
  analyse_vertex(s, u, r);
  const Edge e = edge_to(r, v);
  if (e.fl == kNone && e.fr == kNone) return false;
  if (s.corner[u] && r.fan.size() != 1) return false;
  if (!keeps_clusters(s, r, e)) return false;
  // With UVs, each of u's moved corners takes v's UV in its cluster: fl's or fr's
  // (target_uv), so u's faces must be of those clusters.
  if (!s.corner_uvs.empty())
    for (const FanTriangle& f : r.fan)
      if (f.cluster != e.cl && f.cluster != e.cr) return false;
  if (r.fan.size() == 1) {
    const std::uint32_t third = e.fl != kNone ? e.vl : e.vr;
    if (faces_on_edge(s, third, v) != 2) return false;
  } else if (!topology_ok(s, u, r, e)) {
    return false;
  }
  collapse(s, u, r, e);
  // v took u's faces, whatever their clusters and border edges, and u's neighbours'
  // fans changed: what they are is learnt afresh (see analyse_vertex).
  s.kind[v] = VertexKind::Fixed;
  for (const std::uint32_t w : r.neighbours) s.kind[w] = VertexKind::Fixed;
  return true;
}

// Starts loading what a look at u reads first, its face list and its quadric, so
// that the loads overlap the work at hand: on a mesh far larger than the caches
// each is a miss (bunny_x16: about 3% of the simplifier's time).
void prefetch_vertex(const DecimationState& s, std::uint32_t u) {
#if defined(__GNUC__)
  const char* q = reinterpret_cast<const char*>(&s.quadrics[u]);
  __builtin_prefetch(s.faces.list_of(u));
  __builtin_prefetch(q);
  __builtin_prefetch(q + sizeof(Quadric) - 1);
#else
  (void)s, (void)u;
#endif
}

// Greedy half-edge collapses, cheapest first, until no vertex may collapse.
// Returns the number of collapses. `fresh` vertices are costed here; `ready`
// entries were costed before (lower bounds). Heap keys are lazy (see the top of
// the file): on pop, u's edges are costed again and checked in cost order, and the
// first allowed one is applied if it is still the cheapest thing in the heap, else
// queued at its true cost (at the cheapest option's cost before any rule is
// checked, when that is already costlier than the heap's top).
std::size_t decimate(DecimationState& s, std::span<const std::uint32_t> fresh, std::vector<Candidate> ready,
                     const std::function<void(std::size_t)>& progress) {
  VertexHeap& heap = s.heap;
  heap.assign(ready);
  for (std::uint32_t u : fresh) requeue(s, u);
  std::size_t collapses = 0;
  std::vector<std::uint32_t> touched;
  while (!heap.empty()) {
    const Candidate c = heap.pop();
    if (!heap.empty()) prefetch_vertex(s, heap.top());  // most likely the next pop
    s.changed[c.u] = 1;
    // u may no longer collapse at all: a cluster of its first face at its quota (a
    // quarter of the pops, late in a pass) is seen before u's fan is read.
    if (const std::uint32_t cluster = cluster_of(s, s.faces.of(c.u).front());
        s.cluster_vertices[cluster] <= s.cluster_target[cluster] || !collapse_options(s, c.u))
      continue;
    // Costlier than its entry said already before any rule is checked: later, at
    // the cheapest option's cost (still a lower bound of the allowed one's).
    if (const float cheapest = cost_of(s.options.front()); !heap.before_top(cheapest, c.u)) {
      heap.set(c.u, cheapest);
      s.best[c.u] = vertex_of(s.options.front());
      continue;
    }
    const Ring& r = s.ring;
    bool found = false;
    Edge e;
    float error = 0.0f;
    for (std::size_t i = 0; i < s.options.size(); ++i) {
      if (i == 1) sort_options(s);
      const float option_error = cost_of(s.options[i]);
      const std::uint32_t v = vertex_of(s.options[i]);
      e = edge_to(r, v);
      if (collapse_allowed(s, c.u, r, e)) {
        found = true;
        error = option_error;
        break;
      }
    }
    if (!found) continue;  // until u's ring changes
    if (!heap.before_top(error, c.u)) {
      heap.set(c.u, error);  // costlier than its entry said: later
      s.best[c.u] = e.v;
      continue;
    }
    // Every vertex whose faces change: u's neighbours (v, vl, vr among them).
    touched.assign(r.neighbours.begin(), r.neighbours.end());
    for (std::uint32_t w : touched) {
      s.changed[w] = 1;
      prefetch_vertex(s, w);  // re-costed below
    }
    collapse(s, c.u, r, e);
    if (++collapses % kProgressStep == 0) progress(collapses);
    // Costs only grow (quadrics are sums of squares, and only v's grew). Re-costed
    // exactly now, while the neighbourhood is in cache, rather than found out
    // costlier when they pop: v and each neighbour whose key was costed for u
    // (gone) or for v (its error grew). Any other neighbour's key stays what it
    // was, or is lowered by the new edge w -> v. A key still too low (a vertex
    // further out whose key was costed for v) is found out when it pops.
    const std::uint32_t u = c.u, v = e.v;
    for (std::uint32_t w : touched) {
      if (w == v || s.best[w] == u || s.best[w] == v) {
        float w_error = 0.0f;
        std::uint32_t to = kNone;
        if (cheapest_option(s, w, w_error, to)) {
          heap.set(w, w_error);
          s.best[w] = to;
        } else {
          heap.erase(w);
        }
      } else if (!s.pinned[w]) {
        const float key = collapse_cost(s, s.quadrics[w], v);
        if (key < heap.key(w)) {
          heap.set(w, key);
          s.best[w] = v;
        }
      }
    }
  }
  return collapses;
}

// The bits of a position: vertices at the same place are bitwise equal.
using PositionBits = std::array<std::uint32_t, 3>;
PositionBits position_bits(const vec3& p) {
  return {std::bit_cast<std::uint32_t>(p.x), std::bit_cast<std::uint32_t>(p.y), std::bit_cast<std::uint32_t>(p.z)};
}

// The simplifier's fans and link condition assume an oriented 2-manifold (with
// border): every edge in at most two triangles, used once each way, the triangles
// around each vertex one fan. Anything else is refused here with the first
// offending vertices.
Result<void> check_manifold(const Mesh& mesh, const FaceLists& faces) {
  const std::size_t triangles = mesh.triangle_count();
  for (std::size_t t = 0; t < triangles; ++t) {
    const std::uint32_t* i = &mesh.indices[3 * t];
    if (i[0] == i[1] || i[1] == i[2] || i[2] == i[0])
      return make_error("mesh", "triangle " + std::to_string(t) + " repeats vertex " +
                                    std::to_string(i[0] == i[1] || i[0] == i[2] ? i[0] : i[1]));
  }
  // Each triangle (v, a, b) links a -> b at v: it uses the edges v -> a and b -> v.
  // An edge is in at most two triangles, once each way, exactly when at every
  // vertex no two links start at the same vertex and no two end at the same one
  // (three uses of an edge put two the same way). That per-vertex test, on the
  // links the fan walk below reads anyway, replaces a global sort of all edge
  // uses; only a mesh that fails it pays for analyze_topology, whose counts and
  // first edges make the message. Typical fans (about six links) are scanned; large
  // ones (a cone's apex) sorted, so a vertex costs O(k log k), not O(k^2).
  const std::size_t vertices = mesh.vertex_count();
  bool bad_edges = false;
  std::size_t bad = 0;
  std::uint32_t first_bad = 0;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> links;
  std::vector<std::uint32_t> ends;
  for (std::uint32_t v = 0; v < vertices && !bad_edges; ++v) {
    links.clear();
    for (const std::uint32_t t : faces.of(v)) {
      const std::uint32_t* i = &mesh.indices[3 * t];
      const int k = corner_of(i, v);
      links.emplace_back(i[kNext[k]], i[kPrev[k]]);
    }
    const std::size_t fan = links.size();
    if (fan == 0) continue;
    const bool large = fan > kLargeFan;
    if (large) {
      std::sort(links.begin(), links.end());
      ends.clear();
      for (const auto& link : links) ends.push_back(link.second);
      std::sort(ends.begin(), ends.end());
      for (std::size_t j = 1; j < fan; ++j) bad_edges |= links[j].first == links[j - 1].first;
      bad_edges |= std::adjacent_find(ends.begin(), ends.end()) != ends.end();
    } else {
      for (std::size_t j = 0; j < fan; ++j)
        for (std::size_t k = j + 1; k < fan; ++k)
          bad_edges |= links[j].first == links[k].first || links[j].second == links[k].second;
    }
    if (bad_edges) break;
    auto next_of = [&](std::uint32_t a) -> const std::pair<std::uint32_t, std::uint32_t>* {
      if (large) {
        auto it = std::lower_bound(links.begin(), links.end(), std::make_pair(a, 0u));
        return it != links.end() && it->first == a ? &*it : nullptr;
      }
      const std::pair<std::uint32_t, std::uint32_t>* found = nullptr;  // unique: as in analyse_vertex
      for (const auto& link : links) found = link.first == a ? &link : found;
      return found;
    };
    auto is_end = [&](std::uint32_t a) {
      if (large) return std::binary_search(ends.begin(), ends.end(), a);
      return std::any_of(links.begin(), links.end(), [&](const auto& link) { return link.second == a; });
    };
    // Start where no link ends (a chain's head), else anywhere (a cycle).
    std::uint32_t head = links.front().first;
    for (const auto& link : links)
      if (!is_end(link.first)) {
        head = link.first;
        break;
      }
    std::size_t walked = 0;
    for (const auto* link = next_of(head); link && walked <= fan; link = next_of(link->second)) {
      ++walked;
      if (link->second == head) break;
    }
    if (walked != fan && bad++ == 0) first_bad = v;
  }
  if (bad_edges) {
    const MeshTopology topology = analyze_topology(mesh);
    auto edge_name = [](const std::array<std::uint32_t, 2>& e) {
      return std::to_string(e[0]) + "-" + std::to_string(e[1]);
    };
    if (topology.non_manifold_edges)
      return make_error("mesh", std::to_string(topology.non_manifold_edges) +
                                    " non-manifold edges (first at vertices " +
                                    edge_name(topology.first_non_manifold_edge) + ")");
    return make_error("mesh", std::to_string(topology.inconsistent_edges) +
                                  " edges with inconsistently oriented triangles (first at vertices " +
                                  edge_name(topology.first_inconsistent_edge) + ")");
  }
  if (bad)
    return make_error("mesh", std::to_string(bad) + " non-manifold vertices (first: vertex " +
                                  std::to_string(first_bad) + ", whose triangles form more than one fan)");
  return {};
}

}  // namespace

struct Simplifier::Impl {
  DecimationState state;
  const Mesh* input = nullptr;
};

Simplifier::Simplifier(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Simplifier::~Simplifier() = default;

Result<std::unique_ptr<Simplifier>> Simplifier::create(const Mesh& mesh, const Clustering& clustering,
                                                       std::vector<vec2> corner_uvs,
                                                       std::span<const std::uint32_t> pinned,
                                                       std::span<const std::uint32_t> locked,
                                                       std::span<const ScheduledCollapse> scheduled) {
  auto impl = std::make_unique<Impl>();
  DecimationState& s = impl->state;
  s.faces.build(mesh.vertex_count(), mesh.indices);
  if (auto ok = check_manifold(mesh, s.faces); !ok) return ok.error();
  impl->input = &mesh;
  s.positions = &mesh.positions;
  const std::size_t vertices = mesh.vertex_count(), triangles = mesh.triangle_count();
  s.corner_uvs = std::move(corner_uvs);
  if (s.corner_uvs.empty() && !mesh.uvs.empty()) {
    s.corner_uvs.resize(3 * triangles);
    for (std::size_t i = 0; i < 3 * triangles; ++i) s.corner_uvs[i] = mesh.uvs[mesh.indices[i]];
  }
  s.indices.resize(4 * triangles);
  for (std::size_t t = 0; t < triangles; ++t) {
    std::copy_n(&mesh.indices[3 * t], 3, &s.indices[4 * t]);
    s.indices[4 * t + 3] = clustering.triangle_cluster[t];
  }
  s.alive.assign(triangles, 1);
  s.cluster_count = clustering.cluster_count;
  s.cluster_vertices.assign(s.cluster_count, 0);
  s.cluster_target.assign(s.cluster_count, 0);
  s.cluster_floored.assign(s.cluster_count, 0);
  s.collapsed_into.resize(vertices);
  std::iota(s.collapsed_into.begin(), s.collapsed_into.end(), 0u);
  s.heap.reset(vertices);
  s.best.assign(vertices, kNone);
  s.kind.assign(vertices, VertexKind::Fixed);

  // Vertices at one position (UV seams): one normal for all, and none may collapse,
  // because the two sides of a seam are separate borders that would otherwise be
  // simplified differently and open a crack.
  // Grouped by the positions' bits in an open-addressing table filled in vertex
  // order, so that a group's smallest vertex id stands for it.
  s.pinned.assign(vertices, 0);
  s.position_group.resize(vertices);
  {
    const std::size_t mask = std::bit_ceil(2 * vertices + 1) - 1;
    std::vector<std::uint32_t> first(mask + 1, kNone);
    for (std::uint32_t v = 0; v < vertices; ++v) {
      const PositionBits bits = position_bits(mesh.positions[v]);
      std::size_t slot = (bits[0] * 0x9E3779B1u ^ bits[1] * 0x85EBCA77u ^ bits[2] * 0xC2B2AE3Du) & mask;
      while (first[slot] != kNone && position_bits(mesh.positions[first[slot]]) != bits) slot = (slot + 1) & mask;
      if (first[slot] == kNone) first[slot] = v;
      const std::uint32_t group = first[slot];
      s.position_group[v] = group;
      if (group != v) s.pinned[v] = s.pinned[group] = 1;
    }
  }

  // Border edges: a -> b of triangle (a, b, c) where no triangle holds b -> a, as
  // triangle * 3 + corner of a, in triangle order (the border planes below are
  // summed in this order). On a manifold fan a vertex has at most one border edge
  // out (border_next) and one in (border_prev).
  // Found per vertex a: a -> b has a face across when b comes just before a in one
  // of a's faces.
  std::vector<std::uint8_t> border_corner(3 * triangles, 0);
  std::vector<std::uint32_t> before_a;
  for (std::uint32_t a = 0; a < vertices; ++a) {
    before_a.clear();
    for (std::uint32_t g : s.faces.of(a)) {
      const std::uint32_t* i = &mesh.indices[3 * g];
      before_a.push_back(i[kPrev[corner_of(i, a)]]);
    }
    const bool large = before_a.size() > kLargeFan;
    if (large) std::sort(before_a.begin(), before_a.end());
    for (std::uint32_t g : s.faces.of(a)) {
      const std::uint32_t* i = &mesh.indices[3 * g];
      const int k = corner_of(i, a);
      const std::uint32_t b = i[kNext[k]];
      const bool across = large ? std::binary_search(before_a.begin(), before_a.end(), b)
                                : std::find(before_a.begin(), before_a.end(), b) != before_a.end();
      border_corner[3 * g + k] = !across;
    }
  }
  std::vector<std::uint32_t> border_edges;
  std::vector<std::uint32_t> border_next(vertices, kNone), border_prev(vertices, kNone);
  for (std::size_t corner = 0; corner < 3 * triangles; ++corner) {
    if (!border_corner[corner]) continue;
    const std::size_t t = corner / 3;
    const std::uint32_t a = mesh.indices[corner], b = mesh.indices[3 * t + kNext[corner % 3]];
    border_edges.push_back(static_cast<std::uint32_t>(corner));
    border_next[a] = b;
    border_prev[b] = a;
  }

  // Border corners: where the outline turns sharply, the border vertex stays. The
  // outline runs against the faces' orientation: prev -> b -> next.
  std::vector<std::uint8_t> sharp(vertices, 0);
  for (std::uint32_t b = 0; b < vertices; ++b) {
    if (border_next[b] == kNone || border_prev[b] == kNone) continue;
    const vec3 in = mesh.positions[b] - mesh.positions[border_next[b]];
    const vec3 out = mesh.positions[border_prev[b]] - mesh.positions[b];
    const float lengths = glm::length(in) * glm::length(out);
    if (!(lengths > 0.0f) || glm::dot(in, out) < kBorderCornerCos * lengths) sharp[b] = 1;
  }
  for (std::size_t v = 0; v < vertices; ++v) s.pinned[v] |= sharp[v];
  s.corner.assign(vertices, 0);
  for (std::uint32_t v : pinned)
    if (v < vertices) s.pinned[v] = s.corner[v] = 1;
  s.locked.assign(vertices, 0);
  for (std::uint32_t v : locked)
    if (v < vertices) s.pinned[v] = s.locked[v] = 1;
  // The Interior vertices, known here at little cost (not pinned, no border edge,
  // one cluster), so that the first level's look skips their search for the faces
  // across their edges (analyse_vertex).
  for (std::uint32_t v = 0; v < vertices; ++v) {
    const std::span<const std::uint32_t> faces = s.faces.of(v);
    if (faces.empty() || s.pinned[v] || border_next[v] != kNone || border_prev[v] != kNone) continue;
    const std::uint32_t cluster = cluster_of(s, faces.front());
    if (std::all_of(faces.begin(), faces.end(), [&](std::uint32_t t) { return cluster_of(s, t) == cluster; }))
      s.kind[v] = VertexKind::Interior;
  }
  s.scheduled.assign(scheduled.begin(), scheduled.end());
  std::stable_sort(s.scheduled.begin(), s.scheduled.end(),
                   [](const ScheduledCollapse& a, const ScheduledCollapse& b) { return a.level < b.level; });

  // Input normals, area-weighted over all vertices at one position: what no
  // simplified face may turn away from.
  std::vector<vec3> group_normal(vertices, vec3(0.0f));
  for (std::size_t t = 0; t < triangles; ++t) {
    const std::uint32_t* i = &mesh.indices[3 * t];
    const vec3 n = glm::cross(mesh.positions[i[1]] - mesh.positions[i[0]], mesh.positions[i[2]] - mesh.positions[i[0]]);
    for (int k = 0; k < 3; ++k) group_normal[s.position_group[i[k]]] += n;
  }
  s.original_normals.resize(vertices);
  for (std::size_t v = 0; v < vertices; ++v) {
    const vec3 n = group_normal[s.position_group[v]];
    const float length = glm::length(n);
    s.original_normals[v] = length > 0.0f ? n / length : vec3(0.0f, 0.0f, 1.0f);
  }
  s.group_normal = std::move(group_normal);

  // Quadrics: each face's plane weighted by its area, plus planes perpendicular to
  // the mesh border (Garland & Heckbert 1997 §4 and §6.1).
  s.quadrics.assign(vertices, Quadric{});
  for (std::size_t t = 0; t < triangles; ++t) {
    const std::uint32_t* i = &mesh.indices[3 * t];
    const glm::dvec3 a(mesh.positions[i[0]]), b(mesh.positions[i[1]]), c(mesh.positions[i[2]]);
    const glm::dvec3 cross = glm::cross(b - a, c - a);
    const double length = glm::length(cross);
    if (!(length > 0.0)) continue;
    const glm::dvec3 n = cross / length;
    const Quadric q = Quadric::plane(n, -glm::dot(n, a), 0.5 * length);
    for (int k = 0; k < 3; ++k) s.quadrics[i[k]] += q;
  }
  for (const std::uint32_t corner : border_edges) {
    const std::size_t t = corner / 3;
    const int k = int(corner % 3);
    const std::uint32_t a = mesh.indices[3 * t + k], b = mesh.indices[3 * t + (k + 1) % 3];
    const std::uint32_t c = mesh.indices[3 * t + (k + 2) % 3];
    const glm::dvec3 pa(mesh.positions[a]), pb(mesh.positions[b]), pc(mesh.positions[c]);
    const glm::dvec3 edge = pb - pa;
    const glm::dvec3 face_normal = glm::cross(edge, pc - pa);
    const glm::dvec3 n = glm::cross(edge, face_normal);
    const double length = glm::length(n);
    if (!(length > 0.0)) continue;
    const Quadric q = Quadric::plane(n / length, -glm::dot(n / length, pa), kBorderPlaneWeight * glm::dot(edge, edge));
    s.quadrics[a] += q;
    s.quadrics[b] += q;
  }
  s.self_error.resize(vertices);
  for (std::size_t v = 0; v < vertices; ++v) s.self_error[v] = s.quadrics[v].error(mesh.positions[v]);
  return std::unique_ptr<Simplifier>(new Simplifier(std::move(impl)));
}

Level Simplifier::current_level() const {
  const DecimationState& s = impl_->state;
  const Mesh& mesh = *impl_->input;
  Level level;
  level.cluster_triangles.resize(s.cluster_count);
  const bool uvs = !s.corner_uvs.empty();
  if (uvs) level.cluster_corner_uvs.resize(s.cluster_count);
  std::vector<std::uint32_t> cluster_size(s.cluster_count, 0);
  for (std::size_t t = 0; t < s.alive.size(); ++t) cluster_size[cluster_of(s, t)] += s.alive[t];
  for (std::uint32_t c = 0; c < s.cluster_count; ++c) {
    level.cluster_triangles[c].reserve(3 * cluster_size[c]);
    if (uvs) level.cluster_corner_uvs[c].reserve(3 * cluster_size[c]);
  }
  std::vector<vec3> group_normal(mesh.vertex_count(), vec3(0.0f));
  for (std::size_t t = 0; t < s.alive.size(); ++t) {
    if (!s.alive[t]) continue;
    std::array<std::uint32_t, 3> v{s.indices[4 * t], s.indices[4 * t + 1], s.indices[4 * t + 2]};
    // Canonical rotation (smallest id first): a face that survives a level
    // unchanged gives the same index order whatever the collapses did.
    const int first = int(std::min_element(v.begin(), v.end()) - v.begin());
    std::rotate(v.begin(), v.begin() + first, v.end());
    auto& out = level.cluster_triangles[cluster_of(s, t)];
    out.insert(out.end(), v.begin(), v.end());
    if (uvs) {
      auto& out_uvs = level.cluster_corner_uvs[cluster_of(s, t)];
      for (int k = 0; k < 3; ++k) out_uvs.push_back(s.corner_uvs[3 * t + (first + k) % 3]);
    }
    // Area-weighted: the cross product's length is twice the area.
    const vec3 n = glm::cross(mesh.positions[v[1]] - mesh.positions[v[0]], mesh.positions[v[2]] - mesh.positions[v[0]]);
    for (std::uint32_t i : v) group_normal[s.position_group[i]] += n;
  }
  level.normals.resize(mesh.vertex_count());
  for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
    const vec3 n = group_normal[s.position_group[v]];
    const float length = glm::length(n);
    level.normals[v] = length > 0.0f ? n / length : vec3(0.0f, 0.0f, 1.0f);
  }
  return level;
}

std::vector<std::uint32_t> Simplifier::simplify_level(const Reporter& reporter, int level, int level_count) {
  DecimationState& s = impl_->state;
  const std::size_t vertices = s.collapsed_into.size();

  // This level's scheduled collapses first, in the order given: both sides of a
  // seam start the level from the same seam.
  for (const ScheduledCollapse& c : s.scheduled)
    if (c.level == level) {
      if (!(c.vertex < vertices && c.into < vertices && scheduled_collapse(s, c.vertex, c.into)))
        s.scheduled_refused.push_back(c.vertex);
    }

  // Per cluster: its vertices now, how many of them are on a boundary or the mesh
  // border, and its target. A boundary vertex counts in every cluster it belongs to.
  // The same look at each vertex also costs its edges: the first pass's keys for the
  // boundary and border vertices, and the second pass's for the vertices the first
  // leaves alone (lower bounds: no quota is checked here).
  std::vector<std::uint32_t> live, on_boundary;
  std::vector<float> later_key;
  std::vector<std::uint32_t> later_best;
  std::vector<std::uint32_t> boundary(s.cluster_count, 0), locked(s.cluster_count, 0);
  std::fill(s.cluster_vertices.begin(), s.cluster_vertices.end(), 0u);
  s.boundary_phase = false;
  s.changed.assign(vertices, 0);
  for (std::uint32_t v = 0; v < vertices; ++v) {
    if (s.faces.count(v) == 0) continue;
    live.push_back(v);
    if (s.kind[v] == VertexKind::Interior) {
      // Without its fan (see interior_cheapest_order): one cluster, off the border,
      // not locked (it would be pinned).
      const std::uint64_t cheapest = interior_cheapest_order(s, v);
      later_key.push_back(cost_of(cheapest));
      later_best.push_back(vertex_of(cheapest));
      ++s.cluster_vertices[cluster_of(s, s.faces.of(v).front())];
      continue;
    }
    const bool can = collapse_options(s, v, /*check_targets=*/false);
    later_key.push_back(can ? cost_of(s.options.front()) : std::numeric_limits<float>::infinity());
    later_best.push_back(can ? vertex_of(s.options.front()) : kNone);
    const bool on_border = s.ring.border_edges > 0;
    const bool several = s.ring.clusters.size > 1;
    if (on_border || several) on_boundary.push_back(static_cast<std::uint32_t>(live.size() - 1));
    // A vertex of more than three clusters: count it in every one (the set holds three).
    std::array<std::uint32_t, 8> seen{};
    std::size_t kinds = 0;
    for (const FanTriangle& f : s.ring.fan) {
      const std::uint32_t c = f.cluster;
      if (std::find(seen.begin(), seen.begin() + kinds, c) != seen.begin() + kinds) continue;
      if (kinds < seen.size()) seen[kinds++] = c;
      ++s.cluster_vertices[c];
      boundary[c] += (on_border || several) && !s.locked[v];
      locked[c] += s.locked[v];
    }
  }
  std::vector<std::uint32_t> final_target(s.cluster_count);
  std::size_t expected = 0;
  for (std::uint32_t c = 0; c < s.cluster_count; ++c) {
    const std::uint32_t n = s.cluster_vertices[c];
    // 1/4, rounded, of the vertices that may go (all but the locked ones); a cluster
    // where rounding would leave [0.2, 0.3] of them stops here.
    const std::uint32_t movable = n - locked[c];
    const std::uint32_t target = (movable + 2) / 4;
    if (s.cluster_floored[c] || 5 * target < movable || 10 * target > 3 * movable) s.cluster_floored[c] = 1;
    final_target[c] = s.cluster_floored[c] ? n : locked[c] + target;
    expected += n - final_target[c];
  }

  // Two passes. Boundaries first, down to half their vertices (a boundary is a
  // curve: twice the edge length, half the vertices): otherwise the cluster that
  // reaches its target first freezes the boundary for its neighbour, and at coarse
  // levels the frozen boundaries are most of what is left. Then everything, to the
  // real targets.
  const float begin = float(level) / float(std::max(level_count, 1)),
              end = float(level + 1) / float(std::max(level_count, 1));
  reporter.report("simplifying", begin);
  std::size_t done = 0;
  const std::size_t expected_collapses = std::max<std::size_t>(expected / 2, 1);  // boundary collapses count twice
  auto progress = [&](std::size_t collapses) {
    const float f = std::min(1.0f, float(done + collapses) / float(expected_collapses));
    reporter.report("simplifying", begin + (end - begin) * f);
  };
  for (const bool boundary_phase : {true, false}) {
    s.boundary_phase = boundary_phase;
    for (std::uint32_t c = 0; c < s.cluster_count; ++c)
      s.cluster_target[c] =
          boundary_phase ? std::max(final_target[c], s.cluster_vertices[c] - boundary[c] / 2) : final_target[c];
    std::vector<std::uint32_t> fresh;
    std::vector<Candidate> ready;
    if (boundary_phase) {
      // Their options are the same in both passes: the keys of the look above.
      for (const std::uint32_t i : on_boundary)
        if (later_key[i] < std::numeric_limits<float>::infinity()) {
          ready.push_back({later_key[i], live[i]});
          s.best[live[i]] = later_best[i];
        }
    } else {
      for (std::size_t i = 0; i < live.size(); ++i) {
        const std::uint32_t v = live[i];
        if (s.faces.count(v) == 0) continue;
        if (s.changed[v])
          fresh.push_back(v);
        else if (later_key[i] < std::numeric_limits<float>::infinity()) {
          ready.push_back({later_key[i], v});
          s.best[v] = later_best[i];
        }
      }
    }
    done += decimate(s, fresh, std::move(ready), progress);
  }
  s.boundary_phase = false;

  for (std::uint32_t c = 0; c < s.cluster_count; ++c)
    if (s.cluster_vertices[c] > s.cluster_target[c]) s.cluster_floored[c] = 1;

  // Parents: follow each vertex's collapses within this level to the survivor.
  std::vector<std::uint32_t> parent(vertices);
  for (std::size_t v = 0; v < vertices; ++v) {
    std::uint32_t p = static_cast<std::uint32_t>(v);
    while (s.collapsed_into[p] != p) p = s.collapsed_into[p];
    parent[v] = p;
  }
  std::iota(s.collapsed_into.begin(), s.collapsed_into.end(), 0u);
  return parent;
}

const std::vector<std::uint32_t>& Simplifier::refused_collapses() const { return impl_->state.scheduled_refused; }

}  // namespace ictinus::pb_geometry::detail
