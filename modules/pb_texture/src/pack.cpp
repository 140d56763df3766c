// pb_texture: Tetris chart packing (Lévy et al. 2002) and the CBH atlas of the
// coarsest cluster textures.
#include <ictinus/pb_texture/charts.hpp>
#include <ictinus/pb_texture/pack.hpp>

#include "internal.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

namespace ictinus::pb_texture {

std::size_t ChartMask::texels() const {
  return std::size_t(std::count_if(bits.begin(), bits.end(), [](std::uint8_t b) { return b != 0; }));
}

ivec2 rotate_texel(ivec2 t, int w, int h, int rotation) {
  switch (rotation & 3) {
    case 1:
      return {h - 1 - t.y, t.x};
    case 2:
      return {w - 1 - t.x, h - 1 - t.y};
    case 3:
      return {t.y, w - 1 - t.x};
    default:
      return t;
  }
}

vec2 rotate_point(vec2 p, int w, int h, int rotation) {
  switch (rotation & 3) {
    case 1:
      return {float(h) - p.y, p.x};
    case 2:
      return {float(w) - p.x, float(h) - p.y};
    case 3:
      return {p.y, float(w) - p.x};
    default:
      return p;
  }
}

ChartMask rotate_mask(const ChartMask& mask, int rotation) {
  const bool odd = (rotation & 1) != 0;
  ChartMask out;
  out.width = odd ? mask.height : mask.width;
  out.height = odd ? mask.width : mask.height;
  out.origin_x = mask.origin_x;
  out.origin_y = mask.origin_y;
  out.bits.assign(mask.bits.size(), 0);
  for (int y = 0; y < mask.height; ++y)
    for (int x = 0; x < mask.width; ++x) {
      const ivec2 r = rotate_texel({x, y}, mask.width, mask.height, rotation);
      out.bits[std::size_t(r.y) * std::size_t(out.width) + std::size_t(r.x)] = mask.at(x, y) ? 1 : 0;
    }
  return out;
}

namespace {

// A rotated chart as the packer sees it: per column its lowest and highest set row (-1: empty column).
struct Profile {
  int width = 0, height = 0;
  std::vector<int> bottom, top;
};

Profile profile_of(const ChartMask& m) {
  Profile p;
  p.width = m.width;
  p.height = m.height;
  p.bottom.assign(std::size_t(m.width), -1);
  p.top.assign(std::size_t(m.width), -1);
  for (int x = 0; x < m.width; ++x)
    for (int y = 0; y < m.height; ++y)
      if (m.at(x, y)) {
        if (p.bottom[std::size_t(x)] < 0) p.bottom[std::size_t(x)] = y;
        p.top[std::size_t(x)] = y;
      }
  return p;
}

struct Candidate {
  std::int64_t waste = std::numeric_limits<std::int64_t>::max();
  int top = 0, x = 0, y = 0, rotation = 0;
  bool valid = false;

  bool better_than(const Candidate& o) const {
    if (!o.valid) return true;
    if (waste != o.waste) return waste < o.waste;
    if (top != o.top) return top < o.top;
    if (x != o.x) return x < o.x;
    return rotation < o.rotation;
  }
};

// One Tetris pass into a size x size atlas; false when some chart does not fit.
bool pack_into(int size, const std::vector<std::size_t>& order, const std::vector<std::vector<Profile>>& profiles,
               std::vector<Placement>& placements) {
  std::vector<int> horizon(std::size_t(size), 0);
  for (std::size_t c : order) {
    Candidate best;
    const auto& rotations = profiles[c];
    for (std::size_t r = 0; r < rotations.size(); ++r) {
      const Profile& p = rotations[r];
      if (p.width > size || p.height > size) continue;
      for (int x = 0; x + p.width <= size; ++x) {
        // Drop: the lowest y at which no column's bottom goes below the horizon.
        int y = 0;
        for (int k = 0; k < p.width; ++k)
          if (p.bottom[std::size_t(k)] >= 0) y = std::max(y, horizon[std::size_t(x + k)] - p.bottom[std::size_t(k)]);
        if (y + p.height > size) continue;
        Candidate cand;
        cand.waste = 0;
        cand.top = 0;
        for (int k = 0; k < p.width; ++k) {
          if (p.bottom[std::size_t(k)] < 0) continue;
          cand.waste += y + p.bottom[std::size_t(k)] - horizon[std::size_t(x + k)];
          cand.top = std::max(cand.top, y + p.top[std::size_t(k)] + 1);
        }
        cand.x = x;
        cand.y = y;
        cand.rotation = int(r);
        cand.valid = true;
        if (cand.better_than(best)) best = cand;
      }
    }
    if (!best.valid) return false;
    const Profile& p = rotations[std::size_t(best.rotation)];
    for (int k = 0; k < p.width; ++k)
      if (p.top[std::size_t(k)] >= 0)
        horizon[std::size_t(best.x + k)] =
            std::max(horizon[std::size_t(best.x + k)], best.y + p.top[std::size_t(k)] + 1);
    placements[c] = {best.x, best.y, best.rotation, p.width, p.height};
  }
  return true;
}

}  // namespace

Result<Packing> tetris_pack(std::span<const ChartMask> charts, const PackOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (options.max_size < 1 || options.max_size > 65536)
    return make_error("tetris packing", "max_size " + std::to_string(options.max_size) + " is outside 1..65536");
  if (!(options.growth > 1.0f) || !std::isfinite(options.growth))
    return make_error("tetris packing", "growth must be a finite factor > 1");
  Packing out;
  if (charts.empty()) return out;
  std::vector<std::size_t> texels(charts.size());
  std::vector<std::vector<Profile>> profiles(charts.size());
  int side_bound = 1;
  for (std::size_t c = 0; c < charts.size(); ++c) {
    const ChartMask& m = charts[c];
    if (m.width <= 0 || m.height <= 0 || m.bits.size() != std::size_t(m.width) * std::size_t(m.height))
      return make_error("tetris packing", "chart " + std::to_string(c) + ": mask of " + std::to_string(m.width) +
                                              " x " + std::to_string(m.height) + " texels with " +
                                              std::to_string(m.bits.size()) + " bits");
    texels[c] = m.texels();
    if (texels[c] == 0) return make_error("tetris packing", "chart " + std::to_string(c) + ": empty mask");
    if (std::max(m.width, m.height) > options.max_size)
      return make_error("tetris packing", "chart " + std::to_string(c) + " (" + std::to_string(m.width) + " x " +
                                              std::to_string(m.height) + " texels) is larger than any atlas up to " +
                                              std::to_string(options.max_size) + " texels");
    side_bound = std::max(side_bound, std::max(m.width, m.height));
    out.chart_texels += texels[c];
    for (int r = 0; r < (options.rotations ? 4 : 1); ++r) profiles[c].push_back(profile_of(rotate_mask(m, r)));
  }
  // Largest first; ties by the longer side, then input order (deterministic).
  std::vector<std::size_t> order(charts.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (texels[a] != texels[b]) return texels[a] > texels[b];
    return std::max(charts[a].width, charts[a].height) > std::max(charts[b].width, charts[b].height);
  });

  // Geometric steps up from the bounds until a side fits, then bisection between
  // the last side that failed and the first that fit; the smallest fit is kept.
  int size = std::min(options.max_size, std::max(side_bound, int(std::ceil(std::sqrt(double(out.chart_texels))))));
  int failed = size - 1;  // below the bounds nothing fits
  std::vector<Placement> placements(charts.size());
  for (;;) {
    ++out.sizes_tried;
    if (pack_into(size, order, profiles, placements)) {
      out.size = size;
      out.placements = placements;
      int lo = failed, hi = size;
      while (hi - lo > 1) {
        const int mid = lo + (hi - lo) / 2;
        ++out.sizes_tried;
        if (pack_into(mid, order, profiles, placements)) {
          hi = mid;
          out.size = mid;
          out.placements = placements;
        } else {
          lo = mid;
        }
      }
      out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      return out;
    }
    failed = size;
    if (size >= options.max_size) break;
    size = std::min(options.max_size, std::max(size + 1, int(std::ceil(double(size) * double(options.growth)))));
  }
  return make_error("tetris packing", std::to_string(charts.size()) + " charts (" + std::to_string(out.chart_texels) +
                                          " texels) fit no atlas up to " + std::to_string(options.max_size) +
                                          " texels square");
}

namespace {

// Separating axes in 2D: a triangle and an axis-aligned box intersect (closed sets)
// unless one of the box axes or one triangle edge normal separates them.
bool triangle_meets_box(const vec2 t[3], vec2 lo, vec2 hi) {
  for (int axis = 0; axis < 2; ++axis) {
    const float mn = std::min({t[0][axis], t[1][axis], t[2][axis]});
    const float mx = std::max({t[0][axis], t[1][axis], t[2][axis]});
    if (mx < lo[axis] || mn > hi[axis]) return false;
  }
  const vec2 corners[4] = {lo, {hi.x, lo.y}, hi, {lo.x, hi.y}};
  for (int e = 0; e < 3; ++e) {
    const vec2 a = t[e], b = t[(e + 1) % 3];
    const vec2 n{a.y - b.y, b.x - a.x};
    float tmin = std::numeric_limits<float>::max(), tmax = -tmin;
    for (int k = 0; k < 3; ++k) {
      const float d = glm::dot(n, t[k] - a);
      tmin = std::min(tmin, d);
      tmax = std::max(tmax, d);
    }
    float bmin = std::numeric_limits<float>::max(), bmax = -bmin;
    for (const vec2& c : corners) {
      const float d = glm::dot(n, c - a);
      bmin = std::min(bmin, d);
      bmax = std::max(bmax, d);
    }
    if (bmax < tmin || bmin > tmax) return false;
  }
  return true;
}

}  // namespace

ChartMask bilinear_footprint(std::span<const vec2> uv_triangles, int size) {
  ChartMask out;
  if (size <= 0 || uv_triangles.size() < 3) return out;
  const int n = size + 2;  // texels -1 .. size
  std::vector<std::uint8_t> grid(std::size_t(n) * std::size_t(n), 0);
  constexpr float kMargin = 1.0f / 64.0f;
  for (std::size_t i = 0; i + 2 < uv_triangles.size(); i += 3) {
    const vec2 t[3] = {uv_triangles[i] * float(size), uv_triangles[i + 1] * float(size),
                       uv_triangles[i + 2] * float(size)};
    const float x0 = std::min({t[0].x, t[1].x, t[2].x}), x1 = std::max({t[0].x, t[1].x, t[2].x});
    const float y0 = std::min({t[0].y, t[1].y, t[2].y}), y1 = std::max({t[0].y, t[1].y, t[2].y});
    const int i0 = std::max(-1, int(std::floor(x0 - 1.5f - kMargin))), i1 = std::min(size, int(std::ceil(x1 + 0.5f)));
    const int j0 = std::max(-1, int(std::floor(y0 - 1.5f - kMargin))), j1 = std::min(size, int(std::ceil(y1 + 0.5f)));
    for (int j = j0; j <= j1; ++j)
      for (int k = i0; k <= i1; ++k) {
        std::uint8_t& bit = grid[std::size_t(j + 1) * std::size_t(n) + std::size_t(k + 1)];
        if (bit) continue;
        const vec2 lo{float(k) - 0.5f - kMargin, float(j) - 0.5f - kMargin};
        const vec2 hi{float(k) + 1.5f + kMargin, float(j) + 1.5f + kMargin};
        if (triangle_meets_box(t, lo, hi)) bit = 1;
      }
  }
  int xmin = n, xmax = -1, ymin = n, ymax = -1;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x)
      if (grid[std::size_t(y) * std::size_t(n) + std::size_t(x)]) {
        xmin = std::min(xmin, x);
        xmax = std::max(xmax, x);
        ymin = std::min(ymin, y);
        ymax = std::max(ymax, y);
      }
  if (xmax < 0) return out;
  out.width = xmax - xmin + 1;
  out.height = ymax - ymin + 1;
  out.origin_x = xmin - 1;
  out.origin_y = ymin - 1;
  out.bits.resize(std::size_t(out.width) * std::size_t(out.height));
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x)
      out.bits[std::size_t(y) * std::size_t(out.width) + std::size_t(x)] =
          grid[std::size_t(y + ymin) * std::size_t(n) + std::size_t(x + xmin)];
  return out;
}

vec2 CoarseAtlas::to_atlas(std::size_t cluster, vec2 p) const {
  const Chart& c = charts[cluster];
  const vec2 local = p - vec2(float(c.mask.origin_x), float(c.mask.origin_y));
  const vec2 r = rotate_point(local, c.mask.width, c.mask.height, c.placement.rotation);
  return r + vec2(float(c.placement.x), float(c.placement.y));
}

vec2 CoarseAtlas::atlas_uv(std::size_t cluster, vec2 uv) const {
  return to_atlas(cluster, uv * float(charts[cluster].source_size)) / float(size);
}

Result<CoarseAtlas> build_coarse_atlas(const pb_geometry::ProgressiveMesh& mesh, const TextureSet& textures,
                                       const PackOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (textures.clusters.size() != mesh.clusters.size())
    return make_error("coarse atlas", std::to_string(textures.clusters.size()) + " cluster textures for " +
                                          std::to_string(mesh.clusters.size()) + " clusters");
  if (textures.lod_count != mesh.lod_count || mesh.lod_count < 1)
    return make_error("coarse atlas", std::to_string(textures.lod_count) + " texture LODs for a mesh of " +
                                          std::to_string(mesh.lod_count));
  const std::size_t coarsest = std::size_t(mesh.lod_count - 1);
  CoarseAtlas atlas;
  atlas.charts.resize(mesh.clusters.size());
  std::vector<ChartMask> masks(mesh.clusters.size());
  std::vector<vec2> triangles;
  for (std::size_t c = 0; c < mesh.clusters.size(); ++c) {
    const ClusterTexture& t = textures.clusters[c];
    const std::string name = "cluster " + std::to_string(c);
    if (t.albedo.size() <= coarsest || t.normal.size() <= coarsest || mesh.clusters[c].lods.size() <= coarsest)
      return make_error("coarse atlas", name + " lacks LOD " + std::to_string(coarsest));
    const Image8& a = t.albedo[coarsest];
    const Image8& nm = t.normal[coarsest];
    const int s = t.size >> coarsest;
    if (s < 1 || a.width != s || a.height != s || a.channels != 4 || nm.width != s || nm.height != s ||
        nm.channels != 4)
      return make_error("coarse atlas", name + ": the coarsest texture is not " + std::to_string(s) + "^2 RGBA");
    const pb_geometry::ClusterLod& lod = mesh.clusters[c].lods[coarsest];
    triangles.clear();
    for (std::uint32_t i : lod.indices) {
      if (i >= lod.fine.size()) return make_error("coarse atlas", name + ": index out of range");
      const vec2 uv{lod.fine[i].u, lod.fine[i].v};
      if (!(uv.x >= 0.0f && uv.x <= 1.0f && uv.y >= 0.0f && uv.y <= 1.0f))
        return make_error("coarse atlas",
                          name + ": UV (" + std::to_string(uv.x) + ", " + std::to_string(uv.y) + ") outside [0, 1]");
      triangles.push_back(uv);
    }
    masks[c] = bilinear_footprint(triangles, s);
    if (masks[c].bits.empty()) {  // no triangle: one texel keeps the chart valid
      masks[c].width = masks[c].height = 1;
      masks[c].bits = {1};
    }
    atlas.charts[c].source_size = s;
    atlas.charts[c].mask = masks[c];
  }
  auto packing = tetris_pack(masks, options);
  if (!packing) return make_error("coarse atlas", packing.error().message);
  atlas.size = packing->size;
  atlas.efficiency = packing->efficiency();
  atlas.albedo = Image8(atlas.size, atlas.size, 4, 0);
  atlas.normal = Image8(atlas.size, atlas.size, 4, 0);
  for (std::size_t c = 0; c < masks.size(); ++c) {
    CoarseAtlas::Chart& chart = atlas.charts[c];
    chart.placement = packing->placements[c];
    const ChartMask& m = chart.mask;
    const int s = chart.source_size;
    for (int y = 0; y < m.height; ++y)
      for (int x = 0; x < m.width; ++x) {
        if (!m.at(x, y)) continue;
        // Clamp-to-edge: the border texels -1 and s repeat the edge.
        const int sx = std::clamp(x + m.origin_x, 0, s - 1), sy = std::clamp(y + m.origin_y, 0, s - 1);
        const ivec2 r = rotate_texel({x, y}, m.width, m.height, chart.placement.rotation) +
                        ivec2(chart.placement.x, chart.placement.y);
        for (int k = 0; k < 4; ++k) {
          // Row 0 at v = 0 in both, as bake.hpp lays its textures out and GL uploads them.
          atlas.albedo.at(r.x, r.y, k) = textures.clusters[c].albedo[coarsest].at(sx, sy, k);
          atlas.normal.at(r.x, r.y, k) = textures.clusters[c].normal[coarsest].at(sx, sy, k);
        }
      }
  }
  atlas.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return atlas;
}

Result<void> rewrite_coarse_uvs(const CoarseAtlas& atlas, cbh::CoarseBuffer& coarse) {
  if (coarse.cluster_first_index.size() != atlas.charts.size() ||
      coarse.cluster_index_count.size() != atlas.charts.size())
    return make_error("coarse atlas", "an atlas of " + std::to_string(atlas.charts.size()) +
                                          " clusters for a coarse buffer of " +
                                          std::to_string(coarse.cluster_first_index.size()));
  constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> owner(coarse.vertices.size(), kNone);
  for (std::size_t c = 0; c < atlas.charts.size(); ++c) {
    const std::size_t first = coarse.cluster_first_index[c], count = coarse.cluster_index_count[c];
    if (first + count > coarse.indices.size())
      return make_error("coarse buffer", "cluster " + std::to_string(c) + "'s index range is out of bounds");
    for (std::size_t i = first; i < first + count; ++i) {
      const std::uint32_t v = coarse.indices[i];
      if (v >= coarse.vertices.size()) return make_error("coarse buffer", "index out of range");
      if (owner[v] != kNone && owner[v] != c)
        return make_error("coarse buffer", "vertex " + std::to_string(v) + " is used by clusters " +
                                               std::to_string(owner[v]) + " and " + std::to_string(c));
      owner[v] = std::uint32_t(c);
    }
  }
  for (std::size_t v = 0; v < coarse.vertices.size(); ++v) {
    if (owner[v] == kNone) continue;
    pb_geometry::PbVertex& vertex = coarse.vertices[v];
    const vec2 uv = atlas.atlas_uv(owner[v], {vertex.u, vertex.v});
    vertex.u = uv.x;
    vertex.v = uv.y;
  }
  return {};
}

namespace detail {
namespace {

bool power_of_two(int x) { return x > 0 && (x & (x - 1)) == 0; }

// A chart's UV triangles (3 per triangle, its cluster texture's [0, 1]^2).
std::vector<vec2> uv_triangles(const Mesh& mesh, const Chart& chart) {
  std::vector<vec2> out;
  out.reserve(3 * chart.triangles.size());
  for (std::uint32_t t : chart.triangles)
    for (int k = 0; k < 3; ++k) out.push_back(chart.uv_of(mesh.indices[3 * std::size_t(t) + k]));
  return out;
}

// Packs the charts `members` (UVs in their own [0, 1]^2) into a texture, its side
// starting at `size`: chart i at side s_i = f * grid * sqrt(its area share) coarsest
// texels, its mask bilinear_footprint of its triangles at that side. Returns the
// side used and rewrites the charts' UVs.
Result<int> pack_cluster(const Mesh& mesh, ChartSet& set, std::span<const std::uint32_t> members, int size,
                         const TextureLayout& layout, std::size_t cluster) {
  double area = 0.0, largest = 0.0;
  for (std::uint32_t c : members) area += set.charts[c].area, largest = std::max(largest, set.charts[c].area);
  std::vector<std::vector<vec2>> uvs;
  for (std::uint32_t c : members) uvs.push_back(uv_triangles(mesh, set.charts[c]));
  const auto share = [&](std::uint32_t c) { return area > 0.0 ? std::sqrt(set.charts[c].area / area) : 1.0; };
  double fill = 0.85;  // of the texture's side, by area (the single-chart rule)
  for (int attempt = 0; attempt < 64; ++attempt) {
    const int grid = layout_grid(size, layout);
    std::vector<ChartMask> masks;
    std::vector<double> sides;
    for (std::size_t i = 0; i < members.size(); ++i) {
      const double side = std::max(1.0, fill * grid * share(members[i]));
      const int texels = int(std::ceil(side));
      std::vector<vec2> scaled(uvs[i]);
      for (vec2& uv : scaled) uv *= float(side / texels);
      masks.push_back(bilinear_footprint(scaled, texels));
      sides.push_back(side);
    }
    auto packing = tetris_pack(masks, {.max_size = 4 * grid + 64});
    if (packing && packing->size <= grid) {
      for (std::size_t i = 0; i < members.size(); ++i) {
        Chart& chart = set.charts[members[i]];
        const ChartMask& m = masks[i];
        const Placement& p = packing->placements[i];
        for (vec2& uv : chart.uvs) {
          const vec2 local = uv * float(sides[i]) - vec2(float(m.origin_x), float(m.origin_y));
          uv = (rotate_point(local, m.width, m.height, p.rotation) + vec2(float(p.x), float(p.y))) / float(grid);
        }
      }
      return size;
    }
    // Too many charts for this side: smaller charts while the largest keeps two
    // coarsest texels, else a larger texture.
    const double shrink = packing ? 0.97 * grid / packing->size : 0.5;
    if (fill * shrink * grid * std::sqrt(largest / std::max(area, 1e-30)) >= 2.0 || size >= layout.max_size)
      fill *= shrink;
    else
      size *= 2;
  }
  return make_error("layout", "cluster " + std::to_string(cluster) + ": its " + std::to_string(members.size()) +
                                  " charts fit no texture up to " + std::to_string(layout.max_size) + " texels");
}

}  // namespace

int layout_grid(int size, const TextureLayout& layout) {
  return std::max(1, size >> (layout.lod_count - 1 + (layout.occlusion ? 1 : 0)));
}

std::vector<std::uint32_t> layout_owners(const Mesh& mesh, const ChartSet& set, std::span<const std::uint32_t> charts,
                                         int grid) {
  std::vector<std::uint32_t> owner(std::size_t(grid) * std::size_t(grid), UINT32_MAX);
  for (std::uint32_t c : charts) {
    const ChartMask m = bilinear_footprint(uv_triangles(mesh, set.charts[c]), grid);
    for (int y = 0; y < m.height; ++y)
      for (int x = 0; x < m.width; ++x) {
        const int gx = x + m.origin_x, gy = y + m.origin_y;
        if (m.at(x, y) && gx >= 0 && gy >= 0 && gx < grid && gy < grid)
          owner[std::size_t(gy) * std::size_t(grid) + std::size_t(gx)] = c;
      }
  }
  return owner;
}

Result<void> layout_textures(const Mesh& mesh, ChartSet& set, const TextureLayout& layout, int threads) {
  if (layout.lod_count < 1 || layout.lod_count > 16)
    return make_error("options", "texture lod_count " + std::to_string(layout.lod_count) + " is outside [1, 16]");
  if (layout.texel_budget <= 0) return make_error("options", "texture texel_budget must be positive");
  // With AO, the coarsest AO level ((size >> (lod_count - 1)) / 2) needs a texel.
  const int min_size = std::max(4, 1 << (layout.lod_count - (layout.occlusion ? 0 : 1)));
  if (!power_of_two(layout.max_size) || layout.max_size < min_size)
    return make_error("options", "texture max_size " + std::to_string(layout.max_size) +
                                     " is not a power of two of at least " + std::to_string(min_size) +
                                     ", the smallest texture side " + (layout.occlusion ? "with AO textures " : "") +
                                     "for " + std::to_string(layout.lod_count) + " LODs");
  set.texture = layout;
  const std::size_t clusters =
      set.chart_cluster.empty() ? 0 : *std::max_element(set.chart_cluster.begin(), set.chart_cluster.end()) + 1;
  std::vector<std::vector<std::uint32_t>> members(clusters);
  std::vector<double> area(clusters, 0.0);
  double total_area = 0.0;
  for (std::uint32_t c = 0; c < set.charts.size(); ++c) {
    members[set.chart_cluster[c]].push_back(c);
    area[set.chart_cluster[c]] += set.charts[c].area;
    total_area += set.charts[c].area;
  }
  set.texture_sizes.assign(clusters, 0);
  std::vector<Result<void>> results(clusters);
  parallel_for(clusters, threads, [&](std::size_t k) {
    // The charts fill about 0.85 of the square; texels by the cluster's share of the area.
    const double wanted = std::sqrt(double(layout.texel_budget) * area[k] / std::max(total_area, 1e-30) / 0.85);
    int size = min_size;
    while (size < layout.max_size && double(size) * std::sqrt(2.0) < wanted) size *= 2;
    if (members[k].size() > 1) {
      auto packed = pack_cluster(mesh, set, members[k], size, layout, k);
      if (!packed) {
        results[k] = packed.error();
        return;
      }
      size = *packed;
    }
    set.texture_sizes[k] = size;
  });
  for (const Result<void>& r : results)
    if (!r) return r.error();
  return {};
}

}  // namespace detail
}  // namespace ictinus::pb_texture
