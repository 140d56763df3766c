// streaming package: exact round trip, and a reader that survives every flipped
// byte and every truncation with an error that names the file (and the chunk).
#include <ictinus/streaming/package.hpp>

#include "../pb_geometry/test_meshes.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <tuple>

namespace fs = std::filesystem;
using namespace ictinus;
using namespace ictinus::streaming;

namespace {

class PackageTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto pm = pb_geometry::build_progressive_mesh(pb_geometry::testing_meshes::icosphere(4),
                                                  {.lod_count = 3, .cluster_triangles = 512});
    ASSERT_TRUE(pm) << pm.error().message;
    mesh_ = new pb_geometry::ProgressiveMesh(std::move(*pm));
    auto coarse = cbh::build_coarse_buffer(*mesh_);
    ASSERT_TRUE(coarse) << coarse.error().message;
    coarse_ = new cbh::CoarseBuffer(std::move(*coarse));
  }
  static void TearDownTestSuite() {
    delete mesh_;
    delete coarse_;
  }
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ictinus_package_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::create_directories(dir_);
    path_ = dir_ / "sphere.ipb";
    auto written = write_package(path_, *mesh_, *coarse_);
    ASSERT_TRUE(written) << written.error().message;
    report_ = *written;
    std::ifstream in(path_, std::ios::binary);
    bytes_.assign(std::istreambuf_iterator<char>(in), {});
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Writes `bytes` to a file and tries to read everything from it.
  Result<void> read_everything(const std::vector<char>& bytes) const {
    const fs::path p = dir_ / "damaged.ipb";
    std::ofstream(p, std::ios::binary | std::ios::trunc).write(bytes.data(), std::streamsize(bytes.size()));
    auto package = Package::open(p);
    if (!package) return package.error();
    auto all = package->read_all();
    if (!all) return all.error();
    auto coarse = package->read_cbh();
    if (!coarse) return coarse.error();
    return {};
  }

  static pb_geometry::ProgressiveMesh* mesh_;
  static cbh::CoarseBuffer* coarse_;
  fs::path dir_, path_;
  WriteReport report_;
  std::vector<char> bytes_;
};
pb_geometry::ProgressiveMesh* PackageTest::mesh_ = nullptr;
cbh::CoarseBuffer* PackageTest::coarse_ = nullptr;

// The same triangles in the same order and winding; meshoptimizer's index codec may
// rotate a triangle's corners (its documented behaviour), nothing else.
bool same_triangles(const std::vector<std::uint32_t>& a, const std::vector<std::uint32_t>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t t = 0; t < a.size(); t += 3) {
    bool match = false;
    for (int r = 0; r < 3 && !match; ++r)
      match = a[t] == b[t + std::size_t(r)] && a[t + 1] == b[t + std::size_t((r + 1) % 3)] &&
              a[t + 2] == b[t + std::size_t((r + 2) % 3)];
    if (!match) return false;
  }
  return true;
}

template <class T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

TEST_F(PackageTest, RoundTripIsExactWithoutQuantization) {
  WriteOptions lossless;
  lossless.quantize = false;
  auto written = write_package(dir_ / "lossless.ipb", *mesh_, *coarse_, lossless);
  ASSERT_TRUE(written) << written.error().message;
  auto package = Package::open(dir_ / "lossless.ipb");
  ASSERT_TRUE(package) << package.error().message;
  EXPECT_EQ(package->file_bytes(), written->file_bytes);
  EXPECT_EQ(package->info().lod_count, mesh_->lod_count);
  auto mesh = package->read_all();
  ASSERT_TRUE(mesh) << mesh.error().message;
  ASSERT_EQ(mesh->clusters.size(), mesh_->clusters.size());
  EXPECT_EQ(mesh->max_cluster_radius, mesh_->max_cluster_radius);
  for (std::size_t c = 0; c < mesh_->clusters.size(); ++c) {
    EXPECT_EQ(mesh->clusters[c].bounds.center, mesh_->clusters[c].bounds.center);
    EXPECT_EQ(mesh->clusters[c].bounds.radius, mesh_->clusters[c].bounds.radius);
    for (int lod = 0; lod < mesh_->lod_count; ++lod) {
      const auto& a = mesh->clusters[c].lods[std::size_t(lod)];
      const auto& b = mesh_->clusters[c].lods[std::size_t(lod)];
      EXPECT_TRUE(same_bytes(a.fine, b.fine)) << "cluster " << c << " LOD " << lod;
      EXPECT_TRUE(same_bytes(a.coarse, b.coarse)) << "cluster " << c << " LOD " << lod;
      EXPECT_TRUE(same_triangles(a.indices, b.indices)) << "cluster " << c << " LOD " << lod;
      EXPECT_TRUE(same_bytes(a.parent, b.parent)) << "cluster " << c << " LOD " << lod;
    }
  }
  auto coarse = package->read_cbh();
  ASSERT_TRUE(coarse) << coarse.error().message;
  EXPECT_TRUE(same_bytes(coarse->vertices, coarse_->vertices));
  EXPECT_TRUE(same_bytes(coarse->indices, coarse_->indices));
  EXPECT_TRUE(same_bytes(coarse->tree.cluster_order, coarse_->tree.cluster_order));
  EXPECT_TRUE(same_bytes(coarse->cluster_first_index, coarse_->cluster_first_index));
  ASSERT_EQ(coarse->tree.nodes.size(), coarse_->tree.nodes.size());
  for (std::size_t i = 0; i < coarse->tree.nodes.size(); ++i) {
    EXPECT_EQ(coarse->tree.nodes[i].left, coarse_->tree.nodes[i].left);
    EXPECT_EQ(coarse->tree.nodes[i].first_index, coarse_->tree.nodes[i].first_index);
    EXPECT_EQ(coarse->tree.nodes[i].bounds.radius, coarse_->tree.nodes[i].bounds.radius);
  }
}

TEST_F(PackageTest, QuantizedVerticesKeepNoCrackAndNoPop) {
  auto package = Package::open(path_);
  ASSERT_TRUE(package) << package.error().message;
  auto mesh = package->read_all();
  ASSERT_TRUE(mesh) << mesh.error().message;
  const float extent = glm::length(mesh_->bounds.extent());
  std::map<std::tuple<float, float, float>, vec3> decoded_at;  // original position -> decoded, over all clusters
  std::size_t shared = 0;
  for (std::size_t c = 0; c < mesh_->clusters.size(); ++c)
    for (int lod = 0; lod < mesh_->lod_count; ++lod) {
      const auto& got = mesh->clusters[c].lods[std::size_t(lod)];
      const auto& want = mesh_->clusters[c].lods[std::size_t(lod)];
      ASSERT_EQ(got.fine.size(), want.fine.size());
      for (std::size_t i = 0; i < want.fine.size(); ++i) {
        // Close to the input: within a grid step, normals within 1e-4 rad-ish.
        EXPECT_LE(glm::length(got.fine[i].position - want.fine[i].position), 2e-6f * extent);
        EXPECT_GE(glm::dot(got.fine[i].normal, glm::normalize(want.fine[i].normal)), 1.0f - 1e-7f);
        // No crack: one input position decodes to one output position in every cluster.
        const vec3 p = want.fine[i].position;
        auto [it, inserted] = decoded_at.try_emplace({p.x, p.y, p.z}, got.fine[i].position);
        if (!inserted) {
          ++shared;
          EXPECT_EQ(it->second, got.fine[i].position);
        }
      }
      // No pop: each coarse vertex is bit for bit its parent in the next LOD's fine buffer.
      const auto& parent_lod = mesh->clusters[c].lods[std::size_t(std::min(lod + 1, mesh_->lod_count - 1))];
      for (std::size_t j = 0; j < got.coarse.size(); ++j) {
        const pb_geometry::PbVertex& a = got.coarse[j];
        const pb_geometry::PbVertex& b = parent_lod.fine[got.parent[j]];
        ASSERT_EQ(std::memcmp(&a, &b, sizeof a), 0) << "cluster " << c << " LOD " << lod << " vertex " << j;
      }
    }
  EXPECT_GT(shared, 100u) << "the test needs vertices shared between clusters or LODs";
}

TEST_F(PackageTest, ChunksCompressAndTheCodecsPay) {
  // Every buffer in its own chunk, plus the meta and CBH chunks.
  EXPECT_EQ(report_.chunks, 2 + mesh_->clusters.size() * std::size_t(mesh_->lod_count) * 4);
  EXPECT_LT(report_.file_bytes, report_.raw_bytes / 2);
  WriteOptions plain;
  plain.meshopt_codecs = false;
  auto zstd_only = write_package(dir_ / "plain.ipb", *mesh_, *coarse_, plain);
  ASSERT_TRUE(zstd_only);
  const auto fine = std::size_t(ChunkKind::kFineVertices), indices = std::size_t(ChunkKind::kIndices);
  EXPECT_LT(report_.bytes_per_kind[fine], zstd_only->bytes_per_kind[fine]);
  EXPECT_LT(report_.bytes_per_kind[indices], zstd_only->bytes_per_kind[indices]);
}

TEST_F(PackageTest, EveryFlippedByteIsAnError) {
  // Every byte of the header, a spread over the table of contents (each entry
  // hit in a different field), and a spread of chunk bytes.
  const std::size_t toc = bytes_.size() - report_.chunks * sizeof(ChunkEntry);
  std::vector<std::size_t> positions;
  for (std::size_t i = 0; i < 48; ++i) positions.push_back(i);
  for (std::size_t i = toc; i < bytes_.size(); i += 13) positions.push_back(i);
  for (std::size_t i = 48; i < toc; i += std::max<std::size_t>(1, (toc - 48) / 200)) positions.push_back(i);
  for (const std::size_t at : positions) {
    std::vector<char> damaged = bytes_;
    damaged[at] = static_cast<char>(damaged[at] ^ 0x10);
    const auto r = read_everything(damaged);
    ASSERT_FALSE(r) << "byte " << at << " of " << bytes_.size() << " flipped and nothing noticed";
    EXPECT_NE(r.error().message.find("damaged.ipb"), std::string::npos) << r.error().message;
  }
}

TEST_F(PackageTest, CutAtEveryChunkBoundaryIsAnError) {
  auto package = Package::open(path_);
  ASSERT_TRUE(package);
  std::vector<std::uint64_t> cuts{0, 10, 47, 48};
  for (const ChunkEntry& e : package->chunks()) cuts.push_back(e.offset + e.stored_bytes);
  cuts.push_back(bytes_.size() - 1);
  for (const std::uint64_t cut : cuts) {
    const std::vector<char> truncated(bytes_.begin(), bytes_.begin() + std::ptrdiff_t(cut));
    const auto r = read_everything(truncated);
    ASSERT_FALSE(r) << "cut at " << cut;
    EXPECT_NE(r.error().message.find("damaged.ipb"), std::string::npos) << r.error().message;
  }
}

TEST_F(PackageTest, ClearErrorsForWrongFiles) {
  auto missing = Package::open(dir_ / "nope.ipb");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("nope.ipb"), std::string::npos);

  std::vector<char> newer = bytes_;
  newer[4] = 9;  // version
  auto r = read_everything(newer);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("package version 9"), std::string::npos) << r.error().message;

  std::vector<char> old = bytes_;
  std::memcpy(old.data(), "IPB0", 4);
  r = read_everything(old);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("older ictinus-pack"), std::string::npos) << r.error().message;
}

TEST_F(PackageTest, ChunkErrorsNameTheChunk) {
  auto package = Package::open(path_);
  ASSERT_TRUE(package);
  const ChunkEntry* e = package->find(1, 1, ChunkKind::kFineVertices);
  ASSERT_NE(e, nullptr);
  std::vector<char> damaged = bytes_;
  damaged[e->offset + e->stored_bytes / 2] ^= 0x01;
  const fs::path p = dir_ / "one_bad_chunk.ipb";
  std::ofstream(p, std::ios::binary).write(damaged.data(), std::streamsize(damaged.size()));
  auto opened = Package::open(p);
  ASSERT_TRUE(opened) << "only a chunk is damaged: the package still opens";
  EXPECT_TRUE(opened->read_lod(1, 0)) << "the other chunks still read";
  auto bad = opened->read_lod(1, 1);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("(cluster 1, LOD 1, fine vertices): checksum mismatch"), std::string::npos)
      << bad.error().message;
}

}  // namespace

namespace {

TEST(PackageAmbient, TheAmbientStreamRoundTripsExactly) {
  const Mesh mesh = pb_geometry::testing_meshes::icosphere(3);
  std::vector<vec4> ambient;
  for (const vec3& p : mesh.positions) ambient.push_back({glm::normalize(p + vec3(0.2f)), 0.3f + 0.5f * p.x * p.x});
  pb_geometry::BuildOptions options;
  options.lod_count = 3;
  options.cluster_triangles = 256;
  options.vertex_ambient = ambient;
  auto pm = pb_geometry::build_progressive_mesh(mesh, options);
  ASSERT_TRUE(pm) << pm.error().message;
  auto coarse = cbh::build_coarse_buffer(*pm);
  ASSERT_TRUE(coarse);
  ASSERT_EQ(coarse->ambient.size(), coarse->vertices.size());
  const fs::path path = fs::temp_directory_path() / "ictinus_package_ambient.ipb";
  ASSERT_TRUE(write_package(path, *pm, *coarse));
  auto package = Package::open(path);
  ASSERT_TRUE(package) << package.error().message;
  EXPECT_TRUE(package->info().has_ambient);
  auto back = package->read_all();
  ASSERT_TRUE(back) << back.error().message;
  for (std::size_t c = 0; c < pm->clusters.size(); ++c)
    for (int lod = 0; lod < pm->lod_count; ++lod) {
      const auto& a = back->clusters[c].lods[std::size_t(lod)];
      const auto& b = pm->clusters[c].lods[std::size_t(lod)];
      EXPECT_TRUE(same_bytes(a.ambient, b.ambient)) << "cluster " << c << " LOD " << lod;
      EXPECT_TRUE(same_bytes(a.ambient_coarse, b.ambient_coarse)) << "cluster " << c << " LOD " << lod;
    }
  auto coarse_back = package->read_cbh();
  ASSERT_TRUE(coarse_back) << coarse_back.error().message;
  EXPECT_TRUE(same_bytes(coarse_back->ambient, coarse->ambient));
  fs::remove(path);
}

}  // namespace
