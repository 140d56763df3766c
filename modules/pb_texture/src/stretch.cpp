// L2 stretch minimization (Sander, Snyder, Gortler & Hoppe, "Texture Mapping
// Progressive Meshes", SIGGRAPH 2001, §3-4): the chart's stretch is
// sum_T A3d(T) L2(T)^2 over a fixed total UV area (the outline does not move), so
// each vertex can be moved on its own to lower the stretch of its one ring. Each
// pass visits every movable vertex once and line-searches along one direction: a
// random one for interior vertices (the paper's "random search direction"), the
// segment for boundary vertices that are not corners (so the outline keeps its
// straight sides). A step that makes any UV triangle of the ring flipped or
// degenerate has infinite cost and is never taken.
//
// Coarse-to-fine (the paper's §4, "hierarchical algorithm"; also Sander, Gortler,
// Snyder & Hoppe 2002, "Signal-specialized parametrization", §4): the per-vertex
// search moves one vertex at a time, so on a fine mesh a large-scale distortion
// needs very many passes to travel. The chart is first simplified: level l + 1
// removes an independent set of level l's interior vertices, each by a half-edge
// collapse into a neighbour (the shortest 3D edge whose collapse leaves every new
// UV triangle positive in the starting embedding, which therefore stays a valid
// triangulation of the same outline at every level: an independent set's rings
// are disjoint, and a positive fan retiles its ring polygon exactly). Each removed
// vertex remembers its barycentric coordinates in the level l + 1 triangle that
// covers it. The coarsest level is optimized first; going one level finer, each
// removed vertex is put back at its barycentric position in its (now moved)
// triangle, or, where that would flip a triangle of its ring, at the centre of
// the ring's kernel; then that level is optimized.
// The boundary vertices are never removed, so every level has the chart's
// outline. If a vertex cannot be put back validly (its ring has no kernel left)
// or the result is not better than the start, the chart is tried again with
// other random search directions, twice, then falls back to the single-level
// search (4x the passes) from the start.
#include "internal.hpp"

#include <ictinus/core/hash.hpp>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>

namespace ictinus::pb_texture::detail {
namespace {

constexpr double kMinUvArea = 1e-10;   // a ring triangle smaller than this counts as degenerate
constexpr int kMaxLevels = 16;         // simplification levels above the chart itself
constexpr int kCoarsestInterior = 16;  // stop simplifying at this many interior vertices
constexpr int kAttempts = 3;           // coarse-to-fine tries (other directions) before the single-level fallback
constexpr double kMaxOverlap = 1e-7;   // uv_overlap of an embedding, but for rounding

double signed_area(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c) {
  return 0.5 * ((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x));
}

// Incident triangles per vertex (CSR) of a triangle list over n vertices.
struct Rings {
  std::vector<std::uint32_t> begin, ring;
  Rings(const std::vector<std::uint32_t>& tri, std::size_t n) : begin(n + 1, 0), ring(tri.size()) {
    for (std::uint32_t v : tri) ++begin[v + 1];
    for (std::size_t v = 0; v < n; ++v) begin[v + 1] += begin[v];
    std::vector<std::uint32_t> fill(begin.begin(), begin.end() - 1);
    for (std::size_t i = 0; i < tri.size(); ++i) ring[fill[tri[i]]++] = std::uint32_t(i / 3);
  }
};

// What the optimizer of one level needs besides the triangles.
struct ChartFrame {
  std::vector<vec3> q;                 // 3D positions, per local vertex
  std::vector<std::uint8_t> fixed;     // corners
  std::vector<std::uint8_t> boundary;  // on the outline: slides along `slide`
  std::vector<glm::dvec2> slide;       // unit direction of the boundary vertex's straight side
  std::vector<glm::dvec2> from, to;    // the boundary vertex's side: the corners it lies between
  glm::dvec2 low{0.0}, high{0.0};      // the outline's bounding box, which an embedding stays in
  bool inside(const glm::dvec2& p) const { return p.x >= low.x && p.y >= low.y && p.x <= high.x && p.y <= high.y; }
  // Whether vertex v may be at p: inside the outline's box, and a boundary vertex
  // strictly between its side's corners (past one it would bend the outline,
  // which every triangle of its ring can survive).
  bool allowed(std::uint32_t v, const glm::dvec2& p) const {
    if (!inside(p)) return false;
    if (!boundary[v]) return true;
    const glm::dvec2 d = to[v] - from[v];
    const double t = glm::dot(p - from[v], d) / glm::dot(d, d);
    return t > 0.0 && t < 1.0;
  }
};

// True if every triangle of v's ring (in `tri`) is positive with v at p.
bool ring_valid(const std::vector<std::uint32_t>& tri, const Rings& rings, const std::vector<glm::dvec2>& uv,
                std::uint32_t v, const glm::dvec2& p) {
  for (std::uint32_t r = rings.begin[v]; r < rings.begin[v + 1]; ++r) {
    const std::uint32_t* t = &tri[3 * std::size_t(rings.ring[r])];
    glm::dvec2 corner[3];
    for (int k = 0; k < 3; ++k) corner[k] = t[k] == v ? p : uv[t[k]];
    if (!(signed_area(corner[0], corner[1], corner[2]) > kMinUvArea)) return false;
  }
  return true;
}

// The Chebyshev centre of the kernel of v's ring polygon (the point farthest
// inside every half-plane "left of a ring edge"): the 2D linear program
// max d s.t. n_i . p - c_i >= d, solved by trying every vertex of the (p, d)
// polytope (three tight constraints; a ring has few edges). False if the kernel
// is empty (d <= 0).
bool kernel_centre(const std::vector<std::uint32_t>& tri, const Rings& rings, const std::vector<glm::dvec2>& uv,
                   std::uint32_t v, glm::dvec2& centre) {
  struct HalfPlane {
    glm::dvec2 n;
    double c;
  };
  std::vector<HalfPlane> planes;
  for (std::uint32_t r = rings.begin[v]; r < rings.begin[v + 1]; ++r) {
    const std::uint32_t* t = &tri[3 * std::size_t(rings.ring[r])];
    int k = 0;
    while (t[k] != v) ++k;
    const glm::dvec2 a = uv[t[(k + 1) % 3]], b = uv[t[(k + 2) % 3]];  // v, a, b counter-clockwise
    const glm::dvec2 d = b - a;
    const double length = glm::length(d);
    if (!(length > 0.0)) return false;
    const glm::dvec2 n = glm::dvec2(-d.y, d.x) / length;  // inward: left of a -> b
    planes.push_back({n, glm::dot(n, a)});
  }
  double best = 0.0;
  bool found = false;
  const std::size_t m = planes.size();
  for (std::size_t i = 0; i < m; ++i)
    for (std::size_t j = i + 1; j < m; ++j)
      for (std::size_t k = j + 1; k < m; ++k) {
        // n . p - d = c for the three planes: Cramer's rule on [nx ny -1].
        const HalfPlane* h[3] = {&planes[i], &planes[j], &planes[k]};
        const glm::dmat3 a(glm::dvec3(h[0]->n.x, h[1]->n.x, h[2]->n.x), glm::dvec3(h[0]->n.y, h[1]->n.y, h[2]->n.y),
                           glm::dvec3(-1.0));
        const double det = glm::determinant(a);
        if (std::abs(det) < 1e-14) continue;
        const glm::dvec3 x = glm::inverse(a) * glm::dvec3(h[0]->c, h[1]->c, h[2]->c);
        if (!(x.z > best)) continue;
        const glm::dvec2 p(x.x, x.y);
        bool inside = true;
        for (const HalfPlane& q : planes) inside = inside && glm::dot(q.n, p) - q.c >= x.z - 1e-12;
        if (inside) best = x.z, centre = p, found = true;
      }
  return found;
}

// `passes` sweeps of per-vertex line searches over the triangles `tri`.
void line_search(const ChartFrame& frame, const std::vector<std::uint32_t>& tri, std::vector<glm::dvec2>& uv,
                 int passes, std::uint32_t seed) {
  const std::size_t n = uv.size();
  const Rings rings(tri, n);
  // The stretch of v's ring with v at p.
  auto ring_energy = [&](std::uint32_t v, const glm::dvec2& p) {
    double energy = 0.0;
    for (std::uint32_t r = rings.begin[v]; r < rings.begin[v + 1]; ++r) {
      const std::uint32_t* t = &tri[3 * std::size_t(rings.ring[r])];
      vec2 corner[3];
      for (int k = 0; k < 3; ++k) corner[k] = vec2(t[k] == v ? p : uv[t[k]]);
      const StretchTerms s =
          stretch_terms(frame.q[t[0]], frame.q[t[1]], frame.q[t[2]], corner[0], corner[1], corner[2]);
      if (!(s.area_uv > kMinUvArea)) return std::numeric_limits<double>::infinity();
      energy += s.area_3d * s.l2_squared;
    }
    return energy;
  };
  constexpr double kSteps[] = {1.0, -1.0, 0.5, -0.5, 0.25, -0.25, 0.125, -0.125, 0.0625, -0.0625};
  for (int pass = 0; pass < passes; ++pass) {
    for (std::uint32_t v = 0; v < n; ++v) {
      if (frame.fixed[v] || rings.begin[v] == rings.begin[v + 1]) continue;  // a corner, or not in this level
      glm::dvec2 direction;
      if (frame.boundary[v]) {
        direction = frame.slide[v];
      } else {
        const double angle = double(hash32(seed * 0x9e3779b9u ^ hash32(std::uint32_t(pass) * 7919u + v))) *
                             (6.283185307179586 / 4294967296.0);
        direction = glm::dvec2(std::cos(angle), std::sin(angle));
      }
      if (direction == glm::dvec2(0.0)) continue;
      // Step scale: half the mean UV length of v's edges.
      double length = 0.0;
      int edges = 0;
      for (std::uint32_t r = rings.begin[v]; r < rings.begin[v + 1]; ++r) {
        const std::uint32_t* t = &tri[3 * std::size_t(rings.ring[r])];
        for (int k = 0; k < 3; ++k)
          if (t[k] != v) length += glm::length(uv[t[k]] - uv[v]), ++edges;
      }
      if (edges == 0) continue;
      const double h = 0.5 * length / edges;
      double best = ring_energy(v, uv[v]);
      glm::dvec2 best_p = uv[v];
      for (double step : kSteps) {
        const glm::dvec2 p = uv[v] + direction * (step * h);
        // Outside the outline a ring of positive triangles can still be found: a
        // needle, whose neighbours' steps (half their mean edge length) then grow;
        // or a boundary vertex slid past its corner.
        if (!frame.allowed(v, p)) continue;
        const double e = ring_energy(v, p);
        if (e < best) best = e, best_p = p;
      }
      uv[v] = best_p;
    }
  }
}

// One simplification step: the vertex removed, the level l + 1 triangle it lies in
// (in the starting embedding) and its barycentric coordinates there.
struct Removal {
  std::uint32_t vertex;
  std::uint32_t corner[3];
  glm::dvec3 weight;
};

struct Hierarchy {
  std::vector<std::vector<std::uint32_t>> levels;  // levels[0]: the chart's triangles
  std::vector<std::vector<Removal>> removed;       // removed[l]: in level l, not in level l + 1
};

// Simplifies the chart (see the top) in the starting embedding uv0.
Hierarchy build_hierarchy(const ChartFrame& frame, std::vector<std::uint32_t> tri, const std::vector<glm::dvec2>& uv0) {
  const std::size_t n = uv0.size();
  Hierarchy h;
  std::size_t interior = 0;
  for (std::size_t v = 0; v < n; ++v) interior += !frame.boundary[v] && !frame.fixed[v];
  h.levels.push_back(tri);
  std::vector<std::uint8_t> alive(n, 1);
  while (int(h.levels.size()) <= kMaxLevels && interior > std::size_t(kCoarsestInterior)) {
    const Rings rings(tri, n);
    std::vector<std::uint8_t> blocked(n, 0);
    std::vector<std::uint8_t> gone_triangle(tri.size() / 3, 0);
    std::vector<std::uint32_t> added;
    std::vector<Removal> removals;
    std::vector<std::uint32_t> neighbours;
    for (std::uint32_t v = 0; v < n; ++v) {
      if (!alive[v] || blocked[v] || frame.boundary[v] || frame.fixed[v]) continue;
      neighbours.clear();
      for (std::uint32_t r = rings.begin[v]; r < rings.begin[v + 1]; ++r)
        for (int k = 0; k < 3; ++k) {
          const std::uint32_t w = tri[3 * std::size_t(rings.ring[r]) + k];
          if (w != v) neighbours.push_back(w);
        }
      std::sort(neighbours.begin(), neighbours.end());
      neighbours.erase(std::unique(neighbours.begin(), neighbours.end()), neighbours.end());
      // An interior vertex of a disk: its ring is a cycle, as many neighbours as triangles.
      if (neighbours.size() != rings.begin[v + 1] - rings.begin[v] || neighbours.size() < 3) continue;
      std::vector<std::uint32_t> order(neighbours);
      std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
        const float da = glm::length(frame.q[a] - frame.q[v]), db = glm::length(frame.q[b] - frame.q[v]);
        return da < db || (da == db && a < b);
      });
      for (std::uint32_t u : order) {
        std::vector<std::uint32_t> fan;
        int with_u = 0;
        bool valid = true;
        for (std::uint32_t r = rings.begin[v]; r < rings.begin[v + 1] && valid; ++r) {
          const std::uint32_t* t = &tri[3 * std::size_t(rings.ring[r])];
          if (t[0] == u || t[1] == u || t[2] == u) {
            ++with_u;
            continue;
          }
          std::uint32_t c[3] = {t[0], t[1], t[2]};
          for (std::uint32_t& x : c)
            if (x == v) x = u;
          valid = signed_area(uv0[c[0]], uv0[c[1]], uv0[c[2]]) > kMinUvArea;
          fan.insert(fan.end(), c, c + 3);
        }
        if (!valid || with_u != 2) continue;
        // The fan triangle that covers v (largest smallest barycentric coordinate).
        Removal removal{v, {0, 0, 0}, glm::dvec3(0.0)};
        double best = -std::numeric_limits<double>::infinity();
        for (std::size_t i = 0; i < fan.size(); i += 3) {
          const glm::dvec2 a = uv0[fan[i]], b = uv0[fan[i + 1]], c = uv0[fan[i + 2]];
          const double area = signed_area(a, b, c);
          const glm::dvec3 w(signed_area(uv0[v], b, c) / area, signed_area(a, uv0[v], c) / area,
                             signed_area(a, b, uv0[v]) / area);
          const double smallest = std::min({w.x, w.y, w.z});
          if (smallest > best) {
            best = smallest;
            removal = {v, {fan[i], fan[i + 1], fan[i + 2]}, w};
          }
        }
        removals.push_back(removal);
        added.insert(added.end(), fan.begin(), fan.end());
        for (std::uint32_t r = rings.begin[v]; r < rings.begin[v + 1]; ++r) gone_triangle[rings.ring[r]] = 1;
        alive[v] = 0;
        for (std::uint32_t w : neighbours) blocked[w] = 1;
        break;
      }
    }
    // Too little progress (every remaining vertex is stuck): stop here.
    if (removals.size() * 20 < interior) break;
    std::vector<std::uint32_t> next;
    next.reserve(tri.size());
    for (std::size_t t = 0; t < gone_triangle.size(); ++t)
      if (!gone_triangle[t])
        next.insert(next.end(), tri.begin() + 3 * std::ptrdiff_t(t), tri.begin() + 3 * std::ptrdiff_t(t) + 3);
    next.insert(next.end(), added.begin(), added.end());
    tri = std::move(next);
    interior -= removals.size();
    h.removed.push_back(std::move(removals));
    h.levels.push_back(tri);
  }
  return h;
}

// Coarse-to-fine optimization; false if a removed vertex could not be put back
// without flipping a triangle (uv is then garbage).
bool optimize_hierarchically(const ChartFrame& frame, const Hierarchy& h, std::vector<glm::dvec2>& uv, int passes,
                             std::uint32_t seed) {
  const std::size_t n = uv.size();
  for (std::size_t level = h.levels.size(); level-- > 0;) {
    const std::vector<std::uint32_t>& tri = h.levels[level];
    if (level + 1 < h.levels.size()) {
      const Rings rings(tri, n);
      for (const Removal& r : h.removed[level]) {
        const glm::dvec2 at =
            r.weight.x * uv[r.corner[0]] + r.weight.y * uv[r.corner[1]] + r.weight.z * uv[r.corner[2]];
        if (ring_valid(tri, rings, uv, r.vertex, at)) {
          uv[r.vertex] = at;
          continue;
        }
        // Else the centre of the ring's kernel, where it has one.
        glm::dvec2 centre;
        if (!kernel_centre(tri, rings, uv, r.vertex, centre) || !ring_valid(tri, rings, uv, r.vertex, centre))
          return false;
        uv[r.vertex] = centre;
      }
    }
    line_search(frame, tri, uv, passes, seed + std::uint32_t(level) * 0x632be5abu);
  }
  return true;
}

}  // namespace

double uv_overlap(std::span<const std::uint32_t> tri, std::span<const glm::dvec2> uv,
                  std::span<const std::uint32_t> loop) {
  double covered = 0.0, outline = 0.0;
  for (std::size_t i = 0; i + 2 < tri.size(); i += 3)
    covered += std::abs(signed_area(uv[tri[i]], uv[tri[i + 1]], uv[tri[i + 2]]));
  for (std::size_t j = 0; j < loop.size(); ++j) {  // the shoelace formula
    const glm::dvec2 a = uv[loop[j]], b = uv[loop[(j + 1) % loop.size()]];
    outline += 0.5 * (a.x * b.y - a.y * b.x);
  }
  return outline > 0.0 ? (covered - outline) / outline : std::numeric_limits<double>::infinity();
}

void optimize_stretch(const Mesh& mesh, Chart& chart, int passes, bool hierarchical, std::uint32_t seed) {
  const std::size_t n = chart.vertices.size();
  std::vector<std::uint32_t> tri(3 * chart.triangles.size());
  for (std::size_t i = 0; i < chart.triangles.size(); ++i)
    for (int k = 0; k < 3; ++k) tri[3 * i + k] = chart.local(mesh.indices[3 * chart.triangles[i] + k]);
  auto chart_stretch = [&] {
    std::vector<vec2> corner_uvs(tri.size());
    for (std::size_t i = 0; i < tri.size(); ++i) corner_uvs[i] = chart.uvs[tri[i]];
    return l2_stretch(mesh, chart.triangles, corner_uvs);
  };
  chart.stretch_initial = chart_stretch();
  chart.stretch = chart.stretch_initial;
  chart.levels = 1;
  if (passes <= 0) return;

  // Movable vertices and, for boundary ones, their segment's direction.
  ChartFrame frame;
  frame.fixed.assign(n, 0);
  frame.boundary.assign(n, 0);
  frame.slide.assign(n, glm::dvec2(0.0));
  for (std::uint32_t v : chart.corners) frame.fixed[chart.local(v)] = 1;
  const std::size_t m = chart.boundary.size();
  std::vector<std::uint32_t> loop(m);  // the boundary loop in local ids
  for (std::size_t j = 0; j < m; ++j) loop[j] = chart.local(chart.boundary[j]);
  for (std::size_t j = 0; j < m; ++j) {
    const std::uint32_t v = loop[j];
    frame.boundary[v] = 1;
    const glm::dvec2 d = glm::dvec2(chart.uvs[loop[(j + 1) % m]]) - glm::dvec2(chart.uvs[loop[(j + m - 1) % m]]);
    const double length = glm::length(d);
    frame.slide[v] = length > 0.0 ? d / length : glm::dvec2(0.0);
  }
  frame.q.resize(n);
  for (std::size_t v = 0; v < n; ++v) frame.q[v] = mesh.positions[chart.vertices[v]];
  // Each boundary vertex's side: the corners before and after it along the loop.
  frame.from.assign(n, glm::dvec2(0.0));
  frame.to.assign(n, glm::dvec2(0.0));
  std::vector<std::size_t> corner_positions;
  for (std::size_t j = 0; j < m; ++j)
    if (frame.fixed[loop[j]]) corner_positions.push_back(j);
  if (!corner_positions.empty())
    for (std::size_t j = 0; j < m; ++j) {
      auto after = std::upper_bound(corner_positions.begin(), corner_positions.end(), j);
      const std::size_t next = after == corner_positions.end() ? corner_positions.front() : *after;
      const std::size_t previous = after == corner_positions.begin() ? corner_positions.back() : *std::prev(after);
      frame.from[loop[j]] = glm::dvec2(chart.uvs[loop[previous]]);
      frame.to[loop[j]] = glm::dvec2(chart.uvs[loop[next]]);
    }
  frame.low = frame.high = glm::dvec2(chart.uvs[loop.front()]);
  for (std::uint32_t b : loop) {
    frame.low = glm::min(frame.low, glm::dvec2(chart.uvs[b]));
    frame.high = glm::max(frame.high, glm::dvec2(chart.uvs[b]));
  }

  std::vector<glm::dvec2> uv0(n);
  for (std::size_t v = 0; v < n; ++v) uv0[v] = glm::dvec2(chart.uvs[v]);
  // The float UVs of `uv` if they are valid in float (they are unless a triangle
  // was within rounding of degenerate) and lower the stretch; false otherwise.
  const std::vector<vec2> start = chart.uvs;
  auto accept = [&](const std::vector<glm::dvec2>& result) {
    // Every ring positive does not make an embedding: a ring may wind around its
    // vertex twice, and the chart then folds over itself, or a vertex leaves the
    // outline on a needle (two charts of a 100M-triangle scan had one 128 and 637
    // chart widths outside).
    for (std::uint32_t v = 0; v < n; ++v)
      if (!frame.fixed[v] && !frame.allowed(v, result[v])) return false;
    if (uv_overlap(tri, result, loop) > kMaxOverlap) return false;
    for (std::size_t v = 0; v < n; ++v)
      if (!frame.fixed[v]) chart.uvs[v] = vec2(result[v]);
    const double after = chart_stretch();
    if (after <= chart.stretch_initial) {
      chart.stretch = after;
      return true;
    }
    chart.uvs = start;
    return false;
  };
  if (hierarchical) {
    const Hierarchy h = build_hierarchy(frame, tri, uv0);
    // A ring left without a kernel depends on the random search directions: two
    // more tries with other directions before the single-level fallback.
    for (int attempt = 0; attempt < kAttempts; ++attempt) {
      std::vector<glm::dvec2> uv = uv0;
      if (optimize_hierarchically(frame, h, uv, passes, seed ^ (0x5bd1e995u * std::uint32_t(attempt))) && accept(uv)) {
        chart.levels = int(h.levels.size());
        return;
      }
    }
  }
  // Single level (also the fallback of a hierarchy that could not be refined validly).
  std::vector<glm::dvec2> uv = uv0;
  line_search(frame, tri, uv, hierarchical ? 4 * passes : passes, seed);
  accept(uv);
}

}  // namespace ictinus::pb_texture::detail
