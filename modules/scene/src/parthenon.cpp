// The procedural Parthenon (see include/ictinus/scene/parthenon.hpp).
//
// Every part is one of three parametric primitives, tessellated at one target edge
// length h so triangle density is uniform over the temple:
//   polygon tube  a rectangle or an isosceles triangle swept along a straight axis,
//                 closed by two caps whose border is the ring itself: grid caps for
//                 boxes (steps, walls, beams, slabs, blocks), rows parallel to the
//                 base joined by zipper strips for the gables (tympana); the grooved
//                 triglyphs are star-shaped polygons with concentric caps;
//   fluted tube   a circle with 20 Doric flutes (parabolic grooves meeting at sharp
//                 arrises) whose radius varies along the axis (entasis, echinus),
//                 closed by concentric caps (columns, fallen drums);
//   heightfield   the rock, an open grid.
// Each primitive's triangle count is a closed formula of h, so the budget is met by
// bisecting h over a counting pass before anything is allocated; the generating pass
// then writes straight into the reserved output arrays.
//
// Per part, after the base surface is emitted: the temple parts are bent by the
// stylobate curvature, vertices are displaced along the part's base normals by
// fractal noise (weathering) and, near the part's edges, by noise-gated inward chips;
// then normals are recomputed from the weathered surface and colours assigned.
#include <ictinus/scene/parthenon.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace ictinus::scene {

const char* to_string(PartKind kind) {
  switch (kind) {
    case PartKind::kStep:
      return "step";
    case PartKind::kColumn:
      return "column";
    case PartKind::kCapital:
      return "capital";
    case PartKind::kArchitrave:
      return "architrave";
    case PartKind::kFrieze:
      return "frieze";
    case PartKind::kTriglyph:
      return "triglyph";
    case PartKind::kCornice:
      return "cornice";
    case PartKind::kPediment:
      return "pediment";
    case PartKind::kCella:
      return "cella";
    case PartKind::kRoof:
      return "roof";
    case PartKind::kRuin:
      return "ruin";
    case PartKind::kTerrain:
      return "terrain";
  }
  return "?";
}

namespace {

using D = ParthenonDimensions;

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kChipWidth = 0.15f;  // how far from an edge chips reach (m)
constexpr float kTread = 0.70f;      // the depth of each step's tread (m)

// Column profile (m): shaft with entasis, echinus, abacus.
constexpr float kShaftHeight = 9.50f;
constexpr float kEchinusTop = 10.10f;  // the abacus sits from here to kColumnHeight
constexpr float kLowerRadius = 0.5f * D::kColumnLowerDiameter;
constexpr float kUpperRadius = 0.76f;    // top of the shaft
constexpr float kEntasis = 0.018f;       // the shaft's bulge over the straight taper (Parthenon: ~1.75 cm)
constexpr float kEchinusRadius = 1.00f;  // top of the echinus
constexpr float kFluteDepth = 0.045f;
constexpr float kAbacusSize = 2.05f;

// Column centres: corner columns inset 1.2 m from the stylobate's edges.
constexpr float kColumnX = 0.5f * D::kStylobateWidth - 1.2f;
constexpr float kColumnZ = 0.5f * D::kStylobateLength - 1.2f;

// Entablature levels (m above the stylobate's corners).
constexpr float kArchitraveTop = D::kColumnHeight + 1.35f;
constexpr float kFriezeTop = kArchitraveTop + 1.35f;
constexpr float kCorniceTop = kFriezeTop + 0.60f;
constexpr float kBeamWidth = 1.75f;
constexpr float kCorniceOut = 0.5f * D::kStylobateWidth + 0.35f;  // outer face of the cornice (x)
constexpr float kPedimentHeight = 4.10f;

// splitmix64: the layout's and the jitter's random numbers.
struct Random {
  std::uint64_t state;
  explicit Random(std::uint64_t seed) : state(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  float uniform() { return float(next() >> 40) / float(1ull << 24); }  // [0, 1)
  float range(float a, float b) { return a + (b - a) * uniform(); }
};

// A right-handed frame: u x v = w. Profiles live in (u, v), sweeps go along w.
struct Frame {
  vec3 origin{0.0f}, u{1, 0, 0}, v{0, 1, 0}, w{0, 0, 1};
  vec3 at(float pu, float pv, float pw) const { return origin + u * pu + v * pv + w * pw; }
};

// Axis-aligned box frame: profile (x, y), sweep along z from the box's back face.
Frame box_frame(const vec3& center, const vec3& size) {
  return Frame{center - vec3(0, 0, 0.5f * size.z), {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
}

// Rotation by yaw about y then pitch about the rotated x: a right-handed frame.
Frame rotated_frame(const vec3& center, float yaw, float pitch, float roll, float length) {
  const glm::mat4 r = glm::rotate(glm::rotate(glm::rotate(glm::mat4(1.0f), yaw, vec3(0, 1, 0)), pitch, vec3(1, 0, 0)),
                                  roll, vec3(0, 0, 1));
  Frame f;
  f.u = vec3(r[0]);
  f.v = vec3(r[1]);
  f.w = vec3(r[2]);
  f.origin = center - f.w * (0.5f * length);
  return f;
}

std::size_t segments(float length, float h, std::size_t minimum = 1) {
  const double n = std::ceil(double(length) / double(h) - 1e-4);
  return std::max<std::size_t>(minimum, n > 1e12 ? std::size_t(1e12) : static_cast<std::size_t>(n));
}

float smoothstep(float e0, float e1, float x) {
  const float t = std::clamp((x - e0) / (e1 - e0), 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

// Emits (or, when counting, only counts) the scene's parts.
class Builder {
 public:
  Builder(const ParthenonOptions& options, float h, Mesh* mesh, std::vector<ScenePart>* parts, const Reporter* reporter,
          std::size_t planned_triangles)
      : options_(options), h_(h), mesh_(mesh), parts_(parts), reporter_(reporter), planned_(planned_triangles) {}

  float h() const { return h_; }
  std::size_t vertices() const { return vertices_; }
  std::size_t triangles() const { return triangles_; }
  bool counting() const { return mesh_ == nullptr; }

  // Rectangular box with grid caps, `size` along the frame's (u, v, w).
  void box(const std::string& name, PartKind kind, const Frame& f, const vec3& size) {
    begin(name, kind);
    const float a = size.x, b = size.y, length = size.z;
    const std::size_t na = segments(a, h_), nb = segments(b, h_), rows = segments(length, h_);
    const std::size_t ring = 2 * (na + nb);
    count(ring * (rows + 1) + 2 * (na - 1) * (nb - 1), 2 * ring * rows + 4 * na * nb);
    if (!counting()) {
      // Ring samples, counter-clockwise in (u, v) from the corner (-a/2, -b/2).
      std::vector<vec2> points(ring);
      std::vector<float> corner_distance(ring);
      for (std::size_t i = 0; i < na; ++i) {
        points[i] = {-0.5f * a + a * float(i) / float(na), -0.5f * b};
        points[na + nb + i] = {0.5f * a - a * float(i) / float(na), 0.5f * b};
        corner_distance[i] = corner_distance[na + nb + i] = std::min(float(i), float(na - i)) * a / float(na);
      }
      for (std::size_t j = 0; j < nb; ++j) {
        points[na + j] = {0.5f * a, -0.5f * b + b * float(j) / float(nb)};
        points[2 * na + nb + j] = {-0.5f * a, 0.5f * b - b * float(j) / float(nb)};
        corner_distance[na + j] = corner_distance[2 * na + nb + j] = std::min(float(j), float(nb - j)) * b / float(nb);
      }
      const std::uint32_t base = sides(f, points, corner_distance, length, rows);
      // Grid caps: (na + 1) x (nb + 1) grids whose border vertices are the ring's.
      for (int end = 0; end < 2; ++end) {
        const float w = end ? length : 0.0f;
        const std::uint32_t ring_start = base + std::uint32_t(end ? rows * ring : 0);
        const std::uint32_t interior = vertex_count();
        for (std::size_t j = 1; j < nb; ++j)
          for (std::size_t i = 1; i < na; ++i) {
            const float du = std::min(float(i), float(na - i)) * a / float(na);
            const float dv = std::min(float(j), float(nb - j)) * b / float(nb);
            vertex(f.at(-0.5f * a + a * float(i) / float(na), -0.5f * b + b * float(j) / float(nb), w),
                   std::min(du, dv));
          }
        auto index = [&](std::size_t i, std::size_t j) -> std::uint32_t {
          if (j == 0 && i < na) return ring_start + std::uint32_t(i);
          if (i == na && j < nb) return ring_start + std::uint32_t(na + j);
          if (j == nb && i > 0) return ring_start + std::uint32_t(na + nb + (na - i));
          if (i == 0 && j > 0) return ring_start + std::uint32_t((2 * na + nb + (nb - j)) % ring);
          return interior + std::uint32_t((j - 1) * (na - 1) + (i - 1));
        };
        for (std::size_t j = 0; j < nb; ++j)
          for (std::size_t i = 0; i < na; ++i) {
            const std::uint32_t p00 = index(i, j), p10 = index(i + 1, j), p11 = index(i + 1, j + 1),
                                p01 = index(i, j + 1);
            quad(p00, p10, p11, p01, /*flip=*/end == 0);  // the top faces +w, the bottom -w
          }
      }
    }
    end();
  }

  // An isosceles triangle (base from (-half, 0) to (half, 0), apex (0, height) in
  // (u, v)) swept `length` along w: a gable. The caps are rows parallel to the base
  // at the heights of the slope samples, each with about the base's density, joined
  // by zipper strips, so the triangles of the gable faces stay near the target size
  // up to the apex.
  void gable(const std::string& name, PartKind kind, const Frame& f, float half, float height, float length) {
    begin(name, kind);
    // The slopes are sampled at the rows' height spacing (~h): for a low gable their
    // segments are longer than h, on the top faces the raking cornices cover.
    const std::size_t nb = segments(2.0f * half, h_), ns = segments(height, h_), rows = segments(length, h_);
    const std::size_t ring = nb + 2 * ns;
    std::vector<std::size_t> row_segments(ns + 1, 0);  // per cap row; the apex row has none
    std::size_t cap_vertices = 0, cap_triangles = 0;
    for (std::size_t k = 0; k < ns; ++k) {
      row_segments[k] = std::max<std::size_t>(1, std::size_t(std::lround(double(nb) * double(ns - k) / double(ns))));
      if (k > 0) cap_vertices += row_segments[k] - 1;
    }
    for (std::size_t k = 0; k < ns; ++k) cap_triangles += row_segments[k] + row_segments[k + 1];
    count(ring * (rows + 1) + 2 * cap_vertices, 2 * ring * rows + 2 * cap_triangles);
    if (counting()) return end();
    // Ring: the base left to right, the north slope up, the south slope down.
    const vec2 left(-half, 0.0f), right(half, 0.0f), apex(0.0f, height);
    std::vector<vec2> points;
    std::vector<float> corner_distance;
    auto add_side = [&](vec2 a, vec2 b, std::size_t n) {
      for (std::size_t i = 0; i < n; ++i) {
        const float t = float(i) / float(n);
        points.push_back(a + (b - a) * t);
        corner_distance.push_back(std::min(t, 1.0f - t) * glm::length(b - a));
      }
    };
    add_side(left, right, nb);
    add_side(right, apex, ns);
    add_side(apex, left, ns);
    const std::uint32_t base = sides(f, points, corner_distance, length, rows);
    // Distance of a cap point to the triangle's outline (for the chips).
    const vec2 n_right = glm::normalize(vec2(height, half)), n_left = glm::normalize(vec2(-height, half));
    auto outline_distance = [&](vec2 p) {
      return std::min({p.y, glm::dot(right - p, n_right), glm::dot(left - p, n_left)});
    };
    for (int end_index = 0; end_index < 2; ++end_index) {
      const float w = end_index ? length : 0.0f;
      const std::uint32_t ring_start = base + std::uint32_t(end_index ? rows * ring : 0);
      // Row k: its ends on the slopes (ring vertices), its interior points new.
      std::vector<std::vector<std::uint32_t>> row(ns + 1);
      for (std::size_t k = 0; k <= ns; ++k) {
        if (k == ns) {
          row[k] = {ring_start + std::uint32_t(nb + ns)};
          continue;
        }
        const std::uint32_t l = ring_start + std::uint32_t((nb + 2 * ns - k) % ring),
                            r = ring_start + std::uint32_t(nb + k);
        row[k].push_back(l);
        for (std::size_t i = 1; i < row_segments[k]; ++i) {
          if (k == 0) {
            row[k].push_back(ring_start + std::uint32_t(i));
            continue;
          }
          const float t = float(i) / float(row_segments[k]), y = height * float(k) / float(ns);
          const float x_half = half * (1.0f - float(k) / float(ns));
          const vec2 p(-x_half + 2.0f * x_half * t, y);
          row[k].push_back(vertex_count());
          vertex(f.at(p.x, p.y, w), outline_distance(p));
        }
        row[k].push_back(r);
      }
      for (std::size_t k = 0; k < ns; ++k) {
        const auto& lower = row[k];
        const auto& upper = row[k + 1];
        const std::size_t a = lower.size() - 1, b = upper.size() - 1;
        std::size_t i = 0, j = 0;
        while (i < a || j < b) {
          // Advance on the row whose next point comes first along the rows.
          const bool along_lower = j == b || (i < a && double(i + 1) * double(b) < double(j + 1) * double(a));
          const bool top = end_index == 1;
          if (along_lower) {
            top ? triangle(lower[i], lower[i + 1], upper[j]) : triangle(lower[i], upper[j], lower[i + 1]);
            ++i;
          } else {
            top ? triangle(lower[i], upper[j + 1], upper[j]) : triangle(lower[i], upper[j], upper[j + 1]);
            ++j;
          }
        }
      }
    }
    end();
  }

  // A polygon, counter-clockwise in (u, v) and star-shaped about `center` (every
  // edge's line leaves `center` on its inner side), swept `length` along w and
  // closed by concentric rings shrinking to `center`.
  void star_prism(const std::string& name, PartKind kind, const Frame& f, const std::vector<vec2>& corners, vec2 center,
                  float length) {
    begin(name, kind);
    std::vector<std::size_t> per_side(corners.size());
    std::size_t ring = 0;
    float reach = kInf;  // the centre's distance to the nearest edge line
    for (std::size_t c = 0; c < corners.size(); ++c) {
      const vec2 a = corners[c], e = corners[(c + 1) % corners.size()] - a;
      per_side[c] = segments(glm::length(e), h_);
      ring += per_side[c];
      reach = std::min(reach, (e.x * (center.y - a.y) - e.y * (center.x - a.x)) / glm::length(e));
    }
    const std::size_t rows = segments(length, h_), rings = segments(reach, h_);
    count(ring * (rows + 1) + 2 * (ring * (rings - 1) + 1), 2 * ring * rows + 2 * (2 * ring * (rings - 1) + ring));
    if (counting()) return end();
    std::vector<vec2> points;
    std::vector<float> corner_distance;
    for (std::size_t c = 0; c < corners.size(); ++c) {
      const vec2 a = corners[c], e = corners[(c + 1) % corners.size()] - a;
      for (std::size_t i = 0; i < per_side[c]; ++i) {
        const float t = float(i) / float(per_side[c]);
        points.push_back(a + e * t);
        corner_distance.push_back(std::min(t, 1.0f - t) * glm::length(e));
      }
    }
    const std::uint32_t base = sides(f, points, corner_distance, length, rows);
    for (int end_index = 0; end_index < 2; ++end_index) {
      const float w = end_index ? length : 0.0f;
      concentric_cap(base + std::uint32_t(end_index ? rows * ring : 0), ring, rings, end_index == 1, reach,
                     [&](std::size_t s, float scale) {
                       const vec2 p = center + (points[s] - center) * scale;
                       return f.at(p.x, p.y, w);
                     });
    }
    end();
  }

  // A fluted circular tube along w: radius(w) -> (radius at the arrises, flute depth).
  template <typename RadiusFn>
  void fluted(const std::string& name, PartKind kind, const Frame& f, float length, float max_radius, RadiusFn radius) {
    begin(name, kind);
    const std::size_t ring =
        D::kFlutes * segments(2.0f * kPi * max_radius / float(D::kFlutes), h_, 3);  // >= 3 per flute
    const std::size_t rows = segments(length, h_, 4);
    const std::size_t rings = std::min<std::size_t>(segments(max_radius, h_), 64);
    count(ring * (rows + 1) + 2 * (ring * (rings - 1) + 1), 2 * ring * rows + 2 * (2 * ring * (rings - 1) + ring));
    if (!counting()) {
      std::vector<vec2> directions(ring);
      std::vector<float> groove(ring);
      for (std::size_t s = 0; s < ring; ++s) {
        const float theta = 2.0f * kPi * float(s) / float(ring);
        directions[s] = {std::cos(theta), std::sin(theta)};
        const float phase = std::fmod(float(s) * float(D::kFlutes) / float(ring), 1.0f);  // 0 at an arris
        groove[s] = 1.0f - (2.0f * phase - 1.0f) * (2.0f * phase - 1.0f);                 // parabolic flute
      }
      const std::uint32_t base = vertex_count();
      for (std::size_t r = 0; r <= rows; ++r) {
        const float w = length * float(r) / float(rows);
        const vec2 rd = radius(w);
        const float edge = std::min(w, length - w);
        for (std::size_t s = 0; s < ring; ++s) {
          const vec2 p = directions[s] * (rd.x - rd.y * groove[s]);
          vertex(f.at(p.x, p.y, w), edge);
        }
      }
      side_triangles(base, ring, rows);
      for (int end = 0; end < 2; ++end) {
        const float w = end ? length : 0.0f;
        const vec2 rd = radius(w);
        concentric_cap(base + std::uint32_t(end ? rows * ring : 0), ring, rings, end == 1, rd.x,
                       [&](std::size_t s, float scale) {
                         const vec2 p = directions[s] * ((rd.x - rd.y * groove[s]) * scale);
                         return f.at(p.x, p.y, w);
                       });
      }
    }
    end();
  }

  // Open heightfield over [x0, x1] x [z0, z1] with grid spacing about `spacing`,
  // triangles facing +y.
  template <typename HeightFn>
  void heightfield(const std::string& name, PartKind kind, vec2 lo, vec2 hi, float spacing, HeightFn height) {
    begin(name, kind);
    const std::size_t nx = segments(hi.x - lo.x, spacing, 16), nz = segments(hi.y - lo.y, spacing, 16);
    count((nx + 1) * (nz + 1), 2 * nx * nz);
    if (!counting()) {
      const std::uint32_t base = vertex_count();
      for (std::size_t j = 0; j <= nz; ++j)
        for (std::size_t i = 0; i <= nx; ++i) {
          const float x = lo.x + (hi.x - lo.x) * float(i) / float(nx), z = lo.y + (hi.y - lo.y) * float(j) / float(nz);
          vertex({x, height(x, z), z}, kInf);
        }
      const auto stride = std::uint32_t(nx + 1);
      for (std::size_t j = 0; j < nz; ++j)
        for (std::size_t i = 0; i < nx; ++i) {
          const std::uint32_t p = base + std::uint32_t(j) * stride + std::uint32_t(i);
          // Counter-clockwise seen from +y: (x, z) -> (x, z + 1) -> (x + 1, z + 1).
          quad(p, p + stride, p + stride + 1, p + 1, false);
        }
    }
    end();
  }

 private:
  void begin(const std::string& name, PartKind kind) {
    if (counting()) return;
    current_ = ScenePart{name, kind, vertex_count(), 0, mesh_->triangle_count(), 0, {}, kind != PartKind::kTerrain};
    edge_.clear();
  }

  void count(std::size_t vertices, std::size_t triangles) {
    vertices_ += vertices;
    triangles_ += triangles;
  }

  std::uint32_t vertex_count() const { return static_cast<std::uint32_t>(mesh_->positions.size()); }

  // Bends temple parts with the stylobate curvature: rise * (1 - (u^2 + v^2) / 2)
  // over the stylobate's normalized coordinates, 0 at its corners, `rise` at its centre.
  bool curved(PartKind kind) const { return kind != PartKind::kRuin && kind != PartKind::kTerrain; }

  void vertex(vec3 p, float edge_distance) {
    if (curved(current_.kind)) {
      const float u = std::clamp(2.0f * p.x / D::kStylobateWidth, -1.0f, 1.0f);
      const float v = std::clamp(2.0f * p.z / D::kStylobateLength, -1.0f, 1.0f);
      p.y += options_.curvature_rise * (1.0f - 0.5f * (u * u + v * v));
    }
    mesh_->positions.push_back(p);
    edge_.push_back(edge_distance);
  }

  void triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    mesh_->indices.push_back(a);
    mesh_->indices.push_back(b);
    mesh_->indices.push_back(c);
  }

  // Two triangles a b c, a c d (counter-clockwise a -> b -> c -> d), or the reverse.
  void quad(std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d, bool flip) {
    if (flip) {
      triangle(a, c, b);
      triangle(a, d, c);
    } else {
      triangle(a, b, c);
      triangle(a, c, d);
    }
  }

  // The side of a polygon tube: rows + 1 rings of the profile points.
  std::uint32_t sides(const Frame& f, const std::vector<vec2>& points, const std::vector<float>& corner_distance,
                      float length, std::size_t rows) {
    const std::uint32_t base = vertex_count();
    for (std::size_t r = 0; r <= rows; ++r) {
      const float w = length * float(r) / float(rows);
      const float end_distance = std::min(w, length - w);
      for (std::size_t s = 0; s < points.size(); ++s)
        vertex(f.at(points[s].x, points[s].y, w), std::min(end_distance, corner_distance[s]));
    }
    side_triangles(base, points.size(), rows);
    return base;
  }

  // For a ring counter-clockwise in (u, v) and rows going along +w, (r, s) ->
  // (r, s + 1) -> (r + 1, s + 1) faces outward.
  void side_triangles(std::uint32_t base, std::size_t ring, std::size_t rows) {
    for (std::size_t r = 0; r < rows; ++r)
      for (std::size_t s = 0; s < ring; ++s) {
        const std::size_t s1 = (s + 1) % ring;
        const auto a = std::uint32_t(base + r * ring + s), b = std::uint32_t(base + r * ring + s1);
        const auto c = std::uint32_t(base + (r + 1) * ring + s1), d = std::uint32_t(base + (r + 1) * ring + s);
        quad(a, b, c, d, false);
      }
  }

  // Rings 1 .. rings - 1 at scale 1 - k / rings, then the centre; `top` faces +w.
  template <typename PointFn>
  void concentric_cap(std::uint32_t outer, std::size_t ring, std::size_t rings, bool top, float radius, PointFn point) {
    const std::uint32_t first = vertex_count();
    for (std::size_t k = 1; k < rings; ++k) {
      const float scale = 1.0f - float(k) / float(rings);
      for (std::size_t s = 0; s < ring; ++s) vertex(point(s, scale), radius * float(k) / float(rings));
    }
    const std::uint32_t center = vertex_count();
    vertex(point(0, 0.0f), radius);
    auto at = [&](std::size_t k, std::size_t s) {
      return k == 0 ? outer + std::uint32_t(s % ring) : first + std::uint32_t((k - 1) * ring + s % ring);
    };
    for (std::size_t k = 0; k + 1 < rings; ++k)
      for (std::size_t s = 0; s < ring; ++s) quad(at(k, s), at(k, s + 1), at(k + 1, s + 1), at(k + 1, s), !top);
    for (std::size_t s = 0; s < ring; ++s) {
      if (top)
        triangle(at(rings - 1, s), at(rings - 1, s + 1), center);
      else
        triangle(at(rings - 1, s + 1), at(rings - 1, s), center);
    }
  }

  // Area-weighted normals of the part's triangles into mesh.normals.
  void part_normals() {
    const std::size_t v0 = current_.first_vertex, v1 = mesh_->positions.size();
    auto& normals = mesh_->normals;
    const auto& positions = mesh_->positions;
    normals.resize(v1);
    std::fill(normals.begin() + std::ptrdiff_t(v0), normals.end(), vec3(0.0f));
    for (std::size_t i = 3 * current_.first_triangle; i < mesh_->indices.size(); i += 3) {
      const std::uint32_t a = mesh_->indices[i], b = mesh_->indices[i + 1], c = mesh_->indices[i + 2];
      const vec3 n = glm::cross(positions[b] - positions[a], positions[c] - positions[a]);
      normals[a] += n;
      normals[b] += n;
      normals[c] += n;
    }
    for (std::size_t v = v0; v < v1; ++v) {
      const float length = glm::length(normals[v]);
      normals[v] = length > 0.0f ? normals[v] / length : vec3(0.0f, 1.0f, 0.0f);
    }
  }

  void end() {
    if (counting()) return;
    const std::size_t v0 = current_.first_vertex, v1 = mesh_->positions.size();
    const bool terrain = current_.kind == PartKind::kTerrain;
    if (!terrain) {
      part_normals();
      const std::uint32_t seed = options_.seed, chip_seed = options_.seed ^ 0xc41b5eedu;
      for (std::size_t v = v0; v < v1; ++v) {
        vec3& p = mesh_->positions[v];
        float d = options_.weathering * fractal_noise(p * 2.5f, 5, seed);
        const float e = edge_[v - v0];
        if (e < kChipWidth && options_.chipping > 0.0f) {
          const float near = (1.0f - e / kChipWidth) * (1.0f - e / kChipWidth);
          d -= options_.chipping * near * smoothstep(0.05f, 0.45f, fractal_noise(p * 3.0f, 3, chip_seed));
        }
        p += mesh_->normals[v] * d;
      }
    }
    part_normals();
    if (options_.colors) {
      mesh_->colors.resize(v1);
      for (std::size_t v = v0; v < v1; ++v) {
        const vec3& p = mesh_->positions[v];
        mesh_->colors[v] = vec4(terrain ? acropolis_rock(p) : parthenon_marble(p), 1.0f);
      }
    }
    current_.vertex_count = v1 - v0;
    current_.triangle_count = mesh_->triangle_count() - current_.first_triangle;
    for (std::size_t v = v0; v < v1; ++v) current_.bounds.expand(mesh_->positions[v]);
    parts_->push_back(current_);
    if (reporter_ && planned_ > 0)
      reporter_->report("generating parthenon",
                        std::min(1.0f, float(double(mesh_->triangle_count()) / double(planned_))));
  }

  const ParthenonOptions& options_;
  float h_;
  Mesh* mesh_;
  std::vector<ScenePart>* parts_;
  const Reporter* reporter_;
  std::size_t planned_;
  std::size_t vertices_ = 0, triangles_ = 0;
  ScenePart current_;
  std::vector<float> edge_;  // per vertex of the current part: distance to its nearest edge (m)
};

// The column's radius at the arrises and its flute depth at height w.
vec2 column_radius(float w) {
  if (w <= kShaftHeight) {
    const float t = w / kShaftHeight;
    const float r = kLowerRadius + (kUpperRadius - kLowerRadius) * t + kEntasis * std::sin(kPi * t);
    return {r, kFluteDepth * (1.0f - smoothstep(kShaftHeight - 0.25f, kShaftHeight, w))};
  }
  const float s = std::min((w - kShaftHeight) / (kEchinusTop - kShaftHeight), 1.0f);
  return {kUpperRadius + (kEchinusRadius - kUpperRadius) * std::sin(0.5f * kPi * s), 0.0f};
}

// Heights of the rock: a rough plateau, flat under the temple, falling in cliffs
// at a noisy oval outline.
float rock_height(float x, float z, std::uint32_t seed) {
  const float footprint =
      std::max(std::fabs(x) - (0.5f * D::kStylobateWidth + 3.0f), std::fabs(z) - (0.5f * D::kStylobateLength + 3.0f));
  const float flat = smoothstep(0.0f, 14.0f, footprint);  // 0 under and next to the temple
  const float plateau = -1.50f + flat * (0.9f * fractal_noise(vec3(x, 0.0f, z) * 0.02f, 4, seed + 11) - 0.1f +
                                         0.08f * fractal_noise(vec3(x, 0.0f, z) * 0.5f, 3, seed + 12));
  const float angle = std::atan2(z, x);
  const float outline = 1.0f + 0.12f * fractal_noise(vec3(std::cos(angle), std::sin(angle), 0.0f) * 2.5f, 5, seed + 13);
  const float rho = std::sqrt((x / 72.0f) * (x / 72.0f) + (z / 118.0f) * (z / 118.0f)) / outline;
  // A jagged rim, gullies down the cliff face, scree and hummocks at its foot.
  const float cliff = smoothstep(1.0f, 1.10f, rho + 0.03f * fractal_noise(vec3(x, 0.0f, z) * 0.12f, 3, seed + 15));
  const float face = 4.0f * cliff * (1.0f - cliff);
  const float gullies = 7.0f * face * fractal_noise(vec3(x, 0.0f, z) * 0.09f, 4, seed + 14);
  const float foot = cliff * 4.0f * fractal_noise(vec3(x, 0.0f, z) * 0.03f, 4, seed + 16);
  return plateau - cliff * 42.0f + gullies + foot;
}

constexpr vec2 kRockLo{-95.0f, -150.0f}, kRockHi{95.0f, 150.0f};

void build_scene(Builder& b, const ParthenonOptions& options) {
  // Crepidoma: three stacked steps, the top one the stylobate (a full slab). The
  // lower steps are rectangular frames (four beams reaching 1 m under the step above),
  // so no budget goes to the hidden tops of solid steps.
  for (int k = 0; k < D::kStepCount; ++k) {
    const float grow = 2.0f * kTread * float(D::kStepCount - 1 - k);
    const float top = -D::kStepHeight * float(D::kStepCount - 1 - k), y = top - 0.5f * D::kStepHeight;
    const float width = D::kStylobateWidth + grow, length = D::kStylobateLength + grow;
    const std::string name = "step " + std::to_string(k + 1);
    if (k == D::kStepCount - 1) {
      const vec3 size(width, D::kStepHeight, length);
      b.box(name, PartKind::kStep, box_frame({0, y, 0}, size), size);
      continue;
    }
    const float beam = kTread + 1.0f;
    for (int side = -1; side <= 1; side += 2) {
      const vec3 long_size(beam, D::kStepHeight, length);
      b.box(name + (side < 0 ? " south" : " north"), PartKind::kStep,
            box_frame({float(side) * 0.5f * (width - beam), y, 0}, long_size), long_size);
      const vec3 end_size(width - 2.0f * beam, D::kStepHeight, beam);
      b.box(name + (side < 0 ? " west" : " east"), PartKind::kStep,
            box_frame({0, y, float(side) * 0.5f * (length - beam)}, end_size), end_size);
    }
  }

  // Peristyle: 8 columns on each end, 17 on each side, corners shared.
  std::vector<vec2> columns;
  for (int i = 0; i < D::kColumnsFront; ++i) {
    const float x = -kColumnX + 2.0f * kColumnX * float(i) / float(D::kColumnsFront - 1);
    columns.push_back({x, -kColumnZ});
    columns.push_back({x, kColumnZ});
  }
  for (int j = 1; j + 1 < D::kColumnsSide; ++j) {
    const float z = -kColumnZ + 2.0f * kColumnZ * float(j) / float(D::kColumnsSide - 1);
    columns.push_back({-kColumnX, z});
    columns.push_back({kColumnX, z});
  }
  for (std::size_t c = 0; c < columns.size(); ++c) {
    const Frame f{{columns[c].x, 0.0f, columns[c].y}, {1, 0, 0}, {0, 0, -1}, {0, 1, 0}};
    b.fluted("column " + std::to_string(c + 1), PartKind::kColumn, f, kEchinusTop, kEchinusRadius, column_radius);
    const vec3 size(kAbacusSize, D::kColumnHeight - kEchinusTop, kAbacusSize);
    b.box("abacus " + std::to_string(c + 1), PartKind::kCapital,
          box_frame({columns[c].x, 0.5f * (kEchinusTop + D::kColumnHeight), columns[c].y}, size), size);
  }

  // Architrave: beams over the column axes.
  const float architrave_y = 0.5f * (D::kColumnHeight + kArchitraveTop),
              architrave_h = kArchitraveTop - D::kColumnHeight;
  for (int side = -1; side <= 1; side += 2) {
    const vec3 long_size(kBeamWidth, architrave_h, 2.0f * kColumnZ + kBeamWidth);
    b.box(std::string("architrave ") + (side < 0 ? "south" : "north"), PartKind::kArchitrave,
          box_frame({float(side) * kColumnX, architrave_y, 0}, long_size), long_size);
    const vec3 end_size(2.0f * kColumnX - kBeamWidth, architrave_h, kBeamWidth);
    b.box(std::string("architrave ") + (side < 0 ? "west end" : "east end"), PartKind::kArchitrave,
          box_frame({0, architrave_y, float(side) * kColumnZ}, end_size), end_size);
  }

  // Frieze: a recessed band (the metopes) with triglyphs over every column and
  // every intercolumniation, their faces flush with the architrave's.
  const float frieze_y = 0.5f * (kArchitraveTop + kFriezeTop), frieze_h = kFriezeTop - kArchitraveTop;
  const float face_x = kColumnX + 0.5f * kBeamWidth, face_z = kColumnZ + 0.5f * kBeamWidth;
  for (int side = -1; side <= 1; side += 2) {
    const vec3 long_size(1.4f, frieze_h, 2.0f * (face_z - 0.1f));
    b.box(std::string("metopes ") + (side < 0 ? "south" : "north"), PartKind::kFrieze,
          box_frame({float(side) * (face_x - 0.1f - 0.7f), frieze_y, 0}, long_size), long_size);
    const vec3 end_size(2.0f * (face_x - 0.1f - 1.4f), frieze_h, 1.4f);
    b.box(std::string("metopes ") + (side < 0 ? "west" : "east"), PartKind::kFrieze,
          box_frame({0, frieze_y, float(side) * (face_z - 0.1f - 0.7f)}, end_size), end_size);
  }
  // Triglyphs: 0.84 m wide, 0.30 m deep, with the two vertical V grooves (glyphs)
  // and chamfered outer edges on their front. Profile in (across, outward); swept up.
  const std::vector<vec2> triglyph_profile = {{-0.42f, -0.15f}, {0.42f, -0.15f}, {0.42f, 0.11f},  {0.38f, 0.15f},
                                              {0.21f, 0.15f},   {0.14f, 0.08f},  {0.07f, 0.15f},  {-0.07f, 0.15f},
                                              {-0.14f, 0.08f},  {-0.21f, 0.15f}, {-0.38f, 0.15f}, {-0.42f, 0.11f}};
  int triglyph = 0;
  auto add_triglyph = [&](vec3 center, vec3 outward) {
    const vec3 up(0, 1, 0);
    b.star_prism("triglyph " + std::to_string(++triglyph), PartKind::kTriglyph,
                 Frame{center - up * (0.5f * frieze_h), glm::cross(outward, up), outward, up}, triglyph_profile,
                 {0.0f, -0.10f}, frieze_h);
  };
  for (int side = -1; side <= 1; side += 2) {
    for (int j = 0; j < 2 * D::kColumnsSide - 1; ++j)
      add_triglyph(
          {float(side) * (face_x - 0.15f), frieze_y, -kColumnZ + kColumnZ * float(j) / float(D::kColumnsSide - 1)},
          {float(side), 0, 0});
    for (int i = 0; i < 2 * D::kColumnsFront - 1; ++i)
      add_triglyph(
          {-kColumnX + kColumnX * float(i) / float(D::kColumnsFront - 1), frieze_y, float(side) * (face_z - 0.15f)},
          {0, 0, float(side)});
  }

  // Cornice (geison), overhanging the frieze.
  const float cornice_y = 0.5f * (kFriezeTop + kCorniceTop), cornice_h = kCorniceTop - kFriezeTop;
  const float cornice_out_z = 0.5f * D::kStylobateLength + 0.35f, cornice_depth = 2.6f;
  for (int side = -1; side <= 1; side += 2) {
    const vec3 long_size(cornice_depth, cornice_h, 2.0f * cornice_out_z);
    b.box(std::string("cornice ") + (side < 0 ? "south" : "north"), PartKind::kCornice,
          box_frame({float(side) * (kCorniceOut - 0.5f * cornice_depth), cornice_y, 0}, long_size), long_size);
    const vec3 end_size(2.0f * (kCorniceOut - cornice_depth), cornice_h, cornice_depth);
    b.box(std::string("cornice ") + (side < 0 ? "west" : "east"), PartKind::kCornice,
          box_frame({0, cornice_y, float(side) * (cornice_out_z - 0.5f * cornice_depth)}, end_size), end_size);
  }

  // Pediments: the tympanum (a triangular gable) and the two raking cornices at each end.
  const float slope = std::atan2(kPedimentHeight, kCorniceOut);
  const float rake_length = kCorniceOut / std::cos(slope), rake_h = 0.55f, rake_depth = 2.4f;
  const float tympanum_half = kCorniceOut - 0.3f;
  for (int side = -1; side <= 1; side += 2) {
    const std::string end = side < 0 ? "west" : "east";
    const float z0 = side < 0 ? -(cornice_out_z - 0.7f) : cornice_out_z - 1.6f;  // set back 0.7 m
    b.gable("pediment " + end, PartKind::kPediment, Frame{{0, kCorniceTop, z0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
            tympanum_half, kPedimentHeight + 0.05f, 0.9f);
    const float zc = float(side) * (cornice_out_z - 0.5f * rake_depth);
    const float c = std::cos(slope), s = std::sin(slope);
    for (int half = -1; half <= 1; half += 2) {
      // The first rake rises from the south eave (-x) to the apex, the second falls to the north eave.
      const vec3 u = half < 0 ? vec3(c, s, 0) : vec3(c, -s, 0), v = half < 0 ? vec3(-s, c, 0) : vec3(s, c, 0);
      const vec3 start =
          half < 0 ? vec3(-kCorniceOut, kCorniceTop, zc) : vec3(0, kCorniceTop + kCorniceOut * std::tan(slope), zc);
      const vec3 center = start + u * (0.5f * rake_length) + v * (0.5f * rake_h);
      b.box("raking cornice " + end + (half < 0 ? " south" : " north"), PartKind::kPediment,
            Frame{center - vec3(0, 0, 0.5f * rake_depth), u, v, {0, 0, 1}}, {rake_length, rake_h, rake_depth});
    }
  }

  // Cella: side walls in segments (the ruin lowered most of them) and three cross
  // walls with doorways. The layout's randomness is fixed: only the seed's weathering
  // and jitter change between seeds, never the parts.
  Random layout(0x9a27be11u);
  const float wall_top = kArchitraveTop, wall_t = 1.2f, cella_x = 10.4f, cella_z = 24.0f;
  constexpr int kWallSegments = 6;
  for (int side = -1; side <= 1; side += 2)
    for (int k = 0; k < kWallSegments; ++k) {
      const float z0 = -cella_z + 2.0f * cella_z * float(k) / kWallSegments;
      const float z1 = -cella_z + 2.0f * cella_z * float(k + 1) / kWallSegments;
      const bool intact = k == 0 || k == kWallSegments - 1;
      const float height = intact ? wall_top : wall_top * layout.range(0.3f, 0.85f);
      const vec3 size(wall_t, height, z1 - z0);
      b.box("cella wall " + std::string(side < 0 ? "south " : "north ") + std::to_string(k + 1), PartKind::kCella,
            box_frame({float(side) * cella_x, 0.5f * height, 0.5f * (z0 + z1)}, size), size);
    }
  const float door_half = 2.45f, door_top = 10.0f, cross_half = cella_x + 0.5f * wall_t;
  for (const float z : {-cella_z, -5.0f, cella_z}) {
    const std::string where = z < -10.0f ? "west" : z > 10.0f ? "east" : "inner";
    for (int side = -1; side <= 1; side += 2) {
      const vec3 size(cross_half - door_half, wall_top, wall_t);
      b.box("cella " + where + " wall " + (side < 0 ? "south" : "north"), PartKind::kCella,
            box_frame({float(side) * 0.5f * (cross_half + door_half), 0.5f * wall_top, z}, size), size);
    }
    const vec3 lintel(2.0f * door_half + 0.4f, wall_top - door_top, wall_t - 0.1f);
    b.box("cella " + where + " lintel", PartKind::kCella, box_frame({0, 0.5f * (door_top + wall_top), z}, lintel),
          lintel);
  }

  // Ruined roof: slabs along the length on both slopes; those nearest the middle
  // (where the 1687 explosion was) are missing first.
  constexpr int kRoofSegments = 12;
  const float slab_t = 0.3f, roof_base = kCorniceTop + rake_h / std::cos(slope);
  const float roof_length = kCorniceOut / std::cos(slope);
  std::vector<std::pair<float, int>> hazard;
  for (int k = 0; k < kRoofSegments; ++k)
    for (int side = 0; side < 2; ++side) {
      const float middle = 1.0f - std::fabs((float(k) + 0.5f) / kRoofSegments * 2.0f - 1.0f);
      hazard.push_back({middle + 0.35f * layout.uniform(), 2 * k + side});
    }
  std::sort(hazard.begin(), hazard.end(), [](const auto& a, const auto& c) { return a.first > c.first; });
  const auto missing = static_cast<std::size_t>(std::lround(options.roof_missing * float(hazard.size())));
  std::vector<bool> present(hazard.size(), true);
  for (std::size_t i = 0; i < missing; ++i) present[std::size_t(hazard[i].second)] = false;
  const float segment = 2.0f * cornice_out_z / kRoofSegments;
  for (int k = 0; k < kRoofSegments; ++k)
    for (int side = 0; side < 2; ++side) {
      if (!present[std::size_t(2 * k + side)]) continue;
      const float c = std::cos(slope), s = std::sin(slope);
      const vec3 u = side == 0 ? vec3(c, s, 0) : vec3(c, -s, 0), v = side == 0 ? vec3(-s, c, 0) : vec3(s, c, 0);
      const float z = -cornice_out_z + segment * (float(k) + 0.5f);
      const vec3 start =
          side == 0 ? vec3(-kCorniceOut, roof_base, z) : vec3(0, roof_base + kCorniceOut * std::tan(slope), z);
      const vec3 center = start + u * (0.5f * roof_length) + v * (0.5f * slab_t);
      b.box("roof " + std::string(side == 0 ? "south " : "north ") + std::to_string(k + 1), PartKind::kRoof,
            Frame{center - vec3(0, 0, 0.5f * (segment - 0.04f)), u, v, {0, 0, 1}},
            {roof_length, slab_t, segment - 0.04f});
    }

  // Fallen column drums and blocks: fixed layout, jittered by the seed.
  Random jitter(0x5eed0000ull + options.seed);
  for (int k = 0; k < 10; ++k) {
    const bool on_stylobate = k < 4;
    // On the south walkway (the flythrough takes the north one), or off the long sides.
    const float x =
        on_stylobate ? -(kColumnX - 2.1f) : layout.range(-1.0f, 1.0f) * 3.0f + (k % 2 ? 1.0f : -1.0f) * 21.0f;
    const float z = on_stylobate ? layout.range(-20.0f, 20.0f) : layout.range(-30.0f, 30.0f);
    const float radius = layout.range(0.82f, 0.92f), length = layout.range(1.0f, 1.6f);
    const float ground = on_stylobate ? options.curvature_rise * 0.5f : -1.5f;
    const vec3 center(x + jitter.range(-0.3f, 0.3f), ground + radius - 0.05f, z + jitter.range(-0.3f, 0.3f));
    const float yaw = (on_stylobate ? 0.5f * kPi : layout.range(0.0f, kPi)) + jitter.range(-0.3f, 0.3f);
    const vec3 w(std::cos(yaw), 0.0f, std::sin(yaw)), u(0, 1, 0);
    b.fluted("fallen drum " + std::to_string(k + 1), PartKind::kRuin,
             Frame{center - w * (0.5f * length), u, glm::cross(w, u), w}, length, radius,
             [radius](float) { return vec2(radius, kFluteDepth); });
  }
  for (int k = 0; k < 14; ++k) {
    const float side = k % 2 ? 1.0f : -1.0f;
    const bool lengthwise = k % 4 < 2;  // beside a long side, else off an end
    const float x = lengthwise ? side * layout.range(18.5f, 24.0f) : layout.range(-18.0f, 18.0f);
    const float z = lengthwise ? layout.range(-32.0f, 32.0f) : side * layout.range(38.5f, 43.0f);
    const vec3 size(layout.range(1.0f, 2.4f), layout.range(0.5f, 0.9f), layout.range(0.8f, 2.6f));
    const vec3 center(x + jitter.range(-0.4f, 0.4f), -1.5f + 0.5f * size.y - 0.08f, z + jitter.range(-0.4f, 0.4f));
    b.box("fallen block " + std::to_string(k + 1), PartKind::kRuin,
          rotated_frame(center, layout.range(0.0f, 2.0f * kPi) + jitter.range(-0.3f, 0.3f), layout.range(-0.12f, 0.12f),
                        layout.range(-0.12f, 0.12f), size.z),
          size);
  }

  if (options.terrain) {
    const std::uint32_t seed = options.seed;
    b.heightfield("acropolis rock", PartKind::kTerrain, kRockLo, kRockHi, b.h() / std::sqrt(options.terrain_density),
                  [seed](float x, float z) { return rock_height(x, z, seed); });
  }
}

Result<void> validate(const ParthenonOptions& o) {
  if (o.triangles < 50'000 || o.triangles > 200'000'000)
    return make_error("triangles", std::to_string(o.triangles) + " is out of range [50000, 200000000]");
  auto finite_nonnegative = [](float v) { return std::isfinite(v) && v >= 0.0f; };
  if (!finite_nonnegative(o.weathering) || o.weathering > 0.2f)
    return make_error("weathering", std::to_string(o.weathering) + " m is out of range [0, 0.2]");
  if (!finite_nonnegative(o.chipping) || o.chipping > 0.2f)
    return make_error("chipping", std::to_string(o.chipping) + " m is out of range [0, 0.2]");
  if (!finite_nonnegative(o.curvature_rise) || o.curvature_rise > 0.5f)
    return make_error("curvature rise", std::to_string(o.curvature_rise) + " m is out of range [0, 0.5]");
  if (!(o.roof_missing >= 0.0f && o.roof_missing <= 1.0f))
    return make_error("roof missing", std::to_string(o.roof_missing) + " is out of range [0, 1]");
  if (!(o.terrain_density > 0.0f && o.terrain_density <= 1.0f))
    return make_error("terrain density", std::to_string(o.terrain_density) + " is out of range (0, 1]");
  return {};
}

}  // namespace

Result<Mesh> generate_parthenon(const ParthenonOptions& options, const Reporter& reporter, ParthenonReport* report) {
  const auto start = std::chrono::steady_clock::now();
  if (auto ok = validate(options); !ok) return ok.error();

  // Bisect the edge length on the counting pass: counts fall as h grows.
  auto count = [&](float h) {
    Builder b(options, h, nullptr, nullptr, nullptr, 0);
    build_scene(b, options);
    return std::pair{b.vertices(), b.triangles()};
  };
  const double target = double(options.triangles);
  float lo = 0.002f, hi = 20.0f;  // count(lo) > target > count(hi) for every valid budget
  for (int i = 0; i < 48; ++i) {
    const float mid = std::sqrt(lo * hi);
    (double(count(mid).second) > target ? lo : hi) = mid;
  }
  const auto [lo_vertices, lo_triangles] = count(lo);
  const auto [hi_vertices, hi_triangles] = count(hi);
  const bool use_lo = std::fabs(double(lo_triangles) - target) < std::fabs(double(hi_triangles) - target);
  const float h = use_lo ? lo : hi;
  const std::size_t vertices = use_lo ? lo_vertices : hi_vertices, triangles = use_lo ? lo_triangles : hi_triangles;
  if (std::fabs(double(triangles) - target) > 0.1 * target)
    return make_error("triangles", std::to_string(options.triangles) +
                                       " cannot be met within 10% (nearest: " + std::to_string(triangles) + ")");
  if (vertices >= std::numeric_limits<std::uint32_t>::max())
    return make_error("triangles", std::to_string(options.triangles) + " needs more vertices than 32-bit indices hold");

  Mesh mesh;
  mesh.positions.reserve(vertices);
  mesh.normals.reserve(vertices);
  if (options.colors) mesh.colors.reserve(vertices);
  mesh.indices.reserve(3 * triangles);
  std::vector<ScenePart> parts;
  reporter.report("generating parthenon", 0.0f);
  Builder b(options, h, &mesh, &parts, &reporter, triangles);
  build_scene(b, options);
  if (mesh.vertex_count() != vertices || mesh.triangle_count() != triangles)
    return make_error("parthenon", "internal error: generated " + std::to_string(mesh.triangle_count()) +
                                       " triangles, planned " + std::to_string(triangles));
  reporter.report("generating parthenon", 1.0f);
  reporter.info("parthenon: " + std::to_string(mesh.triangle_count()) + " triangles, " +
                std::to_string(mesh.vertex_count()) + " vertices, " + std::to_string(parts.size()) +
                " parts, edge length " + std::to_string(h) + " m");
  if (report) {
    report->parts = std::move(parts);
    report->edge_length = h;
    report->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return mesh;
}

std::vector<StatueSpot> pediment_statue_spots(int per_pediment, float curvature_rise) {
  per_pediment = std::clamp(per_pediment, 1, 5);
  // The floor between the cornice's outer face and the tympanum (set back 0.7 m, see
  // the pediments above); the middle half of the gable, where it is tallest.
  const float cornice_out_z = 0.5f * D::kStylobateLength + 0.35f, floor_depth = 0.7f;
  const float spread = 0.5f * (kCorniceOut - 0.3f);
  const float pitch = 2.0f * spread / float(per_pediment);
  // The raking cornices' undersides rise from the eaves with the gable's slope; the
  // lowest over a place is at its outer edge. 10 cm to spare.
  const float height = (kCorniceOut - spread) * kPedimentHeight / kCorniceOut - 0.1f;
  std::vector<StatueSpot> spots;
  for (int side = -1; side <= 1; side += 2)
    for (int i = 0; i < per_pediment; ++i) {
      const float x = -spread + pitch * (float(i) + 0.5f);
      const float z = float(side) * (cornice_out_z - 0.5f * floor_depth);
      const float u = 2.0f * x / D::kStylobateWidth, v = std::clamp(2.0f * z / D::kStylobateLength, -1.0f, 1.0f);
      const float y = kCorniceTop + curvature_rise * (1.0f - 0.5f * (u * u + v * v));
      spots.push_back({vec3(x, y, z), vec3(0.9f * pitch, height, floor_depth - 0.1f)});  // 5 cm to either face
    }
  return spots;
}

float parthenon_ground_height(float x, float z, std::uint32_t seed) { return rock_height(x, z, seed); }

std::span<const FlythroughKey> parthenon_flythrough() {
  constexpr float kEye = 1.7f;  // eye height on the stylobate
  static constexpr FlythroughKey keys[] = {
      {0.0f, {70.0f, 30.0f, 95.0f}, {0.0f, 6.0f, 0.0f}, 45.0f},   // overview from the north-east
      {8.0f, {40.0f, 10.0f, 60.0f}, {5.0f, 7.0f, 25.0f}, 45.0f},  // approach the east front
      {14.0f, {12.3f, kEye, 37.0f}, {12.3f, 4.0f, 0.0f}, 60.0f},  // on the east steps
      {17.0f, {12.3f, kEye, 31.0f}, {12.3f, 4.0f, 0.0f}, 60.0f},  // into the north walkway
      {26.0f, {12.3f, kEye, -28.0f}, {12.3f, 4.0f, -40.0f}, 60.0f},
      {31.0f, {0.0f, kEye, -30.5f}, {0.0f, 3.0f, 0.0f}, 60.0f},     // the west front, facing the door
      {37.0f, {0.0f, kEye, -15.0f}, {0.0f, 3.0f, 10.0f}, 60.0f},    // through the west door
      {43.0f, {0.0f, 3.0f, 10.0f}, {0.0f, 5.0f, 30.0f}, 60.0f},     // through the inner door
      {50.0f, {0.0f, 25.0f, 20.0f}, {0.0f, 8.0f, -10.0f}, 55.0f},   // up through the ruined roof
      {58.0f, {-60.0f, 35.0f, -80.0f}, {0.0f, 6.0f, 0.0f}, 45.0f},  // away to the south-west
  };
  return keys;
}

}  // namespace ictinus::scene
