// ictinus/core/mesh_ops.hpp: the small whole-mesh operations that loading and
// the preprocessors share: edge-use topology, area-weighted vertex normals,
// bit-exact welding, degenerate-triangle removal and validation. Header-only
// (core), no allocation beyond the results.
#pragma once

#include <ictinus/core/mesh.hpp>
#include <ictinus/core/result.hpp>

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <numeric>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace ictinus {
namespace detail {

inline bool has_repeated_index(std::uint32_t a, std::uint32_t b, std::uint32_t c) { return a == b || b == c || c == a; }

// Twice the triangle's area, in double so that tiny (scanned) triangles do not
// underflow to zero and get called degenerate.
inline double doubled_area(const vec3& a, const vec3& b, const vec3& c) {
  const glm::dvec3 u = glm::dvec3(b) - glm::dvec3(a);
  const glm::dvec3 v = glm::dvec3(c) - glm::dvec3(a);
  return glm::length(glm::cross(u, v));
}

inline bool is_degenerate(const Mesh& mesh, std::size_t t) {
  const std::uint32_t* tri = &mesh.indices[3 * t];
  return has_repeated_index(tri[0], tri[1], tri[2]) ||
         doubled_area(mesh.positions[tri[0]], mesh.positions[tri[1]], mesh.positions[tri[2]]) == 0.0;
}

// The attributes welding compares, as bits: absent attributes contribute zeros.
using VertexBits = std::array<std::uint32_t, 12>;

inline VertexBits vertex_bits(const Mesh& mesh, std::size_t v) {
  VertexBits bits{};
  auto put = [&bits](std::size_t at, float value) { bits[at] = std::bit_cast<std::uint32_t>(value); };
  for (int i = 0; i < 3; ++i) put(i, mesh.positions[v][i]);
  if (!mesh.normals.empty())
    for (int i = 0; i < 3; ++i) put(3 + i, mesh.normals[v][i]);
  if (!mesh.uvs.empty())
    for (int i = 0; i < 2; ++i) put(6 + i, mesh.uvs[v][i]);
  if (!mesh.colors.empty())
    for (int i = 0; i < 4; ++i) put(8 + i, mesh.colors[v][i]);
  return bits;
}

template <typename T>
inline void keep_vertices(std::vector<T>& attribute, const std::vector<std::uint32_t>& kept) {
  if (attribute.empty()) return;
  std::vector<T> out;
  out.reserve(kept.size());
  for (std::uint32_t v : kept) out.push_back(attribute[v]);
  attribute = std::move(out);
}

}  // namespace detail

// O(T log T) in the number of triangles.
inline MeshTopology analyze_topology(const Mesh& mesh) {
  MeshTopology topology;
  struct Use {
    std::uint32_t lo, hi;
    bool forward;  // used as lo -> hi
    bool operator<(const Use& o) const {
      return lo != o.lo ? lo < o.lo : (hi != o.hi ? hi < o.hi : forward < o.forward);
    }
  };
  std::vector<Use> uses;
  uses.reserve(mesh.indices.size());
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
    const std::uint32_t* tri = &mesh.indices[3 * t];
    if (detail::is_degenerate(mesh, t)) ++topology.degenerate_triangles;
    // A repeated index would add a loop edge and count its other edge twice.
    if (detail::has_repeated_index(tri[0], tri[1], tri[2])) continue;
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t a = tri[i], b = tri[(i + 1) % 3];
      uses.push_back({std::min(a, b), std::max(a, b), a < b});
    }
  }
  std::sort(uses.begin(), uses.end());
  for (std::size_t i = 0; i < uses.size();) {
    std::size_t j = i;
    while (j < uses.size() && uses[j].lo == uses[i].lo && uses[j].hi == uses[i].hi) ++j;
    const std::size_t count = j - i;
    if (count == 1) ++topology.boundary_edges;
    if (count >= 3 && topology.non_manifold_edges++ == 0) topology.first_non_manifold_edge = {uses[i].lo, uses[i].hi};
    // Sorted by direction within an edge: two uses the same way sit side by side.
    if (count == 2 && uses[i].forward == uses[i + 1].forward && topology.inconsistent_edges++ == 0)
      topology.first_inconsistent_edge = {uses[i].lo, uses[i].hi};
    i = j;
  }
  return topology;
}

// Makes the mesh an oriented 2-manifold with border, as real scans almost are:
//   1. drops duplicate triangles (the same three vertices, in any order);
//   2. splits every vertex whose triangles do not form one fan (a non-manifold
//      vertex, or the ends of a non-manifold or inconsistently oriented edge): its
//      triangles are grouped across the edges around it, each edge joining one
//      triangle that uses it one way to one that uses it the other (the first of
//      each), and each group after the first gets a copy;
//   3. where two triangles still share an edge badly (both ends of one fan at both
//      of its vertices), the later ones get vertices of their own, and step 2
//      runs again for the fans that left in pieces.
// Only vertices are copied (all their attributes) and duplicates removed: no
// triangle moves, so the surface looks the same, now with borders where it was
// torn. A manifold mesh is left unchanged. Triangles with a repeated index must be
// gone first (remove_degenerate_triangles). O(T log T).
// `copied_from` (optional) receives, per copy in the order they are appended, the
// vertex it copies: vertex V + i, V the vertex count before, copies (*copied_from)[i].
inline ManifoldRepair repair_manifold(Mesh& mesh, std::vector<std::uint32_t>* copied_from = nullptr) {
  ManifoldRepair repair;
  if (copied_from) copied_from->clear();
  std::size_t triangles = mesh.triangle_count();
  // 1. Duplicate triangles.
  {
    std::vector<std::pair<std::array<std::uint32_t, 3>, std::uint32_t>> keys(triangles);
    for (std::size_t t = 0; t < triangles; ++t) {
      std::array<std::uint32_t, 3> k{mesh.indices[3 * t], mesh.indices[3 * t + 1], mesh.indices[3 * t + 2]};
      std::sort(k.begin(), k.end());
      keys[t] = {k, std::uint32_t(t)};
    }
    std::sort(keys.begin(), keys.end());
    std::vector<std::uint8_t> drop(triangles, 0);
    for (std::size_t i = 1; i < keys.size(); ++i)
      if (keys[i].first == keys[i - 1].first) drop[keys[i].second] = 1;  // the later one: sorted by index within a key
    std::size_t kept = 0;
    for (std::size_t t = 0; t < triangles; ++t) {
      if (drop[t]) continue;
      for (int k = 0; k < 3; ++k) mesh.indices[3 * kept + k] = mesh.indices[3 * t + k];
      if (!mesh.triangle_materials.empty()) mesh.triangle_materials[kept] = mesh.triangle_materials[t];
      ++kept;
    }
    repair.duplicate_triangles = triangles - kept;
    triangles = kept;
    mesh.indices.resize(3 * kept);
    if (!mesh.triangle_materials.empty()) mesh.triangle_materials.resize(kept);
  }
  // Every use of an undirected edge, grouped: (lo, hi, forward, corner of lo in its triangle).
  struct Use {
    std::uint32_t lo, hi;
    bool forward;
    std::uint32_t triangle;
    bool operator<(const Use& o) const {
      return lo != o.lo             ? lo < o.lo
             : hi != o.hi           ? hi < o.hi
             : forward != o.forward ? forward < o.forward
                                    : triangle < o.triangle;
    }
  };
  auto edge_uses = [&] {
    std::vector<Use> uses;
    uses.reserve(mesh.indices.size());
    for (std::uint32_t t = 0; t < triangles; ++t)
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a = mesh.indices[3 * t + k], b = mesh.indices[3 * t + (k + 1) % 3];
        uses.push_back({std::min(a, b), std::max(a, b), a < b, t});
      }
    std::sort(uses.begin(), uses.end());
    return uses;
  };
  auto corner_of = [&](std::uint32_t t, std::uint32_t v) {
    const std::uint32_t* i = &mesh.indices[3 * t];
    return 3 * t + (i[0] == v ? 0u : i[1] == v ? 1u : 2u);
  };
  auto copy_vertex = [&](std::uint32_t v) {
    const auto n = static_cast<std::uint32_t>(mesh.positions.size());
    if (copied_from) copied_from->push_back(v);
    mesh.positions.push_back(mesh.positions[v]);
    if (!mesh.normals.empty()) mesh.normals.push_back(mesh.normals[v]);
    if (!mesh.uvs.empty()) mesh.uvs.push_back(mesh.uvs[v]);
    if (!mesh.colors.empty()) mesh.colors.push_back(mesh.colors[v]);
    return n;
  };
  // 2. Fans: corners joined across edges (union-find), a copy per extra group.
  // Returns whether some edge joined no pair or more than one (step 3's work).
  auto split_fans = [&] {
    bool bad_edges = false;
    const std::vector<Use> uses = edge_uses();
    std::vector<std::uint32_t> parent(mesh.indices.size());
    std::iota(parent.begin(), parent.end(), 0u);
    auto find = [&](std::uint32_t c) {
      while (parent[c] != c) c = parent[c] = parent[parent[c]];
      return c;
    };
    auto join = [&](std::uint32_t a, std::uint32_t b) { parent[find(a)] = find(b); };
    for (std::size_t i = 0; i < uses.size();) {
      std::size_t j = i;
      while (j < uses.size() && uses[j].lo == uses[i].lo && uses[j].hi == uses[i].hi) ++j;
      // Sorted backward uses first: one backward and one forward use stay joined
      // (the edge's two sides); any further use is torn off at this edge.
      std::size_t forward = i;
      while (forward < j && !uses[forward].forward) ++forward;
      if (forward > i && forward < j)
        for (const std::uint32_t v : {uses[i].lo, uses[i].hi})
          join(corner_of(uses[i].triangle, v), corner_of(uses[forward].triangle, v));
      if (j - i > 2 || (j - i == 2 && forward != i + 1)) bad_edges = true;
      i = j;
    }
    std::vector<std::uint32_t> first_group(mesh.positions.size(), ~0u), copy_of_group(mesh.indices.size(), ~0u);
    for (std::uint32_t c = 0; c < mesh.indices.size(); ++c) {
      const std::uint32_t v = mesh.indices[c], group = find(c);
      if (first_group[v] == ~0u) first_group[v] = group;
      if (group == first_group[v]) continue;
      if (copy_of_group[group] == ~0u) {
        copy_of_group[group] = copy_vertex(v);
        ++repair.split_vertices;
      }
      mesh.indices[c] = copy_of_group[group];
    }
    return bad_edges;
  };
  // 3. What is still shared badly: the later triangles on such an edge detach.
  // Returns how many did.
  auto detach_bad = [&] {
    const std::vector<Use> uses = edge_uses();
    std::vector<std::uint8_t> detach(triangles, 0);
    for (std::size_t i = 0; i < uses.size();) {
      std::size_t j = i;
      while (j < uses.size() && uses[j].lo == uses[i].lo && uses[j].hi == uses[i].hi) ++j;
      const bool good = j - i == 1 || (j - i == 2 && uses[i].forward != uses[i + 1].forward);
      if (!good) {
        std::uint32_t first = uses[i].triangle;  // the earliest triangle keeps the edge
        for (std::size_t k = i; k < j; ++k) first = std::min(first, uses[k].triangle);
        for (std::size_t k = i; k < j; ++k)
          if (uses[k].triangle != first) detach[uses[k].triangle] = 1;
      }
      i = j;
    }
    std::size_t detached = 0;
    for (std::uint32_t t = 0; t < triangles; ++t)
      if (detach[t]) {
        for (int k = 0; k < 3; ++k) mesh.indices[3 * t + k] = copy_vertex(mesh.indices[3 * t + k]);
        ++detached;
      }
    repair.detached_triangles += detached;
    return detached;
  };
  // A detached triangle can leave a fan of its old neighbours in two pieces: split
  // again until no edge is shared badly (each round only takes triangles apart).
  while (split_fans() && detach_bad() > 0) {
  }
  return repair;
}

// The warning load_mesh and the out-of-core pack give for a repair:
// "repaired to a manifold: 1 duplicate triangles dropped, 4 vertices split ...".
inline std::string describe(const ManifoldRepair& r) {
  return "repaired to a manifold: " + std::to_string(r.duplicate_triangles) + " duplicate triangles dropped, " +
         std::to_string(r.split_vertices) +
         " vertices split where their triangles did not form one fan (non-manifold edges and vertices), " +
         std::to_string(r.detached_triangles) + " triangles detached";
}

// Drops triangles with a repeated index or zero area (the same test as
// MeshTopology::degenerate_triangles), keeping triangle_materials in step.
// Returns the number removed. O(T).
inline std::size_t remove_degenerate_triangles(Mesh& mesh) {
  std::size_t kept = 0;
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
    if (detail::is_degenerate(mesh, t)) continue;
    std::copy_n(&mesh.indices[3 * t], 3, &mesh.indices[3 * kept]);
    if (!mesh.triangle_materials.empty()) mesh.triangle_materials[kept] = mesh.triangle_materials[t];
    ++kept;
  }
  const std::size_t removed = mesh.triangle_count() - kept;
  mesh.indices.resize(3 * kept);
  if (!mesh.triangle_materials.empty()) mesh.triangle_materials.resize(kept);
  return removed;
}

// Area-weighted vertex normals (replaces mesh.normals). Vertices of only degenerate
// triangles get +z. O(V + T).
inline void compute_vertex_normals(Mesh& mesh) {
  std::vector<glm::dvec3> sums(mesh.vertex_count(), glm::dvec3(0.0));
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
    const std::uint32_t* tri = &mesh.indices[3 * t];
    const glm::dvec3 a(mesh.positions[tri[0]]), b(mesh.positions[tri[1]]), c(mesh.positions[tri[2]]);
    // The unnormalised cross product is twice the area times the unit normal,
    // which is exactly the area weighting.
    const glm::dvec3 weighted = glm::cross(b - a, c - a);
    for (int i = 0; i < 3; ++i) sums[tri[i]] += weighted;
  }
  mesh.normals.resize(mesh.vertex_count());
  for (std::size_t v = 0; v < sums.size(); ++v) {
    const double length = glm::length(sums[v]);
    mesh.normals[v] = length > 0.0 ? vec3(sums[v] / length) : vec3(0.0f, 0.0f, 1.0f);
  }
}

// Merges vertices whose position, normal, UV and colour are bit-identical and
// rewrites the indices. Returns the number of vertices removed. O(V log V).
inline std::size_t weld_vertices(Mesh& mesh) {
  const std::size_t count = mesh.vertex_count();
  std::vector<detail::VertexBits> bits(count);
  for (std::size_t v = 0; v < count; ++v) bits[v] = detail::vertex_bits(mesh, v);
  std::vector<std::uint32_t> order(count);
  std::iota(order.begin(), order.end(), 0u);
  // Ties broken by index, so each run of equal vertices starts with its first occurrence.
  std::sort(order.begin(), order.end(),
            [&](std::uint32_t a, std::uint32_t b) { return bits[a] != bits[b] ? bits[a] < bits[b] : a < b; });
  std::vector<std::uint32_t> representative(count);
  for (std::size_t i = 0; i < count;) {
    std::size_t j = i;
    while (j < count && bits[order[j]] == bits[order[i]]) representative[order[j++]] = order[i];
    i = j;
  }
  // Survivors keep their relative order, so an already welded mesh is unchanged.
  std::vector<std::uint32_t> new_index(count);
  std::vector<std::uint32_t> kept;
  for (std::uint32_t v = 0; v < count; ++v) {
    if (representative[v] == v) {
      new_index[v] = static_cast<std::uint32_t>(kept.size());
      kept.push_back(v);
    }
  }
  const std::size_t removed = count - kept.size();
  if (removed == 0) return 0;
  for (std::uint32_t& index : mesh.indices) index = new_index[representative[index]];
  detail::keep_vertices(mesh.positions, kept);
  detail::keep_vertices(mesh.normals, kept);
  detail::keep_vertices(mesh.uvs, kept);
  detail::keep_vertices(mesh.colors, kept);
  return removed;
}

// Checks the invariants of the struct (attribute sizes, indices in range, finite
// positions); the error names `subject` and the first offending element.
inline Result<void> validate_mesh(const Mesh& mesh, std::string_view subject) {
  const std::size_t vertices = mesh.vertex_count();
  auto attribute_size = [&](std::size_t size, const char* name) -> Result<void> {
    if (size != 0 && size != vertices)
      return make_error(subject, std::to_string(size) + " " + name + " for " + std::to_string(vertices) + " vertices");
    return {};
  };
  if (auto r = attribute_size(mesh.normals.size(), "normals"); !r) return r;
  if (auto r = attribute_size(mesh.uvs.size(), "uvs"); !r) return r;
  if (auto r = attribute_size(mesh.colors.size(), "colors"); !r) return r;
  if (mesh.indices.size() % 3 != 0)
    return make_error(subject, std::to_string(mesh.indices.size()) + " indices is not a whole number of triangles");
  for (std::size_t v = 0; v < vertices; ++v)
    if (!is_finite(mesh.positions[v]))
      return make_error(subject, "vertex " + std::to_string(v) + " has a non-finite coordinate");
  for (std::size_t i = 0; i < mesh.indices.size(); ++i) {
    if (mesh.indices[i] >= vertices)
      return make_error(subject, "triangle " + std::to_string(i / 3) + " refers to vertex " +
                                     std::to_string(mesh.indices[i]) + ", but there are " + std::to_string(vertices) +
                                     " vertices");
  }
  if (!mesh.triangle_materials.empty()) {
    if (mesh.triangle_materials.size() != mesh.triangle_count())
      return make_error(subject, std::to_string(mesh.triangle_materials.size()) + " triangle materials for " +
                                     std::to_string(mesh.triangle_count()) + " triangles");
    for (std::size_t t = 0; t < mesh.triangle_materials.size(); ++t)
      if (mesh.triangle_materials[t] >= mesh.materials.size())
        return make_error(subject, "triangle " + std::to_string(t) + " uses material " +
                                       std::to_string(mesh.triangle_materials[t]) + ", but there are " +
                                       std::to_string(mesh.materials.size()) + " materials");
  }
  return {};
}

}  // namespace ictinus
