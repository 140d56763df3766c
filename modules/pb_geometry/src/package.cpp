// Package IO (.ipb, layout in package.hpp). The reader loads the file, checks the
// header and the checksum, then parses with a cursor that refuses any count whose
// bytes are not there, so nothing it allocates is larger than the file itself.
#include <ictinus/pb_geometry/package.hpp>

#include <bit>
#include <cstring>
#include <fstream>
#include <string>
#include <system_error>

namespace ictinus::pb_geometry {
namespace {

static_assert(std::endian::native == std::endian::little, "the package format is little-endian");

constexpr char kMagic[4] = {'I', 'P', 'B', '0'};
constexpr std::uint32_t kFlagHasUvs = 1;
constexpr std::size_t kHeaderBytes = 4 + 4 * 4 + 4 + 6 * 4 + 8 + 8;
constexpr std::uint32_t kMaxLods = 16;

// FNV-1a, 64 bit (Fowler, Noll, Vo): cheap, and any flipped byte changes it.
std::uint64_t fnv1a64(const std::uint8_t* data, std::size_t size) {
  std::uint64_t hash = 14695981039346656037ull;
  for (std::size_t i = 0; i < size; ++i) hash = (hash ^ data[i]) * 1099511628211ull;
  return hash;
}

class Writer {
 public:
  template <typename T>
  void put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    append(&value, sizeof(T));
  }
  template <typename T>
  void put_array(const std::vector<T>& values) {
    append(values.data(), values.size() * sizeof(T));
  }
  std::vector<std::uint8_t> bytes;

 private:
  void append(const void* data, std::size_t size) {
    if (size == 0) return;
    const std::size_t at = bytes.size();
    bytes.resize(at + size);
    std::memcpy(bytes.data() + at, data, size);
  }
};

class Reader {
 public:
  Reader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  std::size_t left() const { return size_ - offset_; }
  template <typename T>
  bool get(T& value) {
    if (left() < sizeof(T)) return false;
    std::memcpy(&value, data_ + offset_, sizeof(T));
    offset_ += sizeof(T);
    return true;
  }
  // Checks count * sizeof(T) against the bytes left before allocating.
  template <typename T>
  bool get_array(std::vector<T>& values, std::size_t count) {
    if (count > left() / sizeof(T)) return false;
    values.resize(count);
    std::memcpy(values.data(), data_ + offset_, count * sizeof(T));
    offset_ += count * sizeof(T);
    return true;
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t offset_ = 0;
};

std::string kib(std::size_t bytes) { return std::to_string((bytes + 1023) / 1024) + " KiB"; }

}  // namespace

Result<void> write_package(const std::filesystem::path& path, const ProgressiveMesh& mesh) {
  const std::string subject = path.string();
  Writer payload;
  for (const Cluster& cluster : mesh.clusters) {
    payload.put(cluster.bounds.center);
    payload.put(cluster.bounds.radius);
    if (cluster.lods.size() != std::size_t(mesh.lod_count))
      return make_error(subject, "cluster has " + std::to_string(cluster.lods.size()) + " LODs, the mesh " +
                                     std::to_string(mesh.lod_count));
    for (const ClusterLod& lod : cluster.lods) {
      if (lod.coarse.size() != lod.fine.size() || lod.parent.size() != lod.fine.size())
        return make_error(subject, "a LOD's coarse or parent buffer differs in size from its fine buffer");
      payload.put(std::uint32_t(lod.fine.size()));
      payload.put(std::uint32_t(lod.indices.size()));
      payload.put(lod.acmr);
      payload.put(lod.atvr);
      payload.put_array(lod.fine);
      payload.put_array(lod.coarse);
      payload.put_array(lod.indices);
      payload.put_array(lod.parent);
    }
  }
  Writer header;
  header.put(kMagic);
  header.put(kPackageVersion);
  header.put(mesh.has_uvs ? kFlagHasUvs : 0u);
  header.put(std::uint32_t(mesh.lod_count));
  header.put(std::uint32_t(mesh.clusters.size()));
  header.put(mesh.max_cluster_radius);
  header.put(mesh.bounds.min);
  header.put(mesh.bounds.max);
  header.put(std::uint64_t(payload.bytes.size()));
  header.put(fnv1a64(payload.bytes.data(), payload.bytes.size()));

  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return make_error(subject, "cannot open for writing");
  out.write(reinterpret_cast<const char*>(header.bytes.data()), std::streamsize(header.bytes.size()));
  out.write(reinterpret_cast<const char*>(payload.bytes.data()), std::streamsize(payload.bytes.size()));
  out.close();
  if (!out) return make_error(subject, "write failed");
  return {};
}

Result<ProgressiveMesh> read_package(const std::filesystem::path& path) {
  const std::string subject = path.string();
  std::error_code ec;
  const auto file_size = std::filesystem::file_size(path, ec);
  if (ec) return make_error(subject, "cannot read (" + ec.message() + ")");
  std::vector<std::uint8_t> bytes(file_size);
  {
    std::ifstream in(path, std::ios::binary);
    if (!in || !in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(bytes.size())))
      return make_error(subject, "cannot read");
  }
  if (bytes.size() < kHeaderBytes)
    return make_error(subject, "truncated header (" + std::to_string(bytes.size()) + " bytes, need " +
                                   std::to_string(kHeaderBytes) + ")");
  Reader header(bytes.data(), kHeaderBytes);
  char magic[4];
  std::uint32_t version = 0, flags = 0, lod_count = 0, cluster_count = 0;
  std::uint64_t payload_bytes = 0, checksum = 0;
  ProgressiveMesh mesh;
  header.get(magic);
  header.get(version);
  header.get(flags);
  header.get(lod_count);
  header.get(cluster_count);
  header.get(mesh.max_cluster_radius);
  header.get(mesh.bounds.min);
  header.get(mesh.bounds.max);
  header.get(payload_bytes);
  header.get(checksum);
  if (std::memcmp(magic, kMagic, 4) != 0) return make_error(subject, "not a progressive-buffer package (bad magic)");
  if (version != kPackageVersion)
    return make_error(subject, "package version " + std::to_string(version) + ", this reader knows " +
                                   std::to_string(kPackageVersion));
  if (payload_bytes != bytes.size() - kHeaderBytes)
    return make_error(subject, "payload is " + std::to_string(bytes.size() - kHeaderBytes) + " bytes, header says " +
                                   std::to_string(payload_bytes) + " (truncated or padded)");
  const std::uint8_t* payload = bytes.data() + kHeaderBytes;
  if (fnv1a64(payload, std::size_t(payload_bytes)) != checksum)
    return make_error(subject, "checksum mismatch (corrupted)");
  if (lod_count < 1 || lod_count > kMaxLods)
    return make_error(subject, "lod_count " + std::to_string(lod_count) + " is outside [1, 16]");
  mesh.lod_count = int(lod_count);
  mesh.has_uvs = (flags & kFlagHasUvs) != 0;

  Reader in(payload, std::size_t(payload_bytes));
  constexpr std::size_t kMinClusterBytes = 16 + 16;  // a sphere and one empty LOD
  if (cluster_count > in.left() / kMinClusterBytes)
    return make_error(subject, std::to_string(cluster_count) + " clusters cannot fit in " + kib(in.left()));
  mesh.clusters.resize(cluster_count);
  for (std::uint32_t c = 0; c < cluster_count; ++c) {
    Cluster& cluster = mesh.clusters[c];
    const std::string where = "cluster " + std::to_string(c);
    if (!in.get(cluster.bounds.center) || !in.get(cluster.bounds.radius))
      return make_error(subject, where + ": truncated bounds");
    cluster.lods.resize(lod_count);
    for (std::uint32_t l = 0; l < lod_count; ++l) {
      ClusterLod& lod = cluster.lods[l];
      const std::string at = where + " LOD " + std::to_string(l);
      std::uint32_t vertex_count = 0, index_count = 0;
      if (!in.get(vertex_count) || !in.get(index_count) || !in.get(lod.acmr) || !in.get(lod.atvr))
        return make_error(subject, at + ": truncated LOD header");
      const std::size_t need = std::size_t(vertex_count) * (2 * sizeof(PbVertex) + 4) + std::size_t(index_count) * 4;
      if (need > in.left())
        return make_error(subject, at + ": " + std::to_string(vertex_count) + " vertices and " +
                                       std::to_string(index_count) + " indices need " + kib(need) + ", " +
                                       kib(in.left()) + " left");
      if (index_count % 3 != 0)
        return make_error(subject, at + ": index count " + std::to_string(index_count) + " is not a multiple of 3");
      in.get_array(lod.fine, vertex_count);
      in.get_array(lod.coarse, vertex_count);
      in.get_array(lod.indices, index_count);
      in.get_array(lod.parent, vertex_count);
      for (std::uint32_t i : lod.indices)
        if (i >= vertex_count) return make_error(subject, at + ": index " + std::to_string(i) + " out of range");
    }
    for (std::uint32_t l = 0; l < lod_count; ++l) {
      const std::size_t limit = l + 1 < lod_count ? cluster.lods[l + 1].fine.size() : cluster.lods[l].fine.size();
      for (std::uint32_t p : cluster.lods[l].parent)
        if (p >= limit)
          return make_error(subject,
                            where + " LOD " + std::to_string(l) + ": parent " + std::to_string(p) + " out of range");
    }
  }
  if (in.left() != 0)
    return make_error(subject, std::to_string(in.left()) + " unexpected bytes after the last cluster");
  return mesh;
}

}  // namespace ictinus::pb_geometry
