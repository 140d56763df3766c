// streaming_bake: quantized vertex streams (kCodecQuantized, WriteOptions::quantize):
// a progressive-buffer vertex in 16 bytes instead of 32, an ambient value in 8
// instead of 16; and snap_vertices / snap_ambient, the same rounding for buffers
// stored elsewhere.
#include "codecs.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace ictinus::streaming {
namespace detail {
namespace {

// The decoded records, as package.hpp describes them (kVertexBytes, kAmbientBytes).
struct Vertex {
  vec3 position;
  float u;
  vec3 normal;
  float v;
};
static_assert(sizeof(Vertex) == kVertexBytes);
static_assert(sizeof(vec4) == kAmbientBytes);

struct QuantizedVertex {
  std::uint64_t position;  // 3 x 21 bits on the mesh's grid
  std::uint32_t normal;    // octahedral, 2 x 16 bits
  std::uint32_t uv;        // 2 x 16 bits over the cluster's UV range
};
static_assert(sizeof(QuantizedVertex) == kQuantizedVertexBytes);

struct QuantizedAmbient {
  std::uint32_t direction;  // octahedral bent normal, 2 x 16 bits
  std::uint32_t occlusion;  // AO in the low 16 bits
};
static_assert(sizeof(QuantizedAmbient) == kQuantizedAmbientBytes);

constexpr float kGrid = float((1u << 21) - 1);

std::uint32_t level(float x, float origin, float step, float levels) {
  if (!(step > 0.0f)) return 0;
  return static_cast<std::uint32_t>(std::clamp(std::round((x - origin) / step), 0.0f, levels));
}
std::uint32_t snorm16(float x) {
  return static_cast<std::uint32_t>(std::lround(std::clamp(x, -1.0f, 1.0f) * 32767.0f) + 32767);
}
float from_snorm16(std::uint32_t q) { return (float(q) - 32767.0f) / 32767.0f; }

// Octahedral unit vector in 2 x 16 bits (Meyer et al. 2010, "On floating-point
// normal vectors"); decoding is a fixed float expression of the bits.
std::uint32_t octahedral(const vec3& direction) {
  vec3 n = direction / std::max(std::abs(direction.x) + std::abs(direction.y) + std::abs(direction.z), 1e-20f);
  vec2 o{n.x, n.y};
  if (n.z < 0.0f) o = (1.0f - vec2(std::abs(n.y), std::abs(n.x))) * vec2(n.x >= 0 ? 1 : -1, n.y >= 0 ? 1 : -1);
  return snorm16(o.x) | (snorm16(o.y) << 16);
}
vec3 from_octahedral(std::uint32_t q) {
  const vec2 o{from_snorm16(q & 0xffff), from_snorm16(q >> 16)};
  vec3 n{o.x, o.y, 1.0f - std::abs(o.x) - std::abs(o.y)};
  if (n.z < 0.0f) {
    const vec2 folded = (1.0f - vec2(std::abs(n.y), std::abs(n.x))) * vec2(n.x >= 0 ? 1 : -1, n.y >= 0 ? 1 : -1);
    n.x = folded.x;
    n.y = folded.y;
  }
  return glm::normalize(n);
}

// The ambient stream (bent normal xyz, AO w): the bent normal octahedral (a unit
// direction), AO in 16 bits over [0, 1], 16 bits zero. The same input decodes to
// the same floats, so a coarse ambient value stays bit for bit its parent's (no
// pop) and a shared vertex's is the same in every cluster.
QuantizedAmbient encode_one(const vec4& a) { return {octahedral(vec3(a)), level(a.w, 0.0f, 1.0f / 65535.0f, 65535.0f)}; }
vec4 decode_one(const QuantizedAmbient& q) {
  return vec4(from_octahedral(q.direction), float(q.occlusion & 0xffff) / 65535.0f);
}

// Applies `f(in record) -> out record` to every record of `in`, into `out`.
template <class In, class Out, class F>
void each(std::span<const std::byte> in, std::span<std::byte> out, F&& f) {
  const std::size_t n = std::min(in.size() / sizeof(In), out.size() / sizeof(Out));
  for (std::size_t i = 0; i < n; ++i) {
    In a;
    std::memcpy(&a, in.data() + i * sizeof(In), sizeof a);
    const Out b = f(a);
    std::memcpy(out.data() + i * sizeof(Out), &b, sizeof b);
  }
}

}  // namespace

Quantizer::Quantizer(const Aabb& bounds, vec2 uv_min, vec2 uv_max) {
  if (!bounds.empty()) {
    origin_ = bounds.min;
    step_ = bounds.extent() / kGrid;
  }
  uv_origin_ = uv_min;
  uv_step_ = (uv_max - uv_min) / 65535.0f;
}

void Quantizer::encode_vertices(std::span<const std::byte> vertices, std::span<std::byte> out) const {
  each<Vertex, QuantizedVertex>(vertices, out, [&](const Vertex& v) {
    QuantizedVertex q{};
    for (int a = 0; a < 3; ++a)
      q.position |= std::uint64_t{level(v.position[a], origin_[a], step_[a], kGrid)} << (21 * a);
    q.normal = octahedral(v.normal);
    q.uv = level(v.u, uv_origin_.x, uv_step_.x, 65535.0f) | (level(v.v, uv_origin_.y, uv_step_.y, 65535.0f) << 16);
    return q;
  });
}

void Quantizer::decode_vertices(std::span<const std::byte> quantized, std::span<std::byte> out) const {
  each<QuantizedVertex, Vertex>(quantized, out, [&](const QuantizedVertex& q) {
    Vertex v;
    for (int a = 0; a < 3; ++a) v.position[a] = origin_[a] + float((q.position >> (21 * a)) & 0x1fffff) * step_[a];
    v.normal = from_octahedral(q.normal);
    v.u = uv_origin_.x + float(q.uv & 0xffff) * uv_step_.x;
    v.v = uv_origin_.y + float(q.uv >> 16) * uv_step_.y;
    return v;
  });
}

void Quantizer::encode_ambient(std::span<const std::byte> ambient, std::span<std::byte> out) {
  each<vec4, QuantizedAmbient>(ambient, out, encode_one);
}

void Quantizer::decode_ambient(std::span<const std::byte> quantized, std::span<std::byte> out) {
  each<QuantizedAmbient, vec4>(quantized, out, decode_one);
}

}  // namespace detail

void snap_vertices(const Aabb& bounds, std::span<std::byte> vertices) {
  const detail::Quantizer grid(bounds, vec2(0.0f), vec2(0.0f));
  detail::each<detail::Vertex, detail::Vertex>(vertices, vertices, [&](const detail::Vertex& v) {
    std::byte q[detail::kQuantizedVertexBytes];
    detail::Vertex snapped;
    grid.encode_vertices(std::as_bytes(std::span(&v, 1)), q);
    grid.decode_vertices(q, std::as_writable_bytes(std::span(&snapped, 1)));
    detail::Vertex out = v;  // UVs as given (atlas coordinates with textures)
    out.position = snapped.position;
    out.normal = snapped.normal;
    return out;
  });
}

void snap_ambient(std::span<vec4> ambient) {
  for (vec4& a : ambient) a = detail::decode_one(detail::encode_one(a));
}

}  // namespace ictinus::streaming
