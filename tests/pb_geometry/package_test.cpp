// Package IO: a write -> read round trip is bitwise equal; a truncated file, a
// flipped byte, or a header whose counts lie give an error naming the file, never
// a crash or a huge allocation.
#include "test_meshes.hpp"

#include <ictinus/pb_geometry/build.hpp>
#include <ictinus/pb_geometry/package.hpp>

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <sstream>

namespace ictinus::pb_geometry {
namespace {

namespace fs = std::filesystem;

fs::path temp_path(const std::string& name) {
  const fs::path dir = fs::path(testing::TempDir()) / "ictinus_pb_package_test";
  fs::create_directories(dir);
  return dir / name;
}

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_bytes(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
}

std::uint64_t fnv1a64(const std::string& bytes, std::size_t from) {
  std::uint64_t h = 14695981039346656037ull;
  for (std::size_t i = from; i < bytes.size(); ++i) h = (h ^ std::uint8_t(bytes[i])) * 1099511628211ull;
  return h;
}

constexpr std::size_t kHeader = 64;  // see package.hpp

const ProgressiveMesh& sample() {
  static const ProgressiveMesh pm = [] {
    BuildOptions options;
    options.cluster_triangles = 256;
    options.lod_count = 3;
    auto built = build_progressive_mesh(testing_meshes::uv_grid(24), options);
    EXPECT_TRUE(built.ok());
    return built.ok() ? std::move(built.value()) : ProgressiveMesh{};
  }();
  return pm;
}

template <typename T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

TEST(PbPackage, RoundTripIsBitwiseEqual) {
  const ProgressiveMesh& pm = sample();
  ASSERT_GT(pm.clusters.size(), 1u);
  const fs::path path = temp_path("round_trip.ipb");
  ASSERT_TRUE(write_package(path, pm).ok());
  auto back = read_package(path);
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->lod_count, pm.lod_count);
  EXPECT_EQ(back->has_uvs, pm.has_uvs);
  EXPECT_EQ(back->max_cluster_radius, pm.max_cluster_radius);
  EXPECT_EQ(back->bounds.min, pm.bounds.min);
  EXPECT_EQ(back->bounds.max, pm.bounds.max);
  ASSERT_EQ(back->clusters.size(), pm.clusters.size());
  for (std::size_t c = 0; c < pm.clusters.size(); ++c) {
    EXPECT_EQ(back->clusters[c].bounds.center, pm.clusters[c].bounds.center);
    EXPECT_EQ(back->clusters[c].bounds.radius, pm.clusters[c].bounds.radius);
    for (std::size_t i = 0; i < pm.clusters[c].lods.size(); ++i) {
      const ClusterLod &a = pm.clusters[c].lods[i], &b = back->clusters[c].lods[i];
      EXPECT_TRUE(same_bytes(a.fine, b.fine));
      EXPECT_TRUE(same_bytes(a.coarse, b.coarse));
      EXPECT_EQ(a.indices, b.indices);
      EXPECT_EQ(a.parent, b.parent);
      EXPECT_EQ(a.acmr, b.acmr);
      EXPECT_EQ(a.atvr, b.atvr);
    }
  }
}

TEST(PbPackage, TruncatedFileIsAnError) {
  const fs::path path = temp_path("whole.ipb"), cut = temp_path("cut.ipb");
  ASSERT_TRUE(write_package(path, sample()).ok());
  const std::string bytes = read_bytes(path);
  for (std::size_t size : {std::size_t(0), std::size_t(3), std::size_t(20), kHeader - 1, kHeader, kHeader + 17,
                           bytes.size() / 2, bytes.size() - 1}) {
    write_bytes(cut, bytes.substr(0, size));
    auto result = read_package(cut);
    ASSERT_FALSE(result.ok()) << "cut at " << size;
    EXPECT_EQ(result.error().message.rfind(cut.string() + ": ", 0), 0u) << result.error().message;
  }
}

TEST(PbPackage, FlippedByteIsAnError) {
  const fs::path path = temp_path("whole.ipb"), bad = temp_path("flipped.ipb");
  ASSERT_TRUE(write_package(path, sample()).ok());
  const std::string bytes = read_bytes(path);
  for (std::size_t at : {std::size_t(1), std::size_t(5), std::size_t(13), std::size_t(49), kHeader + 3,
                         bytes.size() / 3, bytes.size() - 2}) {
    std::string corrupt = bytes;
    corrupt[at] = char(corrupt[at] ^ 0x5a);
    write_bytes(bad, corrupt);
    auto result = read_package(bad);
    // Bytes 24..47 are radius and bounds: not checked by the format, any value reads.
    if (at >= 20 && at < 48) continue;
    ASSERT_FALSE(result.ok()) << "flipped byte " << at;
    EXPECT_EQ(result.error().message.rfind(bad.string() + ": ", 0), 0u) << result.error().message;
  }
}

// Counts that lie, with a checksum that matches: refused by the size checks, not
// by allocating what the counts ask for.
TEST(PbPackage, LyingCountsAreRefusedWithoutAllocating) {
  const fs::path path = temp_path("whole.ipb"), bad = temp_path("lying.ipb");
  ASSERT_TRUE(write_package(path, sample()).ok());
  const std::string bytes = read_bytes(path);

  std::string huge_clusters = bytes;
  const std::uint32_t lots = 0xffffffffu;
  std::memcpy(&huge_clusters[16], &lots, 4);  // cluster_count
  write_bytes(bad, huge_clusters);
  auto result = read_package(bad);
  ASSERT_FALSE(result.ok());
  EXPECT_NE(result.error().message.find("clusters cannot fit"), std::string::npos) << result.error().message;

  std::string huge_vertices = bytes;
  std::memcpy(&huge_vertices[kHeader + 16], &lots, 4);  // cluster 0, LOD 0 vertex_count
  const std::uint64_t checksum = fnv1a64(huge_vertices, kHeader);
  std::memcpy(&huge_vertices[kHeader - 8], &checksum, 8);
  write_bytes(bad, huge_vertices);
  result = read_package(bad);
  ASSERT_FALSE(result.ok());
  EXPECT_NE(result.error().message.find("cluster 0 LOD 0"), std::string::npos) << result.error().message;
}

TEST(PbPackage, MissingFileAndWrongMagic) {
  auto missing = read_package(temp_path("does_not_exist.ipb"));
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("does_not_exist.ipb: "), std::string::npos);
  const fs::path text = temp_path("text.ipb");
  write_bytes(text, std::string(200, 'x'));
  auto wrong = read_package(text);
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.error().message.find("bad magic"), std::string::npos);
}

}  // namespace
}  // namespace ictinus::pb_geometry
