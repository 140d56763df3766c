// streaming: the chunked package writer and the reader that trusts nothing.
#include <ictinus/pb_texture/pack.hpp>
#include <ictinus/streaming/package.hpp>

#include <meshoptimizer.h>
#define XXH_INLINE_ALL  // header-only: no library to link
#include <xxhash.h>
#include <zstd.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <tuple>
#include <type_traits>

namespace ictinus::streaming {

using pb_geometry::PbVertex;

const char* to_string(ChunkKind kind) {
  switch (kind) {
    case ChunkKind::kMeta:
      return "meta";
    case ChunkKind::kIndices:
      return "indices";
    case ChunkKind::kFineVertices:
      return "fine vertices";
    case ChunkKind::kCoarseVertices:
      return "coarse vertices";
    case ChunkKind::kParents:
      return "parents";
    case ChunkKind::kCbh:
      return "coarse buffer hierarchy";
    case ChunkKind::kAmbient:
      return "ambient";
    case ChunkKind::kAmbientCoarse:
      return "coarse ambient";
    case ChunkKind::kTexture:
      return "texture";
    case ChunkKind::kTextureOcclusion:
      return "texture occlusion";
    case ChunkKind::kCbhAtlas:
      return "CBH atlas";
  }
  return "unknown";
}

namespace {

constexpr char kMagic[4] = {'I', 'P', 'B', 'S'};

// Fuzzing builds accept any checksum, so the fuzzer reaches the decoders behind
// them (the convention libFuzzer and OSS-Fuzz use); never defined otherwise.
#ifdef FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
constexpr bool kVerifyChecksums = false;
#else
constexpr bool kVerifyChecksums = true;
#endif
bool hash_mismatch(const void* data, std::size_t size, std::uint64_t expected) {
  return kVerifyChecksums && XXH64(data, size, 0) != expected;
}
constexpr std::size_t kHeaderBytes = 48;
// No decoded chunk is larger than this; a TOC claiming more is corrupt.
constexpr std::uint32_t kMaxRawBytes = 1u << 30;
// The largest cluster texture side a package holds (8192^2 x 8 B = 512 MiB a chunk).
constexpr int kMaxTextureSize = 8192;
constexpr std::uint32_t kMetaHasUvs = 1, kMetaHasTextures = 2, kMetaHasOcclusion = 4;
constexpr unsigned kKnownCodecs =
    kCodecZstd | kCodecMeshoptVertex | kCodecMeshoptIndex | kCodecQuantized | kCodecTexelPredict;

// Appends plain values to a byte vector.
struct Writer {
  std::vector<std::byte> bytes;
  template <class T>
  void put(const T& value) {
    const auto* p = reinterpret_cast<const std::byte*>(&value);
    bytes.insert(bytes.end(), p, p + sizeof(T));
  }
  template <class T>
  void put_all(std::span<const T> values) {
    const auto b = std::as_bytes(values);
    bytes.insert(bytes.end(), b.begin(), b.end());
  }
};

// Reads plain values from bytes, failing (not crashing) past the end.
struct Reader {
  std::span<const std::byte> bytes;
  std::size_t at = 0;
  template <class T>
  bool get(T& value) {
    if (bytes.size() - at < sizeof(T)) return false;
    std::memcpy(&value, bytes.data() + at, sizeof(T));
    at += sizeof(T);
    return true;
  }
  template <class T>
  bool get_all(std::vector<T>& values, std::size_t count) {
    if (count > (bytes.size() - at) / sizeof(T)) return false;
    values.resize(count);
    if (count) std::memcpy(values.data(), bytes.data() + at, count * sizeof(T));  // data() may be null when empty
    at += count * sizeof(T);
    return true;
  }
  bool done() const { return at == bytes.size(); }
};

// ---- quantized vertices (WriteOptions::quantize) ----------------------------

struct QuantizedVertex {
  std::uint64_t position;  // 3 x 21 bits on the mesh's grid
  std::uint32_t normal;    // octahedral, 2 x 16 bits
  std::uint32_t uv;        // 2 x 16 bits over the cluster's UV range
};
static_assert(sizeof(QuantizedVertex) == 16);

struct QuantizedAmbient {
  std::uint32_t direction;  // octahedral bent normal, 2 x 16 bits
  std::uint32_t occlusion;  // AO in the low 16 bits
};
static_assert(sizeof(QuantizedAmbient) == 8);

constexpr float kGrid = float((1u << 21) - 1);

// One quantizer per cluster: the mesh's position grid (shared by every cluster)
// and the cluster's UV grid (shared by all its LODs). Decoding is a fixed float
// expression of the stored integers, so equal inputs decode to equal floats.
struct Quantizer {
  vec3 origin{0.0f}, step{0.0f};
  vec2 uv_origin{0.0f}, uv_step{0.0f};

  Quantizer(const Aabb& bounds, vec2 uv_min, vec2 uv_max) {
    if (!bounds.empty()) {
      origin = bounds.min;
      step = bounds.extent() / kGrid;
    }
    uv_origin = uv_min;
    uv_step = (uv_max - uv_min) / 65535.0f;
  }

  static std::uint32_t level(float x, float origin, float step, float levels) {
    if (!(step > 0.0f)) return 0;
    return static_cast<std::uint32_t>(std::clamp(std::round((x - origin) / step), 0.0f, levels));
  }
  static std::uint32_t snorm16(float x) {
    return static_cast<std::uint32_t>(std::lround(std::clamp(x, -1.0f, 1.0f) * 32767.0f) + 32767);
  }
  static float from_snorm16(std::uint32_t q) { return (float(q) - 32767.0f) / 32767.0f; }

  // Octahedral unit vector in 2 x 16 bits (Meyer et al. 2010, "On floating-point
  // normal vectors"); decoding is a fixed float expression of the bits.
  static std::uint32_t octahedral(const vec3& direction) {
    vec3 n = direction / std::max(std::abs(direction.x) + std::abs(direction.y) + std::abs(direction.z), 1e-20f);
    vec2 o{n.x, n.y};
    if (n.z < 0.0f) o = (1.0f - vec2(std::abs(n.y), std::abs(n.x))) * vec2(n.x >= 0 ? 1 : -1, n.y >= 0 ? 1 : -1);
    return snorm16(o.x) | (snorm16(o.y) << 16);
  }
  static vec3 from_octahedral(std::uint32_t q) {
    const vec2 o{from_snorm16(q & 0xffff), from_snorm16(q >> 16)};
    vec3 n{o.x, o.y, 1.0f - std::abs(o.x) - std::abs(o.y)};
    if (n.z < 0.0f) {
      const vec2 folded = (1.0f - vec2(std::abs(n.y), std::abs(n.x))) * vec2(n.x >= 0 ? 1 : -1, n.y >= 0 ? 1 : -1);
      n.x = folded.x;
      n.y = folded.y;
    }
    return glm::normalize(n);
  }

  QuantizedVertex encode(const pb_geometry::PbVertex& v) const {
    QuantizedVertex q{};
    for (int a = 0; a < 3; ++a)
      q.position |= std::uint64_t{level(v.position[a], origin[a], step[a], kGrid)} << (21 * a);
    q.normal = octahedral(v.normal);
    q.uv = level(v.u, uv_origin.x, uv_step.x, 65535.0f) | (level(v.v, uv_origin.y, uv_step.y, 65535.0f) << 16);
    return q;
  }

  pb_geometry::PbVertex decode(const QuantizedVertex& q) const {
    pb_geometry::PbVertex v;
    for (int a = 0; a < 3; ++a) v.position[a] = origin[a] + float((q.position >> (21 * a)) & 0x1fffff) * step[a];
    v.normal = from_octahedral(q.normal);
    v.u = uv_origin.x + float(q.uv & 0xffff) * uv_step.x;
    v.v = uv_origin.y + float(q.uv >> 16) * uv_step.y;
    return v;
  }

  // The ambient stream (bent normal xyz, AO w) in 8 bytes instead of 16: the bent
  // normal octahedral (a unit direction), AO in 16 bits over [0, 1], 16 bits zero.
  // The same input decodes to the same floats, so a coarse ambient value stays bit
  // for bit its parent's (no pop) and a shared vertex's is the same in every cluster.
  static QuantizedAmbient encode_ambient(const vec4& a) {
    return {octahedral(vec3(a)), level(a.w, 0.0f, 1.0f / 65535.0f, 65535.0f)};
  }
  static vec4 decode_ambient(const QuantizedAmbient& q) {
    return vec4(from_octahedral(q.direction), float(q.occlusion & 0xffff) / 65535.0f);
  }
};

// ---- texel prediction (kCodecTexelPredict) ------------------------------------

// How a texture chunk's raw bytes are laid out: `images` images of width x height
// interleaved texels of `channels` bytes, one after the other.
struct TexelLayout {
  std::size_t width = 0, height = 0, channels = 0, images = 0;
  bool colour_first = false;  // image 0 is RGB(A) colour (subtract_green applies)
  std::size_t bytes() const { return width * height * channels * images; }
};

// LOCO-I's median edge detector: the median of left, up and left + up - upleft.
std::uint8_t med_predict(int left, int up, int up_left) {
  if (up_left >= std::max(left, up)) return static_cast<std::uint8_t>(std::min(left, up));
  if (up_left <= std::min(left, up)) return static_cast<std::uint8_t>(std::max(left, up));
  return static_cast<std::uint8_t>(left + up - up_left);
}

// The prediction of texel (x, y) of one channel plane from its already decoded
// neighbours; the first row predicts from the left, the first column from above.
template <class Get>
std::uint8_t predict(const Get& get, std::size_t x, std::size_t y) {
  if (y == 0) return x == 0 ? 0 : get(x - 1, y);
  if (x == 0) return get(x, y - 1);
  return med_predict(get(x - 1, y), get(x, y - 1), get(x - 1, y - 1));
}

// Interleaved texels -> planar residuals (`forward`), or back. Both spans hold
// layout.bytes() bytes. The decoder predicts from texels it has already restored,
// the encoder from the originals: the same values, so the round trip is exact.
// Image 0 of a texture chunk is colour: its red and blue minus its green (mod 256),
// the "subtract green" transform of lossless image codecs (WebP lossless), leaves
// the chroma, which the marble-like albedo of a scan barely has. `sign` -1 applies
// it, +1 undoes it.
void subtract_green(std::span<std::byte> texels, const TexelLayout& layout, int sign) {
  if (!layout.colour_first || layout.channels < 3) return;
  const std::size_t texel_count = layout.width * layout.height;
  for (std::size_t i = 0; i < texel_count; ++i) {
    std::byte* t = texels.data() + i * layout.channels;
    const int green = std::to_integer<int>(t[1]);
    t[0] = std::byte(static_cast<std::uint8_t>(std::to_integer<int>(t[0]) + sign * green));
    t[2] = std::byte(static_cast<std::uint8_t>(std::to_integer<int>(t[2]) + sign * green));
  }
}

void texel_filter(std::span<const std::byte> in, const TexelLayout& layout, std::span<std::byte> out, bool forward) {
  std::vector<std::byte> decorrelated;
  if (forward && layout.colour_first) {
    decorrelated.assign(in.begin(), in.end());
    subtract_green(decorrelated, layout, -1);
    in = decorrelated;
  }
  const std::size_t plane = layout.width * layout.height;
  std::size_t planar = 0;
  for (std::size_t image = 0; image < layout.images; ++image)
    for (std::size_t c = 0; c < layout.channels; ++c) {
      const std::size_t base = image * plane * layout.channels + c;
      const std::span<const std::byte> texels = forward ? in : std::span<const std::byte>(out);
      auto get = [&](std::size_t x, std::size_t y) {
        return std::to_integer<std::uint8_t>(texels[base + (y * layout.width + x) * layout.channels]);
      };
      for (std::size_t y = 0; y < layout.height; ++y)
        for (std::size_t x = 0; x < layout.width; ++x, ++planar) {
          const std::size_t at = base + (y * layout.width + x) * layout.channels;
          const std::uint8_t p = predict(get, x, y);
          if (forward)
            out[planar] = std::byte(static_cast<std::uint8_t>(std::to_integer<std::uint8_t>(in[at]) - p));
          else
            out[at] = std::byte(static_cast<std::uint8_t>(std::to_integer<std::uint8_t>(in[planar]) + p));
        }
    }
  if (!forward) subtract_green(out, layout, +1);
}

std::vector<std::byte> zstd_compress(std::span<const std::byte> raw, int level) {
  std::vector<std::byte> out(ZSTD_compressBound(raw.size()));
  const std::size_t n = ZSTD_compress(out.data(), out.size(), raw.data(), raw.size(), level);
  out.resize(ZSTD_isError(n) ? 0 : n);
  return out;
}

// The smallest encoding of `raw` among zstd alone and (when given) a meshopt codec then zstd.
std::pair<std::vector<std::byte>, std::uint8_t> encode(std::span<const std::byte> raw, ChunkKind kind,
                                                       std::uint32_t count, const WriteOptions& options,
                                                       const Quantizer& quantizer) {
  const bool vertices = kind == ChunkKind::kFineVertices || kind == ChunkKind::kCoarseVertices;
  const bool ambient = kind == ChunkKind::kAmbient || kind == ChunkKind::kAmbientCoarse;
  std::uint8_t base = 0;
  std::vector<std::byte> quantized;
  std::size_t stride = ambient ? sizeof(vec4) : sizeof(PbVertex);
  if (ambient && options.quantize) {
    quantized.resize(std::size_t{count} * sizeof(QuantizedAmbient));
    for (std::uint32_t i = 0; i < count; ++i) {
      vec4 a;
      std::memcpy(&a, raw.data() + std::size_t{i} * sizeof(vec4), sizeof a);
      const QuantizedAmbient q = Quantizer::encode_ambient(a);
      std::memcpy(quantized.data() + std::size_t{i} * sizeof q, &q, sizeof q);
    }
    raw = quantized;
    stride = sizeof(QuantizedAmbient);
    base = kCodecQuantized;
  } else if (vertices && options.quantize) {
    quantized.resize(std::size_t{count} * sizeof(QuantizedVertex));
    for (std::uint32_t i = 0; i < count; ++i) {
      PbVertex v;
      std::memcpy(&v, raw.data() + std::size_t{i} * sizeof(PbVertex), sizeof v);
      const QuantizedVertex q = quantizer.encode(v);
      std::memcpy(quantized.data() + std::size_t{i} * sizeof q, &q, sizeof q);
    }
    raw = quantized;
    stride = sizeof(QuantizedVertex);
    base = kCodecQuantized;
  }
  std::vector<std::byte> best = zstd_compress(raw, options.zstd_level);
  std::uint8_t codec = std::uint8_t(base | kCodecZstd);
  if (!options.meshopt_codecs || count == 0) return {best, codec};
  std::vector<std::byte> pre;
  std::uint8_t pre_codec = 0;
  if (vertices || ambient) {
    pre.resize(meshopt_encodeVertexBufferBound(count, stride));
    pre.resize(meshopt_encodeVertexBuffer(reinterpret_cast<unsigned char*>(pre.data()), pre.size(), raw.data(), count,
                                          stride));
    pre_codec = kCodecMeshoptVertex;
  } else if (kind == ChunkKind::kIndices && count % 3 == 0) {
    const auto* indices = reinterpret_cast<const unsigned int*>(raw.data());
    std::uint32_t vertex_count = 0;
    for (std::uint32_t i = 0; i < count; ++i) vertex_count = std::max(vertex_count, indices[i] + 1);
    pre.resize(meshopt_encodeIndexBufferBound(count, vertex_count));
    pre.resize(meshopt_encodeIndexBuffer(reinterpret_cast<unsigned char*>(pre.data()), pre.size(), indices, count));
    pre_codec = kCodecMeshoptIndex;
  }
  if (pre.empty()) return {best, codec};
  std::vector<std::byte> both = zstd_compress(pre, options.zstd_level);
  if (!both.empty() && both.size() < best.size()) return {both, std::uint8_t(base | kCodecZstd | pre_codec)};
  return {best, codec};
}

// The smaller of zstd alone and texel prediction then zstd, for a texture chunk.
std::pair<std::vector<std::byte>, std::uint8_t> encode_texels(std::span<const std::byte> raw, const TexelLayout& layout,
                                                              const WriteOptions& options) {
  std::vector<std::byte> best = zstd_compress(raw, options.zstd_level);
  if (!options.texel_prediction || raw.empty()) return {best, kCodecZstd};
  std::vector<std::byte> planar(raw.size());
  texel_filter(raw, layout, planar, /*forward=*/true);
  std::vector<std::byte> predicted = zstd_compress(planar, options.zstd_level);
  if (!predicted.empty() && predicted.size() < best.size())
    return {predicted, std::uint8_t(kCodecZstd | kCodecTexelPredict)};
  return {best, kCodecZstd};
}

// pb_texture::ClusterTexture::occlusion where the struct has it (the ambient
// occlusion texture work adds it), else null: the package stores it when present.
template <class ClusterTextureT>
auto* occlusion_of(ClusterTextureT& t) {
  if constexpr (requires { t.occlusion; })
    return &t.occlusion;
  else
    return static_cast<
        std::conditional_t<std::is_const_v<ClusterTextureT>, const std::vector<Image8>*, std::vector<Image8>*>>(
        nullptr);
}

// Side of a (cluster, LOD) occlusion texture: half the colour texture's.
int occlusion_side(int size, int lod) { return (size >> lod) / 2; }

// The layouts of the two texture chunk kinds.
TexelLayout texture_layout(int size, int lod) {
  const auto side = static_cast<std::size_t>(size >> lod);
  return {side, side, 4, 2, /*colour_first=*/true};
}
TexelLayout occlusion_layout(int size, int lod, int channels) {
  const auto side = static_cast<std::size_t>(occlusion_side(size, lod));
  return {side, side, static_cast<std::size_t>(channels), 1};
}

std::pair<vec2, vec2> uv_range(const pb_geometry::Cluster& c) {
  vec2 lo{std::numeric_limits<float>::max()}, hi{std::numeric_limits<float>::lowest()};
  for (const pb_geometry::ClusterLod& lod : c.lods)
    for (const auto* buffer : {&lod.fine, &lod.coarse})
      for (const PbVertex& v : *buffer) {
        lo = glm::min(lo, vec2(v.u, v.v));
        hi = glm::max(hi, vec2(v.u, v.v));
      }
  if (lo.x > hi.x) return {vec2(0.0f), vec2(0.0f)};
  return {lo, hi};
}

std::vector<std::byte> cbh_chunk(const cbh::CoarseBuffer& coarse) {
  Writer w;
  w.put(std::uint32_t(coarse.tree.nodes.size()));
  w.put(coarse.tree.root);
  for (const cbh::Node& n : coarse.tree.nodes) {
    w.put(n.bounds.center);
    w.put(n.bounds.radius);
    w.put(n.left);
    w.put(n.right);
    w.put(n.first_cluster);
    w.put(n.cluster_count);
    w.put(n.first_index);
    w.put(n.index_count);
  }
  w.put_all(std::span<const std::uint32_t>(coarse.tree.cluster_order));
  w.put(std::uint32_t(coarse.vertices.size()));
  w.put_all(std::span<const PbVertex>(coarse.vertices));
  w.put(std::uint32_t(coarse.indices.size()));
  w.put_all(std::span<const std::uint32_t>(coarse.indices));
  w.put(std::uint32_t(coarse.ambient.size()));
  w.put_all(std::span<const vec4>(coarse.ambient));
  return std::move(w.bytes);
}

bool finite(const vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

}  // namespace

// ---- writer ---------------------------------------------------------------------

// What the meta chunk records about a cluster, kept after its chunks are written.
struct PackageWriter::State {
  std::filesystem::path path;
  std::ofstream out;
  PackageLayout layout;
  WriteOptions options;
  WriteReport report;
  std::vector<ChunkEntry> toc;  // cluster chunks, in file order
  std::uint64_t offset = kHeaderBytes;
  std::vector<ClusterInfo> clusters;
  float max_radius = 0.0f;
  int ambient = -1;             // -1: no cluster yet; else 0 or 1 for all clusters
  int textures = -1;            // the same for textures
  int occlusion_channels = -1;  // ... and for their occlusion (0: none)
  bool finished = false;

  // `texels`: the layout of a texture chunk (kTexture, kTextureOcclusion), else null.
  Result<ChunkEntry> add(std::span<const std::byte> raw, std::uint32_t cluster, int lod, ChunkKind kind,
                         std::uint32_t count, const Quantizer& quantizer, const TexelLayout* texels = nullptr) {
    if (raw.size() > kMaxRawBytes)
      return make_error(path.string(), std::string(to_string(kind)) + " of cluster " + std::to_string(cluster) +
                                           " is over 1 GiB: split the mesh into smaller clusters");
    auto [stored, codec] = texels ? encode_texels(raw, *texels, options) : encode(raw, kind, count, options, quantizer);
    ChunkEntry e;
    e.cluster = cluster;
    e.lod = static_cast<std::uint16_t>(lod);
    e.kind = kind;
    e.codec = codec;
    e.offset = offset;
    e.stored_bytes = static_cast<std::uint32_t>(stored.size());
    e.raw_bytes = static_cast<std::uint32_t>(raw.size());
    e.count = count;
    e.hash = XXH64(stored.data(), stored.size(), 0);
    out.write(reinterpret_cast<const char*>(stored.data()), static_cast<std::streamsize>(stored.size()));
    if (!out) return make_error(path.string(), "write failed (disk full?)");
    offset += stored.size();
    report.raw_bytes += raw.size();
    report.bytes_per_kind[static_cast<int>(kind)] += stored.size();
    return e;
  }

  // Checks one cluster's texture against the package (LOD count, sides, the
  // occlusion of cluster 0) before any of its chunks is written; returns its
  // occlusion channel count (0: none).
  Result<int> check_texture(std::uint32_t id, const pb_texture::ClusterTexture& t) const {
    const std::string name = "cluster " + std::to_string(id) + " texture";
    const int lods = layout.lod_count;
    if (t.size < (1 << (lods - 1)) || t.size > kMaxTextureSize || (t.size & (t.size - 1)) != 0)
      return make_error(path.string(), name + ": side " + std::to_string(t.size) + " is not a power of two in [2^" +
                                           std::to_string(lods - 1) + ", " + std::to_string(kMaxTextureSize) + "]");
    if (int(t.albedo.size()) != lods || int(t.normal.size()) != lods)
      return make_error(path.string(), name + ": " + std::to_string(t.albedo.size()) + " albedo and " +
                                           std::to_string(t.normal.size()) + " normal LODs, the package has " +
                                           std::to_string(lods));
    for (int lod = 0; lod < lods; ++lod) {
      const int side = t.size >> lod;
      for (const Image8* image : {&t.albedo[std::size_t(lod)], &t.normal[std::size_t(lod)]})
        if (image->width != side || image->height != side || image->channels != 4 ||
            image->pixels.size() != std::size_t(side) * std::size_t(side) * 4)
          return make_error(path.string(),
                            name + " LOD " + std::to_string(lod) + ": not a " + std::to_string(side) + "^2 RGBA image");
    }
    const auto* occlusion = occlusion_of(t);
    int channels = 0;
    if (occlusion && !occlusion->empty()) {
      if (int(occlusion->size()) != lods)
        return make_error(path.string(), name + ": " + std::to_string(occlusion->size()) +
                                             " occlusion LODs, the package has " + std::to_string(lods));
      channels = std::max(occlusion->front().channels, 1);
      for (int lod = 0; lod < lods; ++lod) {
        const Image8& image = (*occlusion)[std::size_t(lod)];
        const int side = occlusion_side(t.size, lod);
        if (side == 0 && image.pixels.empty()) continue;
        if (image.width != side || image.height != side || image.channels != channels || channels > 4 ||
            image.pixels.size() != std::size_t(side) * std::size_t(side) * std::size_t(channels))
          return make_error(path.string(), name + " LOD " + std::to_string(lod) + ": occlusion is not a " +
                                               std::to_string(side) + "^2 image of 1 to 4 channels");
      }
    }
    if (occlusion_channels >= 0 && channels != occlusion_channels)
      return make_error(path.string(), name + ": " + std::to_string(channels) + " occlusion channels, cluster 0 has " +
                                           std::to_string(occlusion_channels));
    return channels;
  }

  // One (cluster, LOD)'s texture chunks (checked by check_texture).
  Result<void> add_texture(std::uint32_t id, int lod, const pb_texture::ClusterTexture& t, const Quantizer& quantizer) {
    const Image8 &albedo = t.albedo[std::size_t(lod)], &normal = t.normal[std::size_t(lod)];
    std::vector<std::byte> raw(albedo.pixels.size() + normal.pixels.size());
    std::memcpy(raw.data(), albedo.pixels.data(), albedo.pixels.size());
    std::memcpy(raw.data() + albedo.pixels.size(), normal.pixels.data(), normal.pixels.size());
    const TexelLayout texels = texture_layout(t.size, lod);
    auto entry =
        add(raw, id, lod, ChunkKind::kTexture, std::uint32_t(texels.width * texels.height), quantizer, &texels);
    if (!entry) return entry.error();
    toc.push_back(*entry);
    if (occlusion_channels > 0) {
      const Image8& occlusion = (*occlusion_of(t))[std::size_t(lod)];
      const TexelLayout layout = occlusion_layout(t.size, lod, occlusion_channels);
      auto o = add(std::as_bytes(std::span(occlusion.pixels)), id, lod, ChunkKind::kTextureOcclusion,
                   std::uint32_t(layout.width * layout.height), quantizer, &layout);
      if (!o) return o.error();
      toc.push_back(*o);
    }
    return {};
  }
};

PackageWriter::PackageWriter() = default;
PackageWriter::PackageWriter(PackageWriter&&) noexcept = default;
PackageWriter& PackageWriter::operator=(PackageWriter&&) noexcept = default;
PackageWriter::~PackageWriter() = default;

Result<PackageWriter> PackageWriter::create(const std::filesystem::path& path, const PackageLayout& layout,
                                            const WriteOptions& options) {
  if (layout.lod_count < 1 || layout.lod_count > 16)
    return make_error(path.string(), "LOD count " + std::to_string(layout.lod_count) + " is outside [1, 16]");
  if (!finite(layout.bounds.min) || !finite(layout.bounds.max))
    return make_error(path.string(), "the package bounds are not finite");
  PackageWriter writer;
  writer.state_ = std::make_unique<State>();
  State& s = *writer.state_;
  s.path = path;
  s.layout = layout;
  s.options = options;
  s.out.open(path, std::ios::binary | std::ios::trunc);
  if (!s.out) return make_error(path.string(), "cannot be written");
  s.out.write(std::string(kHeaderBytes, '\0').data(), kHeaderBytes);  // patched by finish()
  return writer;
}

std::uint32_t PackageWriter::cluster_count() const { return static_cast<std::uint32_t>(state_->clusters.size()); }

Result<std::uint32_t> PackageWriter::add_cluster(const pb_geometry::Cluster& cluster,
                                                 const pb_texture::ClusterTexture* texture) {
  State& s = *state_;
  const auto id = static_cast<std::uint32_t>(s.clusters.size());
  const std::string name = "cluster " + std::to_string(id);
  if (s.finished) return make_error(s.path.string(), "add_cluster after finish");
  if (cluster.lods.size() != std::size_t(s.layout.lod_count))
    return make_error(s.path.string(), name + " has " + std::to_string(cluster.lods.size()) + " LODs, the package " +
                                           std::to_string(s.layout.lod_count));
  if (id == kNoCluster) return make_error(s.path.string(), "too many clusters");
  const int ambient = cluster.lods.front().ambient.empty() ? 0 : 1;
  if (s.ambient >= 0 && ambient != s.ambient)
    return make_error(s.path.string(), name + (ambient ? " has" : " has no") + " ambient stream, unlike cluster 0");
  s.ambient = ambient;
  const int textured = texture ? 1 : 0;
  if (s.textures >= 0 && textured != s.textures)
    return make_error(s.path.string(), name + (textured ? " has" : " has no") + " texture, unlike cluster 0");
  if (texture) {
    auto channels = s.check_texture(id, *texture);
    if (!channels) return channels.error();
    s.occlusion_channels = *channels;
  }
  s.textures = textured;
  ClusterInfo info;
  info.bounds = cluster.bounds;
  std::tie(info.uv_min, info.uv_max) = uv_range(cluster);
  const Quantizer quantizer(s.layout.bounds, info.uv_min, info.uv_max);
  for (int lod = 0; lod < s.layout.lod_count; ++lod) {
    const pb_geometry::ClusterLod& l = cluster.lods[static_cast<std::size_t>(lod)];
    const auto vertices = static_cast<std::uint32_t>(l.fine.size());
    if (l.coarse.size() != vertices || l.parent.size() != vertices ||
        (ambient && (l.ambient.size() != vertices || l.ambient_coarse.size() != vertices)))
      return make_error(s.path.string(), name + " LOD " + std::to_string(lod) + ": buffers of different sizes");
    std::vector<std::pair<std::span<const std::byte>, ChunkKind>> buffers = {
        {std::as_bytes(std::span(l.indices)), ChunkKind::kIndices},
        {std::as_bytes(std::span(l.fine)), ChunkKind::kFineVertices},
        {std::as_bytes(std::span(l.coarse)), ChunkKind::kCoarseVertices},
        {std::as_bytes(std::span(l.parent)), ChunkKind::kParents}};
    if (ambient) {
      buffers.push_back({std::as_bytes(std::span(l.ambient)), ChunkKind::kAmbient});
      buffers.push_back({std::as_bytes(std::span(l.ambient_coarse)), ChunkKind::kAmbientCoarse});
    }
    for (const auto& [raw, kind] : buffers) {
      const auto count = kind == ChunkKind::kIndices ? static_cast<std::uint32_t>(l.indices.size()) : vertices;
      auto entry = s.add(raw, id, lod, kind, count, quantizer);
      if (!entry) return entry.error();
      s.toc.push_back(*entry);
    }
    if (texture)  // beside the LOD's geometry: the loader reads them together
      if (auto r = s.add_texture(id, lod, *texture, quantizer); !r) return r.error();
    info.lods.push_back({vertices, static_cast<std::uint32_t>(l.indices.size()), l.acmr, l.atvr});
  }
  if (texture) {
    info.texture_size = texture->size;
    info.chart_texels = static_cast<std::uint32_t>(texture->chart_texels);
    info.stretch = texture->stretch;
  }
  s.max_radius = std::max(s.max_radius, cluster.bounds.radius);
  s.clusters.push_back(std::move(info));
  return id;
}

Result<WriteReport> PackageWriter::finish(const cbh::CoarseBuffer& coarse, const pb_texture::CoarseAtlas* atlas) {
  State& s = *state_;
  if (s.finished) return make_error(s.path.string(), "finish called twice");
  s.finished = true;
  if (atlas) {
    const auto texels = std::size_t(atlas->size) * std::size_t(atlas->size) * 4;
    if (s.textures <= 0) return make_error(s.path.string(), "a CBH atlas without cluster textures");
    if (atlas->charts.size() != s.clusters.size())
      return make_error(s.path.string(), "CBH atlas of " + std::to_string(atlas->charts.size()) +
                                             " clusters, the package " + std::to_string(s.clusters.size()));
    if (atlas->size < 1 || atlas->size > kMaxTextureSize || atlas->albedo.pixels.size() != texels ||
        atlas->normal.pixels.size() != texels || atlas->albedo.channels != 4 || atlas->normal.channels != 4)
      return make_error(s.path.string(), "CBH atlas: not two " + std::to_string(atlas->size) + "^2 RGBA images");
  }
  const std::size_t n = s.clusters.size();
  if (coarse.tree.nodes.size() != (n == 0 ? 0 : 2 * n - 1) || coarse.tree.cluster_order.size() != n)
    return make_error(s.path.string(), "the coarse buffer hierarchy has " +
                                           std::to_string(coarse.tree.cluster_order.size()) +
                                           " clusters, the package " + std::to_string(n));
  // The meta chunk (lod count, flags, radius, bounds, then per cluster: sphere, UV range, per-LOD counts).
  Writer w;
  w.put(std::uint32_t(s.layout.lod_count));
  w.put(std::uint32_t(n));
  const bool textures = s.textures > 0, occlusion = textures && s.occlusion_channels > 0;
  w.put(std::uint32_t((s.layout.has_uvs ? kMetaHasUvs : 0) | (textures ? kMetaHasTextures : 0) |
                      (occlusion ? kMetaHasOcclusion : 0)));
  w.put(s.layout.max_cluster_radius >= 0.0f ? s.layout.max_cluster_radius : s.max_radius);
  w.put(s.layout.bounds.min);
  w.put(s.layout.bounds.max);
  for (const ClusterInfo& c : s.clusters) {
    w.put(c.bounds.center);
    w.put(c.bounds.radius);
    w.put(c.uv_min);
    w.put(c.uv_max);
    for (const LodInfo& l : c.lods) {
      w.put(l.vertices);
      w.put(l.indices);
      w.put(l.acmr);
      w.put(l.atvr);
    }
  }
  if (textures) {  // the texture section: occlusion channels, CBH atlas side, then per cluster its texture's side and
                   // chart
    w.put(std::uint32_t(occlusion ? s.occlusion_channels : 0));
    w.put(std::uint32_t(atlas ? atlas->size : 0));
    for (const ClusterInfo& c : s.clusters) {
      w.put(std::uint32_t(c.texture_size));
      w.put(c.chart_texels);
      w.put(c.stretch);
    }
  }
  const Quantizer none(s.layout.bounds, vec2(0.0f), vec2(0.0f));
  auto meta = s.add(w.bytes, kNoCluster, 0, ChunkKind::kMeta, 0, none);
  if (!meta) return meta.error();
  // Quantized packages snap the CBH's positions, normals and ambient to the values the
  // static buffers decode to (same grid, same octahedral code; its UVs stay as given,
  // atlas coordinates with textures), so a cluster moving from its coarsest static
  // buffer into the CBH, or drawn beside a neighbour there, keeps every shared vertex
  // bit for bit: no pop, no crack.
  std::optional<cbh::CoarseBuffer> snapped;
  if (s.options.quantize) {
    snapped = coarse;
    for (PbVertex& v : snapped->vertices) {
      const PbVertex q = none.decode(none.encode(v));
      v.position = q.position;
      v.normal = q.normal;
    }
    for (vec4& a : snapped->ambient) a = Quantizer::decode_ambient(Quantizer::encode_ambient(a));
  }
  auto tree = s.add(cbh_chunk(snapped ? *snapped : coarse), kNoCluster, 0, ChunkKind::kCbh, 0, none);
  if (!tree) return tree.error();
  std::optional<ChunkEntry> atlas_entry;
  if (atlas) {
    std::vector<std::byte> raw(atlas->albedo.pixels.size() * 2);
    std::memcpy(raw.data(), atlas->albedo.pixels.data(), atlas->albedo.pixels.size());
    std::memcpy(raw.data() + atlas->albedo.pixels.size(), atlas->normal.pixels.data(), atlas->normal.pixels.size());
    const TexelLayout layout = texture_layout(atlas->size, 0);
    auto added =
        s.add(raw, kNoCluster, 0, ChunkKind::kCbhAtlas, std::uint32_t(layout.width * layout.height), none, &layout);
    if (!added) return added.error();
    atlas_entry = *added;
  }
  // The reader wants the meta chunk first in the table of contents, wherever it lies in the file.
  std::vector<ChunkEntry> toc;
  toc.reserve(s.toc.size() + 3);
  toc.push_back(*meta);
  toc.push_back(*tree);
  if (atlas_entry) toc.push_back(*atlas_entry);
  toc.insert(toc.end(), s.toc.begin(), s.toc.end());
  std::vector<ChunkEntry>().swap(s.toc);

  const std::uint64_t toc_offset = s.offset;
  s.out.write(reinterpret_cast<const char*>(toc.data()), static_cast<std::streamsize>(toc.size() * sizeof(ChunkEntry)));
  const std::uint64_t file_bytes = toc_offset + toc.size() * sizeof(ChunkEntry);
  Writer h;
  h.put(kMagic);
  h.put(kPackageVersion);
  h.put(std::uint32_t(toc.size()));
  h.put(std::uint32_t(0));
  h.put(toc_offset);
  h.put(file_bytes);
  h.put(std::uint64_t(XXH64(toc.data(), toc.size() * sizeof(ChunkEntry), 0)));
  h.put(std::uint64_t(XXH64(h.bytes.data(), h.bytes.size(), 0)));
  s.out.seekp(0);
  s.out.write(reinterpret_cast<const char*>(h.bytes.data()), static_cast<std::streamsize>(h.bytes.size()));
  s.out.close();
  if (!s.out) return make_error(s.path.string(), "write failed (disk full?)");
  s.report.file_bytes = file_bytes;
  s.report.chunks = toc.size();
  return s.report;
}

Result<WriteReport> write_package(const std::filesystem::path& path, const pb_geometry::ProgressiveMesh& mesh,
                                  const cbh::CoarseBuffer& coarse, const WriteOptions& options,
                                  const Reporter& reporter) {
  auto writer =
      PackageWriter::create(path, {mesh.bounds, mesh.lod_count, mesh.has_uvs, mesh.max_cluster_radius}, options);
  if (!writer) return writer.error();
  const pb_texture::TextureSet* textures = options.textures;
  if (textures && (textures->clusters.size() != mesh.clusters.size() || textures->lod_count != mesh.lod_count))
    return make_error(path.string(), "textures: " + std::to_string(textures->clusters.size()) + " clusters of " +
                                         std::to_string(textures->lod_count) + " LODs for a mesh of " +
                                         std::to_string(mesh.clusters.size()) + " clusters of " +
                                         std::to_string(mesh.lod_count));
  for (std::size_t c = 0; c < mesh.clusters.size(); ++c) {
    if (auto added = writer->add_cluster(mesh.clusters[c], textures ? &textures->clusters[c] : nullptr); !added)
      return added.error();
    reporter.report("packing", float(c + 1) / float(mesh.clusters.size()));
  }
  return writer->finish(coarse, options.cbh_atlas);
}

// ---- reader -------------------------------------------------------------------

Package::Package(Package&& o) noexcept { *this = std::move(o); }
Package& Package::operator=(Package&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    path_ = std::move(o.path_);
    fd_ = std::exchange(o.fd_, -1);
    file_bytes_ = o.file_bytes_;
    info_ = std::move(o.info_);
    entries_ = std::move(o.entries_);
    lookup_ = std::move(o.lookup_);
    cbh_entry_ = o.cbh_entry_;
    atlas_entry_ = o.atlas_entry_;
  }
  return *this;
}
Package::~Package() {
  if (fd_ >= 0) ::close(fd_);
}

std::string Package::describe(const ChunkEntry& e) const {
  const auto index = static_cast<std::size_t>(&e - entries_.data());
  std::string s = "chunk " + std::to_string(index) + " (";
  if (e.cluster == kNoCluster) return s + to_string(e.kind) + ")";
  return s + "cluster " + std::to_string(e.cluster) + ", LOD " + std::to_string(e.lod) + ", " + to_string(e.kind) + ")";
}

const ChunkEntry* Package::find(std::uint32_t cluster, int lod, ChunkKind kind) const {
  if (cluster >= info_.clusters.size() || lod < 0 || lod >= info_.lod_count) return nullptr;
  const std::size_t slot =
      (std::size_t{cluster} * std::size_t(info_.lod_count) + std::size_t(lod)) * kChunkKinds + std::size_t(kind);
  const std::int32_t i = lookup_[slot];
  return i < 0 ? nullptr : &entries_[static_cast<std::size_t>(i)];
}

Result<void> Package::read_stored(const ChunkEntry& e, std::vector<std::byte>& out) const {
  out.resize(e.stored_bytes);
  std::size_t done = 0;
  while (done < out.size()) {
    const ssize_t n = ::pread(fd_, out.data() + done, out.size() - done, static_cast<off_t>(e.offset + done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0)
      return make_error(path_.string(), describe(e) + ": " + (n < 0 ? std::strerror(errno) : "file ends early"));
    done += static_cast<std::size_t>(n);
  }
  if (hash_mismatch(out.data(), out.size(), e.hash))
    return make_error(path_.string(), describe(e) + ": checksum mismatch");
  return {};
}

Result<std::vector<std::byte>> Package::read_raw(const ChunkEntry& e) const {
  std::vector<std::byte> stored;
  if (auto r = read_stored(e, stored); !r) return r.error();
  const std::string where = describe(e);
  std::vector<std::byte> data = std::move(stored);
  if (e.codec & kCodecZstd) {
    const unsigned long long size = ZSTD_getFrameContentSize(data.data(), data.size());
    // The meshopt codecs' output is at most about the raw size plus a little; the raw chunk exactly raw_bytes.
    const unsigned long long limit =
        (e.codec & (kCodecMeshoptVertex | kCodecMeshoptIndex)) ? 2ull * e.raw_bytes + 1024 : e.raw_bytes;
    if (size == ZSTD_CONTENTSIZE_ERROR || size == ZSTD_CONTENTSIZE_UNKNOWN || size > limit)
      return make_error(path_.string(), where + ": bad zstd frame");
    std::vector<std::byte> plain(static_cast<std::size_t>(size));
    const std::size_t n = ZSTD_decompress(plain.data(), plain.size(), data.data(), data.size());
    if (ZSTD_isError(n) || n != plain.size())
      return make_error(path_.string(), where + ": zstd: " + (ZSTD_isError(n) ? ZSTD_getErrorName(n) : "short frame"));
    data = std::move(plain);
  }
  const bool quantized = e.codec & kCodecQuantized;
  const bool ambient = e.kind == ChunkKind::kAmbient || e.kind == ChunkKind::kAmbientCoarse;
  const std::size_t element = ambient ? sizeof(vec4) : sizeof(PbVertex);
  const std::size_t stride = !quantized ? element : ambient ? sizeof(QuantizedAmbient) : sizeof(QuantizedVertex);
  if (e.codec & kCodecMeshoptVertex) {
    if (std::uint64_t{e.count} * element != e.raw_bytes)
      return make_error(path_.string(), where + ": vertex count does not match its size");
    std::vector<std::byte> plain(std::size_t{e.count} * stride);
    if (meshopt_decodeVertexBuffer(plain.data(), e.count, stride, reinterpret_cast<const unsigned char*>(data.data()),
                                   data.size()) != 0)
      return make_error(path_.string(), where + ": corrupt vertex codec data");
    data = std::move(plain);
  } else if (e.codec & kCodecMeshoptIndex) {
    if (std::uint64_t{e.count} * 4 != e.raw_bytes || e.count % 3 != 0)
      return make_error(path_.string(), where + ": index count does not match its size");
    std::vector<std::byte> plain(e.raw_bytes);
    if (meshopt_decodeIndexBuffer(plain.data(), e.count, 4, reinterpret_cast<const unsigned char*>(data.data()),
                                  data.size()) != 0)
      return make_error(path_.string(), where + ": corrupt index codec data");
    data = std::move(plain);
  }
  if (quantized && ambient) {
    if (data.size() != std::size_t{e.count} * sizeof(QuantizedAmbient))
      return make_error(path_.string(), where + ": quantized ambient does not match its count");
    std::vector<std::byte> plain(std::size_t{e.count} * sizeof(vec4));
    for (std::uint32_t i = 0; i < e.count; ++i) {
      QuantizedAmbient q;
      std::memcpy(&q, data.data() + std::size_t{i} * sizeof q, sizeof q);
      const vec4 a = Quantizer::decode_ambient(q);
      std::memcpy(plain.data() + std::size_t{i} * sizeof a, &a, sizeof a);
    }
    data = std::move(plain);
  } else if (quantized) {
    if (data.size() != std::size_t{e.count} * sizeof(QuantizedVertex) || e.cluster >= info_.clusters.size())
      return make_error(path_.string(), where + ": quantized vertices do not match their count");
    const ClusterInfo& c = info_.clusters[e.cluster];
    const Quantizer quantizer(info_.bounds, c.uv_min, c.uv_max);
    std::vector<std::byte> plain(std::size_t{e.count} * sizeof(PbVertex));
    for (std::uint32_t i = 0; i < e.count; ++i) {
      QuantizedVertex q;
      std::memcpy(&q, data.data() + std::size_t{i} * sizeof q, sizeof q);
      const PbVertex v = quantizer.decode(q);
      std::memcpy(plain.data() + std::size_t{i} * sizeof v, &v, sizeof v);
    }
    data = std::move(plain);
  }
  if (e.codec & kCodecTexelPredict) {
    // open() admits this codec on texture chunks of a textured package only.
    const bool atlas = e.kind == ChunkKind::kCbhAtlas;
    if ((!atlas && e.cluster >= info_.clusters.size()) || !info_.has_textures || (atlas && info_.cbh_atlas_size == 0))
      return make_error(path_.string(), where + ": texel prediction outside a texture");
    const int size = atlas ? info_.cbh_atlas_size : info_.clusters[e.cluster].texture_size;
    const TexelLayout layout = e.kind == ChunkKind::kTextureOcclusion
                                   ? occlusion_layout(size, e.lod, info_.occlusion_channels)
                                   : texture_layout(size, atlas ? 0 : e.lod);
    if (data.size() != layout.bytes())
      return make_error(path_.string(), where + ": predicted texels do not match the texture's size");
    std::vector<std::byte> plain(data.size());
    texel_filter(data, layout, plain, /*forward=*/false);
    data = std::move(plain);
  }
  if (data.size() != e.raw_bytes)
    return make_error(path_.string(), where + ": decodes to " + std::to_string(data.size()) + " bytes, " +
                                          std::to_string(e.raw_bytes) + " expected");
  return data;
}

Result<Package> Package::open(const std::filesystem::path& path) {
  Package p;
  p.path_ = path;
  const std::string name = path.string();
  p.fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (p.fd_ < 0) return make_error(name, std::strerror(errno));
  struct stat st {};
  if (::fstat(p.fd_, &st) != 0 || !S_ISREG(st.st_mode)) return make_error(name, "not a regular file");
  const auto size = static_cast<std::uint64_t>(st.st_size);

  std::byte header[kHeaderBytes];
  if (size < kHeaderBytes || ::pread(p.fd_, header, kHeaderBytes, 0) != static_cast<ssize_t>(kHeaderBytes))
    return make_error(name, "too short for a package header (" + std::to_string(size) + " bytes)");
  Reader h{header};
  char magic[4];
  std::uint32_t version = 0, chunk_count = 0, reserved = 0;
  std::uint64_t toc_offset = 0, file_bytes = 0, toc_hash = 0, header_hash = 0;
  h.get(magic), h.get(version), h.get(chunk_count), h.get(reserved);
  h.get(toc_offset), h.get(file_bytes), h.get(toc_hash), h.get(header_hash);
  if (std::memcmp(magic, kMagic, 4) != 0) {
    if (std::memcmp(magic, "IPB0", 4) == 0)
      return make_error(name, "an unchunked package from an older ictinus-pack: pack the mesh again");
    return make_error(name, "not an Ictinus package (bad magic)");
  }
  if (version < kOldestPackageVersion || version > kPackageVersion)
    return make_error(name, "package version " + std::to_string(version) + ", this reader reads versions " +
                                std::to_string(kOldestPackageVersion) + " to " + std::to_string(kPackageVersion));
  if (hash_mismatch(header, 40, header_hash)) return make_error(name, "header checksum mismatch");
  if (file_bytes != size)
    return make_error(name, "truncated or extended: the header says " + std::to_string(file_bytes) +
                                " bytes, the file has " + std::to_string(size));
  if (chunk_count < 2 || toc_offset < kHeaderBytes || toc_offset > size ||
      (size - toc_offset) != std::uint64_t{chunk_count} * sizeof(ChunkEntry))
    return make_error(name, "table of contents does not fit the file");
  p.file_bytes_ = size;
  p.entries_.resize(chunk_count);
  if (::pread(p.fd_, p.entries_.data(), chunk_count * sizeof(ChunkEntry), static_cast<off_t>(toc_offset)) !=
      static_cast<ssize_t>(chunk_count * sizeof(ChunkEntry)))
    return make_error(name, "cannot read the table of contents");
  if (hash_mismatch(p.entries_.data(), chunk_count * sizeof(ChunkEntry), toc_hash))
    return make_error(name, "table of contents checksum mismatch");
  for (const ChunkEntry& e : p.entries_) {
    if (e.offset < kHeaderBytes || e.offset > toc_offset || e.stored_bytes > toc_offset - e.offset ||
        e.raw_bytes > kMaxRawBytes || static_cast<int>(e.kind) >= kChunkKinds || (e.codec & ~kKnownCodecs) != 0 ||
        ((e.codec & kCodecQuantized) && e.kind != ChunkKind::kFineVertices && e.kind != ChunkKind::kCoarseVertices &&
         e.kind != ChunkKind::kAmbient && e.kind != ChunkKind::kAmbientCoarse) ||
        ((e.codec & kCodecTexelPredict) && e.kind != ChunkKind::kTexture && e.kind != ChunkKind::kTextureOcclusion &&
         e.kind != ChunkKind::kCbhAtlas))
      return make_error(name, p.describe(e) + ": entry out of range");
  }

  // The meta chunk: lod count, bounds, clusters.
  const ChunkEntry& meta_entry = p.entries_[0];
  if (meta_entry.kind != ChunkKind::kMeta) return make_error(name, "chunk 0 is not the meta chunk");
  auto meta = p.read_raw(meta_entry);
  if (!meta) return meta.error();
  Reader m{*meta};
  std::uint32_t lod_count = 0, cluster_count = 0, flags = 0;
  PackageInfo& info = p.info_;
  if (!m.get(lod_count) || !m.get(cluster_count) || !m.get(flags) || !m.get(info.max_cluster_radius) ||
      !m.get(info.bounds.min) || !m.get(info.bounds.max))
    return make_error(name, p.describe(meta_entry) + ": too short");
  if (!finite(info.bounds.min) || !finite(info.bounds.max))
    return make_error(name, p.describe(meta_entry) + ": non-finite bounds");
  if (lod_count < 1 || lod_count > 16) return make_error(name, p.describe(meta_entry) + ": bad LOD count");
  const bool textured = flags & kMetaHasTextures;
  const std::size_t per_cluster = 32 + std::size_t{lod_count} * 16 + (textured ? 12 : 0);  // an upper bound
  if (cluster_count > (meta->size() - m.at) / per_cluster)
    return make_error(name, p.describe(meta_entry) + ": " + std::to_string(cluster_count) + " clusters do not fit");
  info.lod_count = static_cast<int>(lod_count);
  info.has_uvs = flags & kMetaHasUvs;
  info.has_textures = textured;
  if ((flags & ~(kMetaHasUvs | kMetaHasTextures | kMetaHasOcclusion)) != 0 ||
      (!textured && (flags & kMetaHasOcclusion)))
    return make_error(name, p.describe(meta_entry) + ": unknown flags");
  info.clusters.resize(cluster_count);
  for (std::uint32_t c = 0; c < cluster_count; ++c) {
    ClusterInfo& ci = info.clusters[c];
    m.get(ci.bounds.center), m.get(ci.bounds.radius), m.get(ci.uv_min), m.get(ci.uv_max);
    if (!finite(ci.bounds.center) || !std::isfinite(ci.bounds.radius) || ci.bounds.radius < 0.0f ||
        !std::isfinite(ci.uv_min.x + ci.uv_min.y + ci.uv_max.x + ci.uv_max.y))
      return make_error(name, p.describe(meta_entry) + ": cluster " + std::to_string(c) + " has bad bounds");
    ci.lods.resize(lod_count);
    for (LodInfo& l : ci.lods) m.get(l.vertices), m.get(l.indices), m.get(l.acmr), m.get(l.atvr);
  }
  if (textured) {
    std::uint32_t channels = 0;
    if (!m.get(channels) || channels > 4 || (channels > 0) != bool(flags & kMetaHasOcclusion))
      return make_error(name, p.describe(meta_entry) + ": bad texture section");
    info.occlusion_channels = static_cast<int>(channels);
    std::uint32_t atlas = 0;
    if (!m.get(atlas) || atlas > std::uint32_t(kMaxTextureSize))
      return make_error(name, p.describe(meta_entry) + ": bad CBH atlas side");
    info.cbh_atlas_size = static_cast<int>(atlas);
    for (std::uint32_t c = 0; c < cluster_count; ++c) {
      ClusterInfo& ci = info.clusters[c];
      std::uint32_t side = 0;
      if (!m.get(side) || !m.get(ci.chart_texels) || !m.get(ci.stretch))
        return make_error(name, p.describe(meta_entry) + ": too short");
      // A power of two, at least 1 texel at the coarsest LOD, at most kMaxTextureSize.
      if (side < (1u << (lod_count - 1)) || side > std::uint32_t(kMaxTextureSize) || (side & (side - 1)) != 0)
        return make_error(name, p.describe(meta_entry) + ": cluster " + std::to_string(c) + " has a bad texture side " +
                                    std::to_string(side));
      // Infinite where a chart has a flipped or degenerate UV triangle (pb_texture::Chart::stretch).
      if (std::isnan(ci.stretch) || ci.stretch < 0.0f)
        return make_error(name, p.describe(meta_entry) + ": cluster " + std::to_string(c) + " has a bad stretch " +
                                    std::to_string(ci.stretch));
      ci.texture_size = static_cast<int>(side);
    }
  }
  if (!m.done()) return make_error(name, p.describe(meta_entry) + ": trailing bytes");

  // Every (cluster, LOD, kind) exactly once, its count as the meta chunk says.
  p.lookup_.assign(std::size_t{cluster_count} * lod_count * kChunkKinds, -1);
  for (std::size_t i = 1; i < p.entries_.size(); ++i) {
    const ChunkEntry& e = p.entries_[i];
    if (e.kind == ChunkKind::kCbh && e.cluster == kNoCluster && p.cbh_entry_ < 0) {
      p.cbh_entry_ = static_cast<std::int32_t>(i);
      continue;
    }
    if (e.kind == ChunkKind::kCbhAtlas && e.cluster == kNoCluster && p.atlas_entry_ < 0 && info.cbh_atlas_size > 0) {
      const auto side = std::uint64_t(info.cbh_atlas_size);
      if (e.count != side * side || e.raw_bytes != side * side * 8)
        return make_error(name, p.describe(e) + ": size does not match the meta chunk");
      p.atlas_entry_ = static_cast<std::int32_t>(i);
      continue;
    }
    if (e.kind == ChunkKind::kMeta || e.kind == ChunkKind::kCbh || e.kind == ChunkKind::kCbhAtlas ||
        e.cluster >= cluster_count || e.lod >= lod_count)
      return make_error(name, p.describe(e) + ": unexpected chunk");
    const LodInfo& l = info.clusters[e.cluster].lods[e.lod];
    std::uint32_t want = e.kind == ChunkKind::kIndices ? l.indices : l.vertices;
    const bool ambient = e.kind == ChunkKind::kAmbient || e.kind == ChunkKind::kAmbientCoarse;
    std::uint64_t element = e.kind == ChunkKind::kFineVertices || e.kind == ChunkKind::kCoarseVertices ? 32
                            : ambient                                                                  ? 16
                                                                                                       : 4;
    if (e.kind == ChunkKind::kTexture || e.kind == ChunkKind::kTextureOcclusion) {
      // Texels per image, as the meta chunk's texture section says.
      const bool occlusion = e.kind == ChunkKind::kTextureOcclusion;
      if (!info.has_textures || (occlusion && info.occlusion_channels == 0))
        return make_error(name, p.describe(e) + ": unexpected chunk (the meta chunk lists no such textures)");
      const int texture_side = info.clusters[e.cluster].texture_size;
      const TexelLayout layout = occlusion ? occlusion_layout(texture_side, e.lod, info.occlusion_channels)
                                           : texture_layout(texture_side, e.lod);
      want = static_cast<std::uint32_t>(layout.width * layout.height);
      element = layout.channels * layout.images;
    }
    info.has_ambient = info.has_ambient || ambient;
    if (e.count != want || std::uint64_t{e.count} * element != e.raw_bytes)
      return make_error(name, p.describe(e) + ": size does not match the meta chunk");
    std::int32_t& slot =
        p.lookup_[(std::size_t{e.cluster} * lod_count + e.lod) * kChunkKinds + static_cast<std::size_t>(e.kind)];
    if (slot >= 0) return make_error(name, p.describe(e) + ": duplicate chunk");
    slot = static_cast<std::int32_t>(i);
  }
  if (p.cbh_entry_ < 0) return make_error(name, "no coarse buffer hierarchy chunk");
  if (info.cbh_atlas_size > 0 && p.atlas_entry_ < 0)
    return make_error(name, "no CBH atlas chunk (the meta chunk lists one)");
  for (std::uint32_t c = 0; c < cluster_count; ++c)
    for (std::uint32_t lod = 0; lod < lod_count; ++lod)
      for (ChunkKind kind :
           {ChunkKind::kIndices, ChunkKind::kFineVertices, ChunkKind::kCoarseVertices, ChunkKind::kParents})
        if (!p.find(c, static_cast<int>(lod), kind))
          return make_error(name, "cluster " + std::to_string(c) + " LOD " + std::to_string(lod) + ": no " +
                                      to_string(kind) + " chunk");
  if (info.has_ambient)
    for (std::uint32_t c = 0; c < cluster_count; ++c)
      for (std::uint32_t lod = 0; lod < lod_count; ++lod)
        for (ChunkKind kind : {ChunkKind::kAmbient, ChunkKind::kAmbientCoarse})
          if (!p.find(c, static_cast<int>(lod), kind))
            return make_error(name, "cluster " + std::to_string(c) + " LOD " + std::to_string(lod) + ": no " +
                                        to_string(kind) + " chunk (other cluster LODs have one)");
  if (info.has_textures)
    for (std::uint32_t c = 0; c < cluster_count; ++c)
      for (std::uint32_t lod = 0; lod < lod_count; ++lod)
        for (ChunkKind kind : {ChunkKind::kTexture, ChunkKind::kTextureOcclusion})
          if ((kind == ChunkKind::kTexture || info.occlusion_channels > 0) && !p.find(c, static_cast<int>(lod), kind))
            return make_error(name, "cluster " + std::to_string(c) + " LOD " + std::to_string(lod) + ": no " +
                                        to_string(kind) + " chunk (the meta chunk lists textures)");
  return p;
}

std::uint64_t Package::texture_bytes(std::uint32_t cluster, int lod) const {
  if (!info_.has_textures || cluster >= info_.clusters.size() || lod < 0 || lod >= info_.lod_count) return 0;
  const int size = info_.clusters[cluster].texture_size;
  return texture_layout(size, lod).bytes() +
         (info_.occlusion_channels > 0 ? occlusion_layout(size, lod, info_.occlusion_channels).bytes() : 0);
}

Result<TextureLod> Package::read_texture(std::uint32_t cluster, int lod) const {
  if (!info_.has_textures) return make_error(path_.string(), "the package has no textures");
  if (cluster >= info_.clusters.size() || lod < 0 || lod >= info_.lod_count)
    return make_error(path_.string(), "no cluster " + std::to_string(cluster) + " LOD " + std::to_string(lod));
  const int side = info_.clusters[cluster].texture_size >> lod;
  auto raw = read_raw(*find(cluster, lod, ChunkKind::kTexture));  // open() checked it is there, of this size
  if (!raw) return raw.error();
  TextureLod out;
  out.albedo = Image8(side, side, 4);
  out.normal = Image8(side, side, 4);
  const std::size_t half = raw->size() / 2;
  std::memcpy(out.albedo.pixels.data(), raw->data(), half);
  std::memcpy(out.normal.pixels.data(), raw->data() + half, half);
  if (info_.occlusion_channels > 0) {
    const int o = occlusion_side(info_.clusters[cluster].texture_size, lod);
    auto occlusion = read_raw(*find(cluster, lod, ChunkKind::kTextureOcclusion));
    if (!occlusion) return occlusion.error();
    out.occlusion = Image8(o, o, info_.occlusion_channels);
    if (!occlusion->empty()) std::memcpy(out.occlusion.pixels.data(), occlusion->data(), occlusion->size());
  }
  return out;
}

Result<Package::CbhAtlas> Package::read_cbh_atlas() const {
  if (atlas_entry_ < 0) return make_error(path_.string(), "the package has no CBH atlas");
  auto raw = read_raw(entries_[static_cast<std::size_t>(atlas_entry_)]);  // open() checked its size
  if (!raw) return raw.error();
  const int side = info_.cbh_atlas_size;
  CbhAtlas out{Image8(side, side, 4), Image8(side, side, 4)};
  const std::size_t half = raw->size() / 2;
  std::memcpy(out.albedo.pixels.data(), raw->data(), half);
  std::memcpy(out.normal.pixels.data(), raw->data() + half, half);
  return out;
}

Result<pb_texture::TextureSet> Package::read_textures() const {
  if (!info_.has_textures) return make_error(path_.string(), "the package has no textures");
  pb_texture::TextureSet set;
  set.lod_count = info_.lod_count;
  set.clusters.resize(info_.clusters.size());
  for (std::uint32_t c = 0; c < info_.clusters.size(); ++c) {
    pb_texture::ClusterTexture& t = set.clusters[c];
    t.size = info_.clusters[c].texture_size;
    t.chart_texels = info_.clusters[c].chart_texels;
    t.stretch = info_.clusters[c].stretch;
    for (int lod = 0; lod < info_.lod_count; ++lod) {
      auto texture = read_texture(c, lod);
      if (!texture) return texture.error();
      t.albedo.push_back(std::move(texture->albedo));
      t.normal.push_back(std::move(texture->normal));
      if (auto* occlusion = occlusion_of(t); occlusion && info_.occlusion_channels > 0)
        occlusion->push_back(std::move(texture->occlusion));
    }
  }
  return set;
}

Result<LodBuffers> Package::read_lod(std::uint32_t cluster, int lod, bool textures) const {
  if (cluster >= info_.clusters.size() || lod < 0 || lod >= info_.lod_count)
    return make_error(path_.string(), "no cluster " + std::to_string(cluster) + " LOD " + std::to_string(lod));
  LodBuffers out;
  auto read_into = [&](ChunkKind kind, auto& vec) -> Result<void> {
    const ChunkEntry* e = find(cluster, lod, kind);
    auto raw = read_raw(*e);
    if (!raw) return raw.error();
    vec.resize(raw->size() / sizeof(vec[0]));
    if (!raw->empty()) std::memcpy(vec.data(), raw->data(), raw->size());
    return {};
  };
  if (auto r = read_into(ChunkKind::kIndices, out.indices); !r) return r.error();
  if (auto r = read_into(ChunkKind::kFineVertices, out.fine); !r) return r.error();
  if (auto r = read_into(ChunkKind::kCoarseVertices, out.coarse); !r) return r.error();
  if (auto r = read_into(ChunkKind::kParents, out.parent); !r) return r.error();
  if (info_.has_ambient) {
    if (auto r = read_into(ChunkKind::kAmbient, out.ambient); !r) return r.error();
    if (auto r = read_into(ChunkKind::kAmbientCoarse, out.ambient_coarse); !r) return r.error();
  }
  const auto vertices = static_cast<std::uint32_t>(out.fine.size());
  for (std::uint32_t i : out.indices)
    if (i >= vertices)
      return make_error(path_.string(), describe(*find(cluster, lod, ChunkKind::kIndices)) + ": index out of range");
  const std::uint32_t parent_vertices = info_.clusters[cluster].lods[std::min(lod + 1, info_.lod_count - 1)].vertices;
  for (std::uint32_t i : out.parent)
    if (i >= parent_vertices)
      return make_error(path_.string(), describe(*find(cluster, lod, ChunkKind::kParents)) + ": parent out of range");
  if (textures && info_.has_textures)
    for (int l = lod; l <= std::min(lod + 1, info_.lod_count - 1); ++l) {
      auto texture = read_texture(cluster, l);
      if (!texture) return texture.error();
      out.textures.push_back(std::move(*texture));
    }
  return out;
}

Result<cbh::CoarseBuffer> Package::read_cbh() const {
  const ChunkEntry& e = entries_[static_cast<std::size_t>(cbh_entry_)];
  auto raw = read_raw(e);
  if (!raw) return raw.error();
  const std::string where = path_.string();
  auto bad = [&](const std::string& what) { return make_error(where, describe(e) + ": " + what); };
  Reader r{*raw};
  cbh::CoarseBuffer out;
  out.lod_count = info_.lod_count;
  std::uint32_t node_count = 0;
  if (!r.get(node_count) || !r.get(out.tree.root)) return bad("too short");
  const std::size_t n = info_.clusters.size();
  if (node_count != (n == 0 ? 0 : 2 * n - 1) || out.tree.root != std::int32_t(node_count) - 1)
    return bad("tree does not match the cluster count");
  out.tree.nodes.resize(node_count);
  for (cbh::Node& node : out.tree.nodes)
    if (!r.get(node.bounds.center) || !r.get(node.bounds.radius) || !r.get(node.left) || !r.get(node.right) ||
        !r.get(node.first_cluster) || !r.get(node.cluster_count) || !r.get(node.first_index) ||
        !r.get(node.index_count))
      return bad("too short");
  std::uint32_t vertex_count = 0, index_count = 0, ambient_count = 0;
  if (!r.get_all(out.tree.cluster_order, n) || !r.get(vertex_count) || !r.get_all(out.vertices, vertex_count) ||
      !r.get(index_count) || !r.get_all(out.indices, index_count) || !r.get(ambient_count) ||
      (ambient_count != 0 && ambient_count != vertex_count) || !r.get_all(out.ambient, ambient_count) || !r.done())
    return bad("sizes do not add up");
  // Structure: children before parents, ranges inside the buffers, indices inside the vertices.
  for (std::size_t i = 0; i < node_count; ++i) {
    const cbh::Node& node = out.tree.nodes[i];
    const bool leaf = i < n;
    if (leaf != (node.left < 0) ||
        (!leaf && (node.left >= std::int32_t(i) || node.right >= std::int32_t(i) || node.right < 0 || node.left < 0)) ||
        node.first_cluster > n || node.cluster_count > n - node.first_cluster || node.first_index > index_count ||
        node.index_count > index_count - node.first_index)
      return bad("node " + std::to_string(i) + " out of range");
  }
  out.cluster_first_index.resize(n);
  out.cluster_index_count.resize(n);
  for (std::uint32_t c = 0; c < n; ++c) {
    const std::uint32_t slot = out.tree.nodes[c].first_cluster;
    if (slot >= n || out.tree.cluster_order[slot] != c) return bad("leaf order is not a permutation");
    out.cluster_first_index[c] = out.tree.nodes[c].first_index;
    out.cluster_index_count[c] = out.tree.nodes[c].index_count;
  }
  for (std::uint32_t i : out.indices)
    if (i >= vertex_count) return bad("index out of range");
  return out;
}

Result<pb_geometry::ProgressiveMesh> Package::read_all() const {
  pb_geometry::ProgressiveMesh mesh;
  mesh.lod_count = info_.lod_count;
  mesh.has_uvs = info_.has_uvs;
  mesh.max_cluster_radius = info_.max_cluster_radius;
  mesh.bounds = info_.bounds;
  mesh.clusters.resize(info_.clusters.size());
  for (std::uint32_t c = 0; c < mesh.clusters.size(); ++c) {
    mesh.clusters[c].bounds = info_.clusters[c].bounds;
    for (int lod = 0; lod < info_.lod_count; ++lod) {
      auto buffers = read_lod(c, lod);
      if (!buffers) return buffers.error();
      pb_geometry::ClusterLod l;
      l.fine = std::move(buffers->fine);
      l.coarse = std::move(buffers->coarse);
      l.indices = std::move(buffers->indices);
      l.parent = std::move(buffers->parent);
      l.ambient = std::move(buffers->ambient);
      l.ambient_coarse = std::move(buffers->ambient_coarse);
      l.acmr = info_.clusters[c].lods[static_cast<std::size_t>(lod)].acmr;
      l.atvr = info_.clusters[c].lods[static_cast<std::size_t>(lod)].atvr;
      mesh.clusters[c].lods.push_back(std::move(l));
    }
  }
  return mesh;
}

}  // namespace ictinus::streaming
