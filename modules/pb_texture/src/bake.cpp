// Baking (bake.hpp): sizes, the texel rasterizer over UV triangles, the
// materials, dilation and the mip chain.
#include <ictinus/core/mesh_ops.hpp>
#include <ictinus/core/parallel.hpp>
#include <ictinus/pb_texture/bake.hpp>
#include <ictinus/pb_texture/charts.hpp>

#include "internal.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <string>

namespace ictinus::pb_texture {
namespace {

float hash01(int x, int y, int z) {
  std::uint32_t h = std::uint32_t(x) * 0x8da6b343u ^ std::uint32_t(y) * 0xd8163841u ^ std::uint32_t(z) * 0xcb1ab31fu;
  h ^= h >> 13;
  h *= 0x5bd1e995u;
  h ^= h >> 15;
  return float(h & 0xffffffu) / float(0xffffff);
}

// Trilinearly interpolated lattice noise with a smoothstep fade, in [0, 1].
float value_noise(const vec3& p) {
  const vec3 f = glm::floor(p);
  const vec3 t = p - f;
  const vec3 w = t * t * (3.0f - 2.0f * t);
  const int x = int(f.x), y = int(f.y), z = int(f.z);
  float c[2][2][2];
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k) c[i][j][k] = hash01(x + i, y + j, z + k);
  auto lerp = [](float a, float b, float s) { return a + (b - a) * s; };
  const float x00 = lerp(c[0][0][0], c[1][0][0], w.x), x10 = lerp(c[0][1][0], c[1][1][0], w.x);
  const float x01 = lerp(c[0][0][1], c[1][0][1], w.x), x11 = lerp(c[0][1][1], c[1][1][1], w.x);
  return lerp(lerp(x00, x10, w.y), lerp(x01, x11, w.y), w.z);
}

float turbulence(vec3 p) {
  float sum = 0.0f, amplitude = 0.5f;
  for (int octave = 0; octave < 4; ++octave) {
    sum += amplitude * std::abs(2.0f * value_noise(p) - 1.0f);
    p *= 2.0f;
    amplitude *= 0.5f;
  }
  return sum;
}

// What the rasterizer needs to evaluate the surface at a point of a triangle.
struct SurfaceSampler {
  const Mesh& mesh;
  const BakeOptions& options;
  MaterialSource source;
  std::vector<vec3> normals;  // LOD 0 vertex normals
  vec3 center;
  float inv_diagonal;

  vec3 albedo(std::uint32_t t, const vec3& b, const vec3& p) const {
    const std::uint32_t* i = &mesh.indices[3 * t];
    switch (source) {
      case MaterialSource::kVertexColors: {
        const vec4 c = mesh.colors[i[0]] * b.x + mesh.colors[i[1]] * b.y + mesh.colors[i[2]] * b.z;
        return glm::clamp(vec3(c.x, c.y, c.z), 0.0f, 1.0f);
      }
      case MaterialSource::kBaseColorTexture: {
        const std::uint32_t material = mesh.triangle_materials.empty() ? 0 : mesh.triangle_materials[t];
        const Material& m = mesh.materials[std::min<std::size_t>(material, mesh.materials.size() - 1)];
        const vec2 uv = mesh.uvs[i[0]] * b.x + mesh.uvs[i[1]] * b.y + mesh.uvs[i[2]] * b.z;
        vec3 colour(m.base_color.x, m.base_color.y, m.base_color.z);
        const Image8& image = m.base_color_texture;
        if (image.empty()) return colour;
        // Bilinear, wrapping (glTF's default sampler), decoded to linear.
        const float x = uv.x * float(image.width) - 0.5f, y = uv.y * float(image.height) - 0.5f;
        const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
        const float fx = x - float(x0), fy = y - float(y0);
        vec3 sum(0.0f);
        for (int dy = 0; dy < 2; ++dy)
          for (int dx = 0; dx < 2; ++dx) {
            const int xx = ((x0 + dx) % image.width + image.width) % image.width;
            const int yy = ((y0 + dy) % image.height + image.height) % image.height;
            const float w = (dx ? fx : 1.0f - fx) * (dy ? fy : 1.0f - fy);
            for (int ch = 0; ch < 3; ++ch)
              sum[ch] += w * srgb_decode(float(image.at(xx, yy, std::min(ch, image.channels - 1))) / 255.0f);
          }
        return colour * sum;
      }
      default:
        return procedural_marble((p - center) * inv_diagonal, options.marble_frequency);
    }
  }
};

// Barycentric coordinates of q in triangle (a, b, c), UV plane.
vec3 barycentric(const vec2& a, const vec2& b, const vec2& c, const vec2& q) {
  const float area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
  const float wa = ((b.x - q.x) * (c.y - q.y) - (b.y - q.y) * (c.x - q.x)) / area;
  const float wb = ((c.x - q.x) * (a.y - q.y) - (c.y - q.y) * (a.x - q.x)) / area;
  return vec3(wa, wb, 1.0f - wa - wb);
}

// The nearest point of triangle (a, b, c) to q, as clamped barycentrics, and its distance.
std::pair<vec3, float> nearest_on_triangle(const vec2& a, const vec2& b, const vec2& c, const vec2& q) {
  const vec3 inside = barycentric(a, b, c, q);
  if (inside.x >= 0.0f && inside.y >= 0.0f && inside.z >= 0.0f) return {inside, 0.0f};
  std::pair<vec3, float> best{vec3(1, 0, 0), std::numeric_limits<float>::infinity()};
  const vec2 p[3] = {a, b, c};
  for (int k = 0; k < 3; ++k) {
    const vec2 e0 = p[k], e1 = p[(k + 1) % 3];
    const vec2 d = e1 - e0;
    const float len2 = glm::dot(d, d);
    const float s = len2 > 0.0f ? std::clamp(glm::dot(q - e0, d) / len2, 0.0f, 1.0f) : 0.0f;
    const float dist = glm::length(q - (e0 + d * s));
    if (dist < best.second) {
      vec3 w(0.0f);
      w[k] = 1.0f - s;
      w[(k + 1) % 3] = s;
      best = {w, dist};
    }
  }
  return best;
}

struct Texel {
  vec3 albedo{0.0f};
  vec3 normal{0.0f};
  vec3 position{0.0f};                                      // the LOD 0 surface point (set where distance is finite)
  float distance = std::numeric_limits<float>::infinity();  // 0: inside the chart
};

constexpr std::uint32_t kNoOwner = std::numeric_limits<std::uint32_t>::max();

// Breadth-first dilation: each unset texel takes the mean of its set 8-neighbours
// at the moment the front reaches it. With `owner` (per texel, the chart whose
// texels it is, kNoOwner for none), a chart's texel only takes its own chart's
// values; what the front cannot reach that way is then filled from any texel.
void dilate(std::vector<Texel>& texels, int size, std::span<const std::uint32_t> owner = {}) {
  std::deque<int> front;
  std::vector<std::uint8_t> set(texels.size(), 0);
  for (std::size_t i = 0; i < texels.size(); ++i)
    if (texels[i].distance < std::numeric_limits<float>::infinity()) set[i] = 1, front.push_back(int(i));
  if (front.empty()) return;
  // May texel `to` take the value of texel `from`?
  auto takes = [&](std::size_t to, std::size_t from) {
    return owner.empty() || owner[to] == kNoOwner || owner[to] == owner[from];
  };
  std::vector<std::uint8_t> queued(set);
  while (!front.empty()) {
    const int i = front.front();
    front.pop_front();
    const int x = i % size, y = i / size;
    if (!set[std::size_t(i)]) {
      Texel sum;
      int count = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = x + dx, yy = y + dy;
          if (xx < 0 || yy < 0 || xx >= size || yy >= size) continue;
          const std::size_t j = std::size_t(yy * size + xx);
          if (!set[j] || !takes(std::size_t(i), j)) continue;
          sum.albedo += texels[j].albedo;
          sum.normal += texels[j].normal;
          ++count;
        }
      texels[std::size_t(i)].albedo = sum.albedo / float(count);
      texels[std::size_t(i)].normal = sum.normal / float(count);
      set[std::size_t(i)] = 1;
    }
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int xx = x + dx, yy = y + dy;
        if (xx < 0 || yy < 0 || xx >= size || yy >= size) continue;
        const std::size_t j = std::size_t(yy * size + xx);
        if (!queued[j] && takes(j, std::size_t(i))) queued[j] = 1, front.push_back(int(j));
      }
  }
  if (std::find(set.begin(), set.end(), std::uint8_t{0}) == set.end()) return;
  for (std::size_t i = 0; i < texels.size(); ++i)  // every set texel seeds the second pass
    if (set[i] && texels[i].distance == std::numeric_limits<float>::infinity())
      texels[i].distance = std::numeric_limits<float>::max();
  dilate(texels, size);
}

Image8 encode(const std::vector<Texel>& texels, int size, bool normals) {
  Image8 image(size, size, 4, 255);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const Texel& t = texels[std::size_t(y * size + x)];
      vec3 value;
      if (normals) {
        const float length = glm::length(t.normal);
        value = (length > 0.0f ? t.normal / length : vec3(0, 0, 1)) * 0.5f + 0.5f;
      } else {
        value = vec3(srgb_encode(t.albedo.x), srgb_encode(t.albedo.y), srgb_encode(t.albedo.z));
      }
      for (int c = 0; c < 3; ++c)
        image.at(x, y, c) = std::uint8_t(std::lround(std::clamp(value[c], 0.0f, 1.0f) * 255.0f));
    }
  return image;
}

// One cluster's texture layout: its charts and the owner of each coarsest-grid texel.
struct ClusterLayout {
  std::vector<const Chart*> charts;
  std::vector<std::uint32_t> chart_ids;
  std::vector<std::uint32_t> grid_owner;  // detail::layout_owners
  int grid = 1;

  // Per texel of a size x size texture: the chart whose texels it is, or kNoOwner.
  std::vector<std::uint32_t> owners(int size) const {
    std::vector<std::uint32_t> out(std::size_t(size) * std::size_t(size));
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x)
        out[std::size_t(y) * std::size_t(size) + std::size_t(x)] =
            grid_owner[std::size_t(y * grid / size) * std::size_t(grid) + std::size_t(x * grid / size)];
    return out;
  }
};

// The texels of a size x size texture over the cluster's charts' UVs: centres
// inside a UV triangle (distance 0), then those within one texel of a chart,
// which take the nearest point of that chart; a chart writes only its own texels
// (`owner`). Each holds its LOD 0 surface point, interpolated normal (the face
// normal where that is zero) and, with `material`, the albedo there.
std::vector<Texel> rasterize(const SurfaceSampler& sampler, const ClusterLayout& layout,
                             std::span<const std::uint32_t> owner, int size, bool material) {
  const Mesh& mesh = sampler.mesh;
  std::vector<Texel> texels(std::size_t(size) * std::size_t(size));
  const float scale = float(size);
  for (std::size_t c = 0; c < layout.charts.size(); ++c) {
    const Chart& chart = *layout.charts[c];
    for (int pass = 0; pass < 2; ++pass) {
      const float reach = pass == 0 ? 0.0f : 1.0f;
      for (std::uint32_t t : chart.triangles) {
        const std::uint32_t* i = &mesh.indices[3 * t];
        const vec2 a = chart.uv_of(i[0]) * scale, b = chart.uv_of(i[1]) * scale, c2 = chart.uv_of(i[2]) * scale;
        const int x0 = std::max(0, int(std::floor(std::min({a.x, b.x, c2.x}) - 0.5f - reach)));
        const int y0 = std::max(0, int(std::floor(std::min({a.y, b.y, c2.y}) - 0.5f - reach)));
        const int x1 = std::min(size - 1, int(std::ceil(std::max({a.x, b.x, c2.x}) - 0.5f + reach)));
        const int y1 = std::min(size - 1, int(std::ceil(std::max({a.y, b.y, c2.y}) - 0.5f + reach)));
        for (int y = y0; y <= y1; ++y)
          for (int x = x0; x <= x1; ++x) {
            const std::size_t index = std::size_t(y * size + x);
            if (owner[index] != layout.chart_ids[c]) continue;
            Texel& texel = texels[index];
            const vec2 q(float(x) + 0.5f, float(y) + 0.5f);
            vec3 w;
            float distance = 0.0f;
            if (pass == 0) {
              w = barycentric(a, b, c2, q);
              if (!(w.x >= 0.0f && w.y >= 0.0f && w.z >= 0.0f) || texel.distance == 0.0f) continue;
            } else {
              if (texel.distance == 0.0f) continue;
              std::tie(w, distance) = nearest_on_triangle(a, b, c2, q);
              if (!(distance <= reach) || distance >= texel.distance) continue;
            }
            const vec3 p = mesh.positions[i[0]] * w.x + mesh.positions[i[1]] * w.y + mesh.positions[i[2]] * w.z;
            if (material) texel.albedo = sampler.albedo(t, w, p);
            texel.normal = sampler.normals[i[0]] * w.x + sampler.normals[i[1]] * w.y + sampler.normals[i[2]] * w.z;
            if (!(glm::length(texel.normal) > 1e-12f))
              texel.normal =
                  glm::cross(mesh.positions[i[1]] - mesh.positions[i[0]], mesh.positions[i[2]] - mesh.positions[i[0]]);
            texel.position = p;
            texel.distance = distance;
          }
      }
    }
  }
  return texels;
}

void bake_cluster(const SurfaceSampler& sampler, const ClusterLayout& layout, int lod_count, ClusterTexture& out) {
  const int size = out.size;
  const std::vector<std::uint32_t> owner = layout.owners(size);
  std::vector<Texel> texels = rasterize(sampler, layout, owner, size, true);
  out.chart_texels = 0;
  for (const Texel& t : texels) out.chart_texels += t.distance == 0.0f;
  dilate(texels, size, owner);

  out.albedo.clear();
  out.normal.clear();
  for (int lod = 0; lod < lod_count; ++lod) {
    const int s = size >> lod;
    if (lod > 0) {  // 2x2 box filter of the finer level, in linear colour
      std::vector<Texel> coarser(std::size_t(s) * std::size_t(s));
      for (int y = 0; y < s; ++y)
        for (int x = 0; x < s; ++x) {
          Texel& t = coarser[std::size_t(y * s + x)];
          for (int d = 0; d < 4; ++d) {
            const Texel& f = texels[std::size_t((2 * y + d / 2) * (2 * s) + 2 * x + d % 2)];
            t.albedo += 0.25f * f.albedo;
            t.normal += 0.25f * f.normal;
          }
        }
      texels = std::move(coarser);
    }
    out.albedo.push_back(encode(texels, s, false));
    out.normal.push_back(encode(texels, s, true));
  }
}

// AO texels (albedo.x holds the AO) of side `side`, dilated, to lod_count levels
// of one-channel images, each the 2x2 box filter of the finer.
std::vector<Image8> occlusion_levels(std::vector<Texel> texels, const ClusterLayout& layout, int side, int lod_count) {
  dilate(texels, side, layout.owners(side));
  std::vector<Image8> levels;
  for (int lod = 0; lod < lod_count; ++lod) {
    const int s = side >> lod;
    if (lod > 0) {
      std::vector<Texel> coarser(std::size_t(s) * std::size_t(s));
      for (int y = 0; y < s; ++y)
        for (int x = 0; x < s; ++x)
          for (int d = 0; d < 4; ++d)
            coarser[std::size_t(y * s + x)].albedo.x +=
                0.25f * texels[std::size_t((2 * y + d / 2) * (2 * s) + 2 * x + d % 2)].albedo.x;
      texels = std::move(coarser);
    }
    Image8 image(s, s, 1, 255);
    for (int i = 0; i < s * s; ++i)
      image.pixels[std::size_t(i)] =
          std::uint8_t(std::lround(std::clamp(texels[std::size_t(i)].albedo.x, 0.0f, 1.0f) * 255.0f));
    levels.push_back(std::move(image));
  }
  return levels;
}

}  // namespace

vec3 procedural_marble(const vec3& p, float frequency) {
  const float bands = frequency * (p.x + 0.6f * p.y + 0.3f * p.z) + 1.6f * turbulence(p * 4.0f);
  const float m = 0.5f + 0.5f * std::sin(6.2831853f * bands);
  const float vein = std::pow(1.0f - m, 6.0f);  // thin dark veins where the sine bottoms out
  const vec3 stone(0.82f, 0.80f, 0.76f), dark(0.18f, 0.20f, 0.26f);
  const float grain = 0.9f + 0.1f * value_noise(p * 40.0f);
  return glm::mix(stone * grain, dark, vein);
}

Result<TextureSet> bake_textures(const Mesh& mesh, const ChartSet& charts, const BakeOptions& options,
                                 const Reporter& reporter) {
  const auto start = std::chrono::steady_clock::now();
  if (options.lod_count < 1 || options.lod_count > 16)
    return make_error("bake", "lod_count " + std::to_string(options.lod_count) + " is outside [1, 16]");
  if (charts.triangle_chart.size() != mesh.triangle_count())
    return make_error("bake", "the charts were built for " + std::to_string(charts.triangle_chart.size()) +
                                  " triangles, the mesh has " + std::to_string(mesh.triangle_count()));
  // Charts of another mesh would make the rasterizer read outside them: check
  // every triangle and corner against the chart that claims it.
  for (std::size_t c = 0; c < charts.charts.size(); ++c) {
    const Chart& chart = charts.charts[c];
    if (chart.uvs.size() != chart.vertices.size())
      return make_error("bake", "chart " + std::to_string(c) + " has " + std::to_string(chart.uvs.size()) +
                                    " UVs for " + std::to_string(chart.vertices.size()) + " vertices");
    for (std::uint32_t t : chart.triangles) {
      bool ok = t < mesh.triangle_count() && charts.triangle_chart[t] == c;
      for (int k = 0; k < 3 && ok; ++k)
        ok = std::binary_search(chart.vertices.begin(), chart.vertices.end(), mesh.indices[3 * std::size_t(t) + k]);
      if (!ok)
        return make_error("bake",
                          "chart " + std::to_string(c) + " does not match the mesh at triangle " + std::to_string(t));
    }
  }
  MaterialSource source = options.material;
  const bool has_texture = !mesh.uvs.empty() && !mesh.materials.empty() &&
                           std::any_of(mesh.materials.begin(), mesh.materials.end(),
                                       [](const Material& m) { return !m.base_color_texture.empty(); });
  if (source == MaterialSource::kAuto)
    source = has_texture            ? MaterialSource::kBaseColorTexture
             : !mesh.colors.empty() ? MaterialSource::kVertexColors
                                    : MaterialSource::kMarble;
  if (source == MaterialSource::kVertexColors && mesh.colors.empty())
    return make_error("bake", "the mesh has no vertex colours");
  if (source == MaterialSource::kBaseColorTexture && !has_texture)
    return make_error("bake", "the mesh has no base-colour texture with UVs");

  SurfaceSampler sampler{mesh, options, source, mesh.normals, vec3(0.0f), 1.0f};
  if (sampler.normals.size() != mesh.vertex_count()) {
    Mesh copy;
    copy.positions = mesh.positions;
    copy.indices = mesh.indices;
    compute_vertex_normals(copy);
    sampler.normals = std::move(copy.normals);
  }
  const Aabb box = options.marble_bounds.empty() ? mesh.bounds() : options.marble_bounds;
  sampler.center = box.center();
  const float diagonal = glm::length(box.max - box.min);
  sampler.inv_diagonal = diagonal > 0.0f ? 1.0f / diagonal : 1.0f;

  // The charts' layout (charts.hpp step 7): it keeps charts apart down to the
  // level it was made for, so a cluster of several charts must not bake more.
  const std::size_t clusters = charts.cluster_count();
  if (charts.chart_cluster.size() != charts.charts.size())
    return make_error("bake", "the charts have no layout (" + std::to_string(charts.chart_cluster.size()) +
                                  " chart clusters for " + std::to_string(charts.charts.size()) + " charts)");
  std::vector<ClusterLayout> layouts(clusters);
  for (std::uint32_t c = 0; c < charts.charts.size(); ++c) {
    if (charts.chart_cluster[c] >= clusters)
      return make_error("bake", "chart " + std::to_string(c) + " is in cluster " +
                                    std::to_string(charts.chart_cluster[c]) + " of " + std::to_string(clusters));
    layouts[charts.chart_cluster[c]].charts.push_back(&charts.charts[c]);
    layouts[charts.chart_cluster[c]].chart_ids.push_back(c);
  }
  const bool occlusion = bool(options.ambient_occlusion);
  for (std::size_t k = 0; k < clusters; ++k) {
    const int size = charts.texture_sizes[k];
    if (!(size >= 1 << (options.lod_count - (occlusion ? 0 : 1))))
      return make_error("bake", "cluster " + std::to_string(k) + "'s texture side " + std::to_string(size) +
                                    " is below 2^" + std::to_string(options.lod_count - (occlusion ? 0 : 1)) +
                                    (occlusion ? " for AO textures" : "") + " for " +
                                    std::to_string(options.lod_count) + " LODs (ChartOptions::texture)");
    if (layouts[k].charts.size() > 1 &&
        (options.lod_count > charts.texture.lod_count || (occlusion && !charts.texture.occlusion)))
      return make_error("bake", "the charts were laid out for " + std::to_string(charts.texture.lod_count) + " LODs" +
                                    (charts.texture.occlusion ? " with AO" : "") + ", not " +
                                    std::to_string(options.lod_count) + (occlusion ? " with AO" : "") + ": cluster " +
                                    std::to_string(k) + "'s charts would mix at the coarsest mip");
  }

  TextureSet set;
  set.lod_count = options.lod_count;
  set.clusters.resize(clusters);
  for (std::size_t k = 0; k < clusters; ++k) {
    ClusterLayout& layout = layouts[k];
    set.clusters[k].size = charts.texture_sizes[k];
    layout.grid = detail::layout_grid(charts.texture_sizes[k], charts.texture);
    layout.grid_owner = detail::layout_owners(mesh, charts, layout.chart_ids, layout.grid);
    for (const Chart* chart : layout.charts)
      set.clusters[k].stretch = std::max(set.clusters[k].stretch, float(chart->stretch));
  }
  const int threads = worker_threads(options.threads);
  std::atomic<std::size_t> done{0};
  reporter.report("baking", 0.0f);
  parallel_for(clusters, threads, [&](std::size_t c) {
    bake_cluster(sampler, layouts[c], options.lod_count, set.clusters[c]);
    reporter.report("baking", float(++done) / float(clusters));
  });
  if (occlusion) {
    // Rasterize in parallel, ask the callback per cluster from this thread, then
    // dilate and filter in parallel.
    std::vector<std::vector<Texel>> ao(clusters);
    parallel_for(clusters, threads, [&](std::size_t c) {
      const int side = set.clusters[c].size / 2;
      ao[c] = rasterize(sampler, layouts[c], layouts[c].owners(side), side, false);
    });
    std::uint32_t first_index = 0;
    std::vector<vec3> points, normals;
    for (std::size_t c = 0; c < clusters; ++c) {
      reporter.report("ambient occlusion texels", float(c) / float(clusters));
      points.clear();
      normals.clear();
      for (const Texel& t : ao[c])
        if (t.distance < std::numeric_limits<float>::infinity()) {
          points.push_back(t.position);
          normals.push_back(glm::normalize(t.normal));
        }
      auto values = options.ambient_occlusion(points, normals, first_index);
      if (!values) return make_error("bake", "ambient occlusion: " + values.error().message);
      if (values->size() != points.size())
        return make_error("bake", "ambient occlusion: " + std::to_string(values->size()) + " values for " +
                                      std::to_string(points.size()) + " points of cluster " + std::to_string(c));
      std::size_t k = 0;
      for (Texel& t : ao[c])
        if (t.distance < std::numeric_limits<float>::infinity()) {
          const float value = (*values)[k++];
          if (!(value >= 0.0f && value <= 1.0f))
            return make_error("bake", "ambient occlusion: value " + std::to_string(value) + " of cluster " +
                                          std::to_string(c) + " is outside [0, 1]");
          t.albedo = vec3(value);
        }
      first_index += std::uint32_t(points.size());
    }
    reporter.report("ambient occlusion texels", 1.0f);
    parallel_for(clusters, threads, [&](std::size_t c) {
      set.clusters[c].occlusion =
          occlusion_levels(std::move(ao[c]), layouts[c], set.clusters[c].size / 2, options.lod_count);
    });
  }
  set.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return set;
}

}  // namespace ictinus::pb_texture
