// Simplification: the whole mesh, decimated level by level as ONE OpenMesh mesh
// whose faces carry their cluster id, with half-edge collapses (every coarse vertex
// is a fine vertex; a fine vertex's parent is the vertex it collapsed into).
//
// Sander & Mitchell 2005 §3 simplify each chart from one LOD to the next "also
// simplifying the boundary vertices to its neighbor", respecting boundary
// constraints and preventing texture flips [Cohen 98, Sander 01]. Decimating the
// whole mesh at once is what makes a boundary simplified once for both clusters:
// both see the same vertices and parents at every level (DESIGN.md "no cracks").
//
// Two decimater modules (OpenMesh DecimaterT calls collapse_priority when it
// (re)heaps a vertex, re-checks only topology and locks when it pops one, then calls
// preprocess_collapse / collapse / postprocess_collapse):
//   ModClusterConstraintsT  (binary) where a vertex may go, the per-cluster vertex
//                           targets, no normal or UV flips;
//   ModAccumulatedQuadricT  (priority) Garland & Heckbert 1997 quadric error of the
//                           half-edge collapse, quadrics accumulated over all levels.
// The targets are global state the heap cannot see, so a cluster that reaches its
// target locks its vertices (locks ARE re-checked at pop time).
#include "stages.hpp"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModBaseT.hh>
#include <OpenMesh/Tools/Decimater/Observer.hh>

#include <algorithm>
#include <array>
#include <cstring>
#include <numeric>
#include <string>

namespace ictinus::pb_geometry::detail {
namespace {

using TriMesh = OpenMesh::TriMesh_ArrayKernelT<>;
using VertexHandle = TriMesh::VertexHandle;
using FaceHandle = TriMesh::FaceHandle;

// Largest change of a face normal one collapse may cause. 90 degrees would only
// forbid flips; a tighter bound also keeps faces from folding over several levels.
constexpr float kMaxNormalChangeCos = 0.5f;  // 60 degrees
// A face after a collapse must also face the same way as the input surface at its
// corners (within 80 degrees of their area-weighted normals).
constexpr float kMinOriginalNormalCos = 0.17f;
// A mesh-border vertex where the border turns by more than this keeps the outline's shape.
constexpr float kBorderCornerCos = 0.7f;  // 45 degrees
// Weight of the planes that hold mesh borders in place (Garland & Heckbert 1997 §6.1).
constexpr double kBorderPlaneWeight = 10.0;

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

// Everything the modules share with the Simplifier; lives as long as the Simplifier.
struct DecimationState {
  TriMesh mesh;
  const std::vector<vec3>* positions = nullptr;
  const std::vector<vec2>* uvs = nullptr;  // null when the mesh has none
  std::vector<std::uint32_t> face_cluster;
  std::vector<Quadric> quadrics;                    // per vertex, accumulated over levels
  std::vector<std::uint8_t> pinned;                 // never collapses: a UV seam or a sharp turn of the mesh border
  std::vector<vec3> original_normals;               // area-weighted normals of the input, per vertex
  std::vector<std::uint32_t> position_group;        // vertices with bit-identical positions share a group
  std::uint32_t cluster_count = 0;
  std::vector<std::uint32_t> cluster_vertices;      // current vertex count per cluster
  std::vector<std::uint32_t> cluster_target;        // stop collapsing at this count
  std::vector<std::uint8_t> cluster_floored;        // could not reach a target: keeps its last LOD
  std::vector<std::vector<std::uint32_t>> cluster_members;  // this level's vertices per cluster
  std::vector<std::uint32_t> collapsed_into;        // this level: v0 -> v1 of each collapse
  bool boundary_phase = false;                      // only boundary and border vertices may collapse
};

// Does w have a face of `cluster` other than `skip_a` and `skip_b`?
bool has_face_in(const TriMesh& m, const DecimationState& s, VertexHandle w, std::uint32_t cluster, FaceHandle skip_a,
                 FaceHandle skip_b) {
  for (auto f : m.vf_range(w))
    if (f != skip_a && f != skip_b && s.face_cluster[f.idx()] == cluster) return true;
  return false;
}

// Where may v0 go, and may it go now? Shared boundaries (DESIGN.md "no cracks"):
//   inside one cluster, off the mesh border     anywhere (OpenMesh checks topology);
//   on the boundary of exactly two clusters     only along that boundary;
//   on the mesh border inside one cluster       only along the border;
//   anything else ("corners")                   never.
// No vertex may leave a cluster: v1 must have a face of each of v0's clusters after
// the collapse (so v0's parent is in each of v0's clusters at the next level, where
// the coarse buffer indexes it), and vl, vr must keep a face of fl's and fr's
// cluster. Then each cluster of v0 loses exactly one vertex, and all of them must
// still be above their vertex target. No face may turn by more than 60 degrees or
// away from the input surface, and no face's UV triangle may change orientation.
bool collapse_allowed(const DecimationState& s, const OpenMesh::Decimater::CollapseInfoT<TriMesh>& ci) {
  const TriMesh& m = s.mesh;
  if (s.pinned[ci.v0.idx()]) return false;
  ClusterSet clusters;
  int boundary_edges = 0, border_edges = 0;
  for (auto h : m.voh_range(ci.v0)) {
    const FaceHandle f = m.face_handle(h);
    const FaceHandle g = m.opposite_face_handle(h);
    if (f.is_valid()) {
      const int slot = clusters.add(s.face_cluster[f.idx()]);
      if (slot < 0) return false;  // three or more clusters: a corner
      if (f != ci.fl && f != ci.fr) ++clusters.surviving[slot];
    }
    if (!f.is_valid() || !g.is_valid())
      ++border_edges;
    else if (s.face_cluster[f.idx()] != s.face_cluster[g.idx()])
      ++boundary_edges;
  }
  const bool edge_on_border = !ci.fl.is_valid() || !ci.fr.is_valid();
  if (clusters.size == 1 && border_edges == 0 && boundary_edges == 0) {
    if (s.boundary_phase) return false;  // interior: free, but not while boundaries go first
  } else if (clusters.size == 2 && border_edges == 0 && boundary_edges == 2) {
    if (edge_on_border || s.face_cluster[ci.fl.idx()] == s.face_cluster[ci.fr.idx()]) return false;
  } else if (clusters.size == 1 && border_edges == 2 && boundary_edges == 0) {
    if (!edge_on_border) return false;
  } else {
    return false;
  }
  for (int i = 0; i < clusters.size; ++i)
    if (s.cluster_vertices[clusters.ids[i]] <= s.cluster_target[clusters.ids[i]]) return false;
  // v1 inherits v0's surviving faces; it must end up with a face of each of v0's clusters.
  for (int i = 0; i < clusters.size; ++i)
    if (clusters.surviving[i] == 0 && !has_face_in(m, s, ci.v1, clusters.ids[i], ci.fl, ci.fr)) return false;
  // vl and vr lose fl and fr: each must keep a face of that face's cluster.
  if (ci.fl.is_valid() && !has_face_in(m, s, ci.vl, s.face_cluster[ci.fl.idx()], ci.fl, ci.fl)) return false;
  if (ci.fr.is_valid() && !has_face_in(m, s, ci.vr, s.face_cluster[ci.fr.idx()], ci.fr, ci.fr)) return false;

  const std::vector<vec3>& p = *s.positions;
  const vec3 p0 = p[ci.v0.idx()], p1 = p[ci.v1.idx()];
  for (auto h : m.voh_range(ci.v0)) {
    const FaceHandle f = m.face_handle(h);
    if (!f.is_valid() || f == ci.fl || f == ci.fr) continue;
    const int a = m.to_vertex_handle(h).idx();
    const int b = m.to_vertex_handle(m.next_halfedge_handle(h)).idx();
    const vec3 before = glm::cross(p[a] - p0, p[b] - p0);
    const vec3 after = glm::cross(p[a] - p1, p[b] - p1);
    const float lengths = glm::length(before) * glm::length(after);
    if (!(lengths > 0.0f) || glm::dot(before, after) < kMaxNormalChangeCos * lengths) return false;
    // Against the input surface too, so small turns cannot add up to a fold over levels.
    const vec3 n = after / glm::length(after);
    const std::vector<vec3>& n0 = s.original_normals;
    if (glm::dot(n, n0[ci.v1.idx()]) < kMinOriginalNormalCos || glm::dot(n, n0[a]) < kMinOriginalNormalCos ||
        glm::dot(n, n0[b]) < kMinOriginalNormalCos)
      return false;
    if (s.uvs) {
      const std::vector<vec2>& uv = *s.uvs;
      const vec2 u0 = uv[ci.v0.idx()], u1 = uv[ci.v1.idx()];
      auto signed_area = [&](vec2 o) {
        const vec2 e1 = uv[a] - o, e2 = uv[b] - o;
        return e1.x * e2.y - e1.y * e2.x;
      };
      const float uv_before = signed_area(u0), uv_after = signed_area(u1);
      if (uv_before != 0.0f && !(uv_before * uv_after > 0.0f)) return false;
    }
  }
  return true;
}

template <class MeshT>
class ModClusterConstraintsT : public OpenMesh::Decimater::ModBaseT<MeshT> {
 public:
  DECIMATING_MODULE(ModClusterConstraintsT, MeshT, ClusterConstraints);
  explicit ModClusterConstraintsT(MeshT& mesh) : Base(mesh, true) {}
  void set_state(DecimationState* state) { state_ = state; }

  float collapse_priority(const CollapseInfo& ci) override {
    return collapse_allowed(*state_, ci) ? float(Base::LEGAL_COLLAPSE) : float(Base::ILLEGAL_COLLAPSE);
  }
  void preprocess_collapse(const CollapseInfo& ci) override {
    pending_ = ClusterSet{};
    for (auto f : state_->mesh.vf_range(ci.v0)) pending_.add(state_->face_cluster[f.idx()]);
  }
  void postprocess_collapse(const CollapseInfo& ci) override {
    DecimationState& s = *state_;
    s.collapsed_into[ci.v0.idx()] = static_cast<std::uint32_t>(ci.v1.idx());
    for (int i = 0; i < pending_.size; ++i) {
      const std::uint32_t c = pending_.ids[i];
      if (--s.cluster_vertices[c] > s.cluster_target[c]) continue;
      // The heap still holds collapses computed while c was above target.
      for (std::uint32_t v : s.cluster_members[c]) s.mesh.status(VertexHandle(int(v))).set_locked(true);
    }
    // The collapse took faces from v1, vl and vr. Where one of them is left with a
    // single face g of some cluster, a collapse along an edge of g could take that
    // cluster from it, and heap entries of vertices outside v0's one ring were
    // computed before: forbid g's edges from now on. OpenMesh re-checks "a feature
    // vertex collapses only along feature edges" at pop time, and every edge starts
    // the level as a feature edge.
    for (VertexHandle w : {ci.v1, ci.vl, ci.vr}) {
      if (!w.is_valid()) continue;
      std::array<std::uint32_t, 8> seen_cluster{};
      std::array<FaceHandle, 8> seen_face;
      std::array<int, 8> count{};
      std::size_t kinds = 0;
      for (auto f : s.mesh.vf_range(w)) {
        const std::uint32_t c = s.face_cluster[f.idx()];
        std::size_t k = 0;
        while (k < kinds && seen_cluster[k] != c) ++k;
        if (k == kinds) {
          if (kinds == seen_cluster.size()) break;
          seen_cluster[kinds] = c;
          seen_face[kinds++] = f;
        }
        ++count[k];
      }
      for (std::size_t k = 0; k < kinds; ++k) {
        if (count[k] != 1) continue;
        for (auto h : s.mesh.fh_range(seen_face[k])) {
          s.mesh.status(s.mesh.edge_handle(h)).set_feature(false);
          s.mesh.status(s.mesh.to_vertex_handle(h)).set_feature(true);
        }
      }
    }
  }

 private:
  DecimationState* state_ = nullptr;
  ClusterSet pending_;
};

template <class MeshT>
class ModAccumulatedQuadricT : public OpenMesh::Decimater::ModBaseT<MeshT> {
 public:
  DECIMATING_MODULE(ModAccumulatedQuadricT, MeshT, AccumulatedQuadric);
  explicit ModAccumulatedQuadricT(MeshT& mesh) : Base(mesh, false) {}
  void set_state(DecimationState* state) { state_ = state; }

  // A half-edge collapse keeps v1 where it is: the error is that of v1's position
  // under the sum of both quadrics (Garland & Heckbert 1997 §4, "subset placement").
  float collapse_priority(const CollapseInfo& ci) override {
    Quadric q = state_->quadrics[ci.v0.idx()];
    q += state_->quadrics[ci.v1.idx()];
    return static_cast<float>(std::max(q.error((*state_->positions)[ci.v1.idx()]), 0.0));
  }
  void postprocess_collapse(const CollapseInfo& ci) override {
    state_->quadrics[ci.v1.idx()] += state_->quadrics[ci.v0.idx()];
  }

 private:
  DecimationState* state_ = nullptr;
};

class ProgressObserver : public OpenMesh::Decimater::Observer {
 public:
  ProgressObserver(const Reporter& reporter, float begin, float end, std::size_t expected)
      : Observer(4096), reporter_(reporter), begin_(begin), end_(end), expected_(std::max<std::size_t>(expected, 1)) {}
  void notify(std::size_t step) override {
    const float f = std::min(1.0f, float(step) / float(expected_));
    reporter_.report("simplifying", begin_ + (end_ - begin_) * f);
  }

 private:
  const Reporter& reporter_;
  float begin_, end_;
  std::size_t expected_;
};

// Bitwise position order, for grouping vertices that sit at the same place.
bool position_less(const vec3& a, const vec3& b) { return std::memcmp(&a, &b, sizeof(vec3)) < 0; }
bool position_equal(const vec3& a, const vec3& b) { return std::memcmp(&a, &b, sizeof(vec3)) == 0; }

// An oriented 2-manifold is what OpenMesh's half-edge structure holds; anything
// else is refused here with the first offending vertices, before add_face would
// fail with a message on std::cerr.
Result<void> check_manifold(const Mesh& mesh) {
  const std::size_t triangles = mesh.triangle_count();
  for (std::size_t t = 0; t < triangles; ++t) {
    const std::uint32_t* i = &mesh.indices[3 * t];
    if (i[0] == i[1] || i[1] == i[2] || i[2] == i[0])
      return make_error("mesh", "triangle " + std::to_string(t) + " repeats vertex " +
                                    std::to_string(i[0] == i[1] || i[0] == i[2] ? i[0] : i[1]));
  }
  struct Use {
    std::uint32_t lo, hi;
    bool forward;
  };
  std::vector<Use> uses;
  uses.reserve(mesh.indices.size());
  for (std::size_t t = 0; t < triangles; ++t)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = mesh.indices[3 * t + k], b = mesh.indices[3 * t + (k + 1) % 3];
      uses.push_back({std::min(a, b), std::max(a, b), a < b});
    }
  std::sort(uses.begin(), uses.end(), [](const Use& x, const Use& y) {
    return x.lo != y.lo ? x.lo < y.lo : (x.hi != y.hi ? x.hi < y.hi : x.forward < y.forward);
  });
  std::size_t non_manifold = 0, flipped = 0;
  std::string first_non_manifold, first_flipped;
  for (std::size_t i = 0; i < uses.size();) {
    std::size_t j = i;
    while (j < uses.size() && uses[j].lo == uses[i].lo && uses[j].hi == uses[i].hi) ++j;
    const std::string where = std::to_string(uses[i].lo) + "-" + std::to_string(uses[i].hi);
    if (j - i > 2) {
      if (non_manifold++ == 0) first_non_manifold = where;
    } else if (j - i == 2 && uses[i].forward == uses[i + 1].forward) {
      if (flipped++ == 0) first_flipped = where;
    }
    i = j;
  }
  if (non_manifold)
    return make_error("mesh", std::to_string(non_manifold) + " non-manifold edges (first at vertices " +
                                  first_non_manifold + ")");
  if (flipped)
    return make_error("mesh", std::to_string(flipped) + " edges with inconsistently oriented triangles (first at vertices " +
                                  first_flipped + ")");

  // Non-manifold vertices: the triangles around a vertex must form one fan. Each
  // triangle (v, a, b) links a -> b; with unique directed edges a fan is one chain
  // or one cycle of these links.
  const std::size_t vertices = mesh.vertex_count();
  std::vector<std::uint32_t> start(vertices + 1, 0);
  for (std::uint32_t i : mesh.indices) ++start[i + 1];
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<std::pair<std::uint32_t, std::uint32_t>> links(mesh.indices.size());
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (std::size_t t = 0; t < triangles; ++t)
    for (int k = 0; k < 3; ++k)
      links[fill[mesh.indices[3 * t + k]]++] = {mesh.indices[3 * t + (k + 1) % 3], mesh.indices[3 * t + (k + 2) % 3]};
  std::size_t bad = 0;
  std::uint32_t first_bad = 0;
  for (std::size_t v = 0; v < vertices; ++v) {
    auto begin = links.begin() + start[v], end = links.begin() + start[v + 1];
    const std::size_t fan = std::size_t(end - begin);
    if (fan == 0) continue;
    std::sort(begin, end);
    auto next_of = [&](std::uint32_t a) -> const std::pair<std::uint32_t, std::uint32_t>* {
      auto it = std::lower_bound(begin, end, std::make_pair(a, 0u));
      return it != end && it->first == a ? &*it : nullptr;
    };
    // Start where no link ends (a chain's head), else anywhere (a cycle).
    std::uint32_t head = begin->first;
    for (auto it = begin; it != end; ++it) {
      bool has_predecessor = false;
      for (auto jt = begin; jt != end && !has_predecessor; ++jt) has_predecessor = jt->second == it->first;
      if (!has_predecessor) {
        head = it->first;
        break;
      }
    }
    std::size_t walked = 0;
    for (const auto* link = next_of(head); link && walked <= fan; link = next_of(link->second)) {
      ++walked;
      if (link->second == head) break;
    }
    if (walked != fan && bad++ == 0) first_bad = static_cast<std::uint32_t>(v);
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

Result<std::unique_ptr<Simplifier>> Simplifier::create(const Mesh& mesh, const Clustering& clustering) {
  if (auto ok = check_manifold(mesh); !ok) return ok.error();
  auto impl = std::make_unique<Impl>();
  impl->input = &mesh;
  DecimationState& s = impl->state;
  s.positions = &mesh.positions;
  s.uvs = mesh.uvs.empty() ? nullptr : &mesh.uvs;
  s.mesh.request_vertex_status();
  s.mesh.request_edge_status();
  s.mesh.request_face_status();
  const std::size_t vertices = mesh.vertex_count(), triangles = mesh.triangle_count();
  s.mesh.reserve(vertices, 3 * triangles, triangles);
  for (const vec3& p : mesh.positions) s.mesh.add_vertex(TriMesh::Point(p.x, p.y, p.z));
  for (std::size_t t = 0; t < triangles; ++t) {
    const std::uint32_t* i = &mesh.indices[3 * t];
    const FaceHandle f = s.mesh.add_face(VertexHandle(int(i[0])), VertexHandle(int(i[1])), VertexHandle(int(i[2])));
    if (!f.is_valid())
      return make_error("mesh", "triangle " + std::to_string(t) + " (vertices " + std::to_string(i[0]) + " " +
                                    std::to_string(i[1]) + " " + std::to_string(i[2]) +
                                    ") cannot join the half-edge mesh (non-manifold)");
  }
  s.face_cluster = clustering.triangle_cluster;
  s.cluster_count = clustering.cluster_count;
  s.cluster_vertices.assign(s.cluster_count, 0);
  s.cluster_target.assign(s.cluster_count, 0);
  s.cluster_floored.assign(s.cluster_count, 0);
  s.cluster_members.resize(s.cluster_count);
  s.collapsed_into.resize(vertices);
  std::iota(s.collapsed_into.begin(), s.collapsed_into.end(), 0u);

  // Vertices at one position (UV seams): one normal for all, and none may collapse,
  // because the two sides of a seam are separate borders that would otherwise be
  // simplified differently and open a crack.
  std::vector<std::uint32_t> order(vertices);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return position_less(mesh.positions[a], mesh.positions[b]) ||
           (position_equal(mesh.positions[a], mesh.positions[b]) && a < b);
  });
  s.pinned.assign(vertices, 0);
  s.position_group.assign(vertices, 0);
  for (std::size_t i = 0; i < vertices;) {
    std::size_t j = i;
    while (j < vertices && position_equal(mesh.positions[order[j]], mesh.positions[order[i]])) ++j;
    for (std::size_t k = i; k < j; ++k) {
      s.position_group[order[k]] = order[i];
      s.pinned[order[k]] = j - i > 1;
    }
    i = j;
  }

  // Border corners: where the outline turns sharply, the border vertex stays.
  for (auto h : s.mesh.halfedges()) {
    if (!s.mesh.is_boundary(h)) continue;
    const int a = s.mesh.from_vertex_handle(h).idx(), b = s.mesh.to_vertex_handle(h).idx();
    const int c = s.mesh.to_vertex_handle(s.mesh.next_halfedge_handle(h)).idx();
    const vec3 in = mesh.positions[b] - mesh.positions[a], out = mesh.positions[c] - mesh.positions[b];
    const float lengths = glm::length(in) * glm::length(out);
    if (!(lengths > 0.0f) || glm::dot(in, out) < kBorderCornerCos * lengths) s.pinned[b] = 1;
  }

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
  for (auto h : s.mesh.halfedges()) {
    if (!s.mesh.is_boundary(h)) continue;
    const auto inner = s.mesh.opposite_halfedge_handle(h);
    const int a = s.mesh.from_vertex_handle(inner).idx(), b = s.mesh.to_vertex_handle(inner).idx();
    const int c = s.mesh.to_vertex_handle(s.mesh.next_halfedge_handle(inner)).idx();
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
  return std::unique_ptr<Simplifier>(new Simplifier(std::move(impl)));
}

Level Simplifier::current_level() const {
  const DecimationState& s = impl_->state;
  const Mesh& mesh = *impl_->input;
  Level level;
  level.cluster_triangles.resize(s.cluster_count);
  std::vector<vec3> group_normal(mesh.vertex_count(), vec3(0.0f));
  for (auto f : s.mesh.faces()) {
    std::array<std::uint32_t, 3> v;
    int k = 0;
    for (auto vh : s.mesh.fv_range(f)) v[k++] = static_cast<std::uint32_t>(vh.idx());
    // Canonical rotation (smallest id first): a face that survives a level unchanged
    // gives the same index order, whatever OpenMesh did to its halfedge pointer.
    const int first = int(std::min_element(v.begin(), v.end()) - v.begin());
    std::rotate(v.begin(), v.begin() + first, v.end());
    auto& out = level.cluster_triangles[s.face_cluster[f.idx()]];
    out.insert(out.end(), v.begin(), v.end());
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
  TriMesh& m = s.mesh;

  // Per cluster: its vertices now and its target. A boundary vertex counts in
  // every cluster it belongs to.
  for (auto& members : s.cluster_members) members.clear();
  for (auto e : m.edges()) m.status(e).set_feature(true);
  for (auto v : m.vertices()) {
    m.status(v).set_feature(false);
    // Vertices are visited in order, so "already listed" is "listed last".
    for (auto f : m.vf_range(v)) {
      auto& members = s.cluster_members[s.face_cluster[f.idx()]];
      if (members.empty() || members.back() != std::uint32_t(v.idx())) members.push_back(std::uint32_t(v.idx()));
    }
  }
  // Boundary and border vertices, counted per cluster and selected: the first pass
  // heaps only them.
  std::vector<std::uint32_t> boundary(s.cluster_count, 0);
  for (auto v : m.vertices()) m.status(v).set_selected(false);
  for (std::uint32_t c = 0; c < s.cluster_count; ++c)
    for (std::uint32_t v : s.cluster_members[c]) {
      const VertexHandle vh{int(v)};
      bool on_boundary = m.is_boundary(vh);
      for (auto f : m.vf_range(vh)) on_boundary = on_boundary || s.face_cluster[f.idx()] != c;
      boundary[c] += on_boundary;
      if (on_boundary) m.status(vh).set_selected(true);
    }
  std::vector<std::uint32_t> final_target(s.cluster_count);
  std::size_t expected = 0;
  for (std::uint32_t c = 0; c < s.cluster_count; ++c) {
    const std::uint32_t n = static_cast<std::uint32_t>(s.cluster_members[c].size());
    s.cluster_vertices[c] = n;
    // 1/4, rounded; a cluster where rounding would leave [0.2, 0.3] stops here.
    const std::uint32_t target = (n + 2) / 4;
    if (s.cluster_floored[c] || 5 * target < n || 10 * target > 3 * n) s.cluster_floored[c] = 1;
    final_target[c] = s.cluster_floored[c] ? n : target;
    expected += n - final_target[c];
  }

  // Two passes. Boundaries first, down to half their vertices (a boundary is a
  // curve: twice the edge length, half the vertices): otherwise the cluster that
  // reaches its target first freezes the boundary for its neighbour, and at coarse
  // levels the frozen boundaries are most of what is left. Then everything, to the
  // real targets.
  const float begin = float(level) / float(std::max(level_count, 1)), end = float(level + 1) / float(std::max(level_count, 1));
  reporter.report("simplifying", begin);
  for (const bool boundary_phase : {true, false}) {
    s.boundary_phase = boundary_phase;
    for (std::uint32_t c = 0; c < s.cluster_count; ++c)
      s.cluster_target[c] = boundary_phase ? std::max(final_target[c], s.cluster_vertices[c] - boundary[c] / 2) : final_target[c];
    for (auto v : m.vertices()) m.status(v).set_locked(s.pinned[v.idx()] != 0);
    for (std::uint32_t c = 0; c < s.cluster_count; ++c)
      if (s.cluster_vertices[c] <= s.cluster_target[c])
        for (std::uint32_t v : s.cluster_members[c]) m.status(VertexHandle(int(v))).set_locked(true);

    OpenMesh::Decimater::DecimaterT<TriMesh> decimater(m);
    typename ModClusterConstraintsT<TriMesh>::Handle constraints;
    typename ModAccumulatedQuadricT<TriMesh>::Handle quadric;
    decimater.add(constraints);
    decimater.add(quadric);
    decimater.module(constraints).set_state(&s);
    decimater.module(quadric).set_state(&s);
    decimater.initialize();
    ProgressObserver observer(reporter, begin, end, expected / 2);  // boundary collapses count twice
    if (!boundary_phase) decimater.set_observer(&observer);
    decimater.decimate(0, /*only_selected=*/boundary_phase);
    decimater.set_observer(nullptr);
  }
  s.boundary_phase = false;

  for (std::uint32_t c = 0; c < s.cluster_count; ++c)
    if (s.cluster_vertices[c] > s.cluster_target[c]) s.cluster_floored[c] = 1;

  // Parents: follow each vertex's collapses within this level to the survivor.
  std::vector<std::uint32_t> parent(s.collapsed_into.size());
  for (std::size_t v = 0; v < parent.size(); ++v) {
    std::uint32_t p = static_cast<std::uint32_t>(v);
    while (s.collapsed_into[p] != p) p = s.collapsed_into[p];
    parent[v] = p;
  }
  std::iota(s.collapsed_into.begin(), s.collapsed_into.end(), 0u);
  return parent;
}

}  // namespace ictinus::pb_geometry::detail
