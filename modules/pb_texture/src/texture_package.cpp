// Texture package IO (.ipt, layout in texture_package.hpp).
#include <ictinus/pb_texture/texture_package.hpp>

#include <ictinus/core/output_file.hpp>

#define XXH_INLINE_ALL  // header-only: no library to link
#include <xxhash.h>

#include <bit>
#include <cstring>
#include <fstream>
#include <string>

namespace ictinus::pb_texture {
namespace {

static_assert(std::endian::native == std::endian::little, "the package format is little-endian");

constexpr char kMagic[4] = {'I', 'P', 'T', '0'};
constexpr std::uint32_t kMaxLods = 16;
constexpr std::uint32_t kMaxSize = 1u << 15;

// A block's checksum: XXH64 (seed 0) from version 3 on, as the .ipb's chunks;
// versions 1 and 2 stored FNV-1a 64.
std::uint64_t checksum(std::uint32_t version, const std::uint8_t* data, std::size_t size) {
  if (version >= 3) return XXH64(data, size, 0);
  std::uint64_t hash = 14695981039346656037ull;
  for (std::size_t i = 0; i < size; ++i) hash = (hash ^ data[i]) * 1099511628211ull;
  return hash;
}

template <typename T>
void put(std::vector<std::uint8_t>& out, const T& value) {
  const auto* p = reinterpret_cast<const std::uint8_t*>(&value);
  out.insert(out.end(), p, p + sizeof(T));
}

constexpr std::uint32_t kFlagOcclusion = 1;

// Bytes of one (cluster, LOD) block of side `side`: albedo and normals RGBA, then
// with AO its (side / 2)^2 one-channel level.
std::uint64_t block_bytes(std::uint64_t side, bool occlusion) {
  return 8 * side * side + (occlusion ? (side / 2) * (side / 2) : 0);
}

struct Block {
  std::uint64_t offset = 0, bytes = 0, checksum = 0;
};

// The header, cluster table and block table, checked against the file size.
struct Directory {
  std::uint32_t version = 0;
  std::uint32_t lod_count = 0;
  bool occlusion = false;  // version 2, flag bit 0: each block also holds the AO level
  std::vector<std::uint32_t> sizes, chart_texels;
  std::vector<float> stretch;
  std::vector<Block> blocks;  // cluster * lod_count + lod
};

Result<Directory> read_directory(std::ifstream& in, const std::string& subject) {
  in.seekg(0, std::ios::end);
  const std::uint64_t file_size = std::uint64_t(in.tellg());
  in.seekg(0);
  auto read = [&](void* data, std::size_t bytes) {
    return bool(in.read(static_cast<char*>(data), std::streamsize(bytes)));
  };
  char magic[4];
  std::uint32_t version = 0, clusters = 0;
  Directory d;
  if (!read(magic, 4) || std::memcmp(magic, kMagic, 4) != 0) return make_error(subject, "not a texture package (.ipt)");
  if (!read(&version, 4)) return make_error(subject, "truncated header");
  if (version < 1 || version > kTexturePackageVersion)
    return make_error(subject, "version " + std::to_string(version) + ", this reader reads versions 1 to " +
                                   std::to_string(kTexturePackageVersion));
  d.version = version;
  if (!read(&d.lod_count, 4) || !read(&clusters, 4)) return make_error(subject, "truncated header");
  std::uint32_t flags = 0;
  if (version >= 2 && !read(&flags, 4)) return make_error(subject, "truncated header");
  if (flags & ~kFlagOcclusion) return make_error(subject, "unknown flags " + std::to_string(flags));
  d.occlusion = (flags & kFlagOcclusion) != 0;
  const std::uint64_t header = version >= 2 ? 20 : 16;
  if (d.lod_count < 1 || d.lod_count > kMaxLods)
    return make_error(subject, "lod_count " + std::to_string(d.lod_count) + " is outside [1, 16]");
  const std::uint64_t table = std::uint64_t(clusters) * (12 + std::uint64_t(d.lod_count) * 24);
  if (header + table > file_size)
    return make_error(subject, std::to_string(clusters) + " clusters need a " + std::to_string(table) +
                                   "-byte table, the file has " + std::to_string(file_size) + " bytes");
  d.sizes.resize(clusters);
  d.chart_texels.resize(clusters);
  d.stretch.resize(clusters);
  for (std::uint32_t c = 0; c < clusters; ++c) {
    if (!read(&d.sizes[c], 4) || !read(&d.chart_texels[c], 4) || !read(&d.stretch[c], 4))
      return make_error(subject, "truncated cluster table");
    const std::uint32_t s = d.sizes[c];
    if (s == 0 || s > kMaxSize || (s & (s - 1)) != 0 || s < (1u << (d.lod_count - 1)))
      return make_error(subject, "cluster " + std::to_string(c) + ": texture size " + std::to_string(s) +
                                     " is not a power of two in [2^(lod_count-1), 32768]");
  }
  d.blocks.resize(std::size_t(clusters) * d.lod_count);
  for (std::size_t i = 0; i < d.blocks.size(); ++i) {
    Block& b = d.blocks[i];
    if (!read(&b.offset, 8) || !read(&b.bytes, 8) || !read(&b.checksum, 8))
      return make_error(subject, "truncated block table");
    const std::uint64_t side = d.sizes[i / d.lod_count] >> (i % d.lod_count);
    const std::uint64_t needed = block_bytes(side, d.occlusion);
    if (d.occlusion && side < 2)
      return make_error(subject, "cluster " + std::to_string(i / d.lod_count) + ": texture size " +
                                     std::to_string(d.sizes[i / d.lod_count]) + " leaves LOD " +
                                     std::to_string(i % d.lod_count) + " no AO texel");
    if (b.bytes != needed)
      return make_error(subject, "cluster " + std::to_string(i / d.lod_count) + " LOD " +
                                     std::to_string(i % d.lod_count) + ": block of " + std::to_string(b.bytes) +
                                     " bytes, a " + std::to_string(side) + "^2 level needs " + std::to_string(needed));
    if (b.offset > file_size || b.bytes > file_size - b.offset)
      return make_error(subject, "cluster " + std::to_string(i / d.lod_count) + " LOD " +
                                     std::to_string(i % d.lod_count) + ": block past the end of the file");
  }
  return d;
}

Result<std::pair<Image8, Image8>> read_block(std::ifstream& in, const std::string& subject, std::uint32_t version,
                                             const Block& b, int side, bool has_occlusion, Image8* occlusion,
                                             const std::string& what) {
  std::vector<std::uint8_t> bytes(b.bytes);
  in.seekg(std::streamoff(b.offset));
  if (!in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(bytes.size())))
    return make_error(subject, what + ": truncated block");
  if (checksum(version, bytes.data(), bytes.size()) != b.checksum)
    return make_error(subject, what + ": checksum mismatch");
  std::pair<Image8, Image8> out{Image8(side, side, 4), Image8(side, side, 4)};
  const std::size_t level = 4 * std::size_t(side) * std::size_t(side);
  std::memcpy(out.first.pixels.data(), bytes.data(), level);
  std::memcpy(out.second.pixels.data(), bytes.data() + level, level);
  if (occlusion) {
    *occlusion = Image8();
    if (has_occlusion) {
      *occlusion = Image8(side / 2, side / 2, 1);
      std::memcpy(occlusion->pixels.data(), bytes.data() + 2 * level, occlusion->pixels.size());
    }
  }
  return out;
}

}  // namespace

Result<void> write_texture_package(const std::filesystem::path& path, const TextureSet& textures) {
  const std::string subject = path.string();
  if (textures.lod_count < 1 || textures.lod_count > int(kMaxLods))
    return make_error(subject, "lod_count " + std::to_string(textures.lod_count) + " is outside [1, 16]");
  const std::uint32_t lods = std::uint32_t(textures.lod_count);
  // AO in the package if every cluster has it; none may have it otherwise.
  const bool occlusion = !textures.clusters.empty() && !textures.clusters.front().occlusion.empty();
  std::vector<std::uint8_t> head(4);
  std::memcpy(head.data(), kMagic, 4);
  put(head, kTexturePackageVersion);
  put(head, lods);
  put(head, std::uint32_t(textures.clusters.size()));
  put(head, occlusion ? kFlagOcclusion : 0u);
  for (const ClusterTexture& c : textures.clusters) {
    put(head, std::uint32_t(c.size));
    put(head, std::uint32_t(c.chart_texels));
    put(head, c.stretch);
  }
  const std::uint64_t data_start = head.size() + textures.clusters.size() * lods * 24;
  std::vector<std::uint8_t> data;
  for (std::size_t c = 0; c < textures.clusters.size(); ++c) {
    const ClusterTexture& t = textures.clusters[c];
    if (t.albedo.size() != lods || t.normal.size() != lods)
      return make_error(subject, "cluster " + std::to_string(c) + " has " + std::to_string(t.albedo.size()) +
                                     " texture LODs, not " + std::to_string(lods));
    if (t.occlusion.size() != (occlusion ? lods : 0u))
      return make_error(subject, "cluster " + std::to_string(c) + " has " + std::to_string(t.occlusion.size()) +
                                     " AO LODs, cluster 0 has " + std::to_string(occlusion ? lods : 0u));
    for (std::uint32_t lod = 0; lod < lods; ++lod) {
      const Image8& a = t.albedo[lod];
      const Image8& n = t.normal[lod];
      const int side = t.size >> lod;
      if (a.width != side || a.height != side || a.channels != 4 || n.width != side || n.height != side ||
          n.channels != 4)
        return make_error(subject, "cluster " + std::to_string(c) + " LOD " + std::to_string(lod) + " is not two " +
                                       std::to_string(side) + "^2 RGBA images");
      if (occlusion) {
        const Image8& o = t.occlusion[lod];
        if (side < 2 || o.width != side / 2 || o.height != side / 2 || o.channels != 1)
          return make_error(subject, "cluster " + std::to_string(c) + " LOD " + std::to_string(lod) + " AO is not a " +
                                         std::to_string(side / 2) + "^2 one-channel image");
      }
      const std::uint64_t offset = data_start + data.size();
      data.insert(data.end(), a.pixels.begin(), a.pixels.end());
      data.insert(data.end(), n.pixels.begin(), n.pixels.end());
      if (occlusion) data.insert(data.end(), t.occlusion[lod].pixels.begin(), t.occlusion[lod].pixels.end());
      const std::uint64_t bytes = data_start + data.size() - offset;
      put(head, offset);
      put(head, bytes);
      put(head, checksum(kTexturePackageVersion, data.data() + (offset - data_start), bytes));
    }
  }
  OutputFile out(path);
  {
    std::ofstream stream(out.temporary(), std::ios::binary | std::ios::trunc);
    stream.write(reinterpret_cast<const char*>(head.data()), std::streamsize(head.size()));
    stream.write(reinterpret_cast<const char*>(data.data()), std::streamsize(data.size()));
    stream.flush();
    if (!stream) return make_error(subject, "cannot write the file (does the folder exist? is the disk full?)");
  }
  return out.commit();
}

Result<TextureSet> read_texture_package(const std::filesystem::path& path) {
  const std::string subject = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(subject, "cannot open the file");
  auto d = read_directory(in, subject);
  if (!d) return d.error();
  TextureSet set;
  set.lod_count = int(d->lod_count);
  set.clusters.resize(d->sizes.size());
  for (std::size_t c = 0; c < d->sizes.size(); ++c) {
    ClusterTexture& t = set.clusters[c];
    t.size = int(d->sizes[c]);
    t.chart_texels = d->chart_texels[c];
    t.stretch = d->stretch[c];
    for (std::uint32_t lod = 0; lod < d->lod_count; ++lod) {
      Image8 ao;
      auto block = read_block(in, subject, d->version, d->blocks[c * d->lod_count + lod], t.size >> lod, d->occlusion,
                              &ao, "cluster " + std::to_string(c) + " LOD " + std::to_string(lod));
      if (!block) return block.error();
      t.albedo.push_back(std::move(block->first));
      t.normal.push_back(std::move(block->second));
      if (d->occlusion) t.occlusion.push_back(std::move(ao));
    }
  }
  return set;
}

Result<std::pair<Image8, Image8>> read_texture_lod(const std::filesystem::path& path, std::uint32_t cluster, int lod,
                                                   Image8* occlusion) {
  const std::string subject = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(subject, "cannot open the file");
  auto d = read_directory(in, subject);
  if (!d) return d.error();
  if (cluster >= d->sizes.size() || lod < 0 || lod >= int(d->lod_count))
    return make_error(subject, "no cluster " + std::to_string(cluster) + " LOD " + std::to_string(lod) + " (" +
                                   std::to_string(d->sizes.size()) + " clusters, " + std::to_string(d->lod_count) +
                                   " LODs)");
  return read_block(in, subject, d->version, d->blocks[cluster * d->lod_count + std::uint32_t(lod)],
                    int(d->sizes[cluster] >> lod), d->occlusion, occlusion,
                    "cluster " + std::to_string(cluster) + " LOD " + std::to_string(lod));
}

}  // namespace ictinus::pb_texture
