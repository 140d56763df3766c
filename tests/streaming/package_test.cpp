// streaming package: exact round trip, and a reader that survives every flipped
// byte and every truncation with an error that names the file (and the chunk).
#include <ictinus/cbh/build.hpp>
#include <ictinus/pb_geometry/build.hpp>
#include <ictinus/pb_texture/pack.hpp>
#include <ictinus/pipeline/package_io.hpp>
#include <ictinus/streaming/package.hpp>

#include "../pb_geometry/test_meshes.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <tuple>

namespace fs = std::filesystem;
using namespace ictinus;
using namespace ictinus::streaming;

namespace {

// A synthetic texture set for `mesh`: smooth gradients plus a little per-texel
// noise (as a baked texture is), different in every cluster, LOD and channel, so a
// swapped, shifted or mis-decoded texel shows. Sides: `size` >> lod.
pb_texture::TextureSet synthetic_textures(const pb_geometry::ProgressiveMesh& mesh, int size) {
  pb_texture::TextureSet set;
  set.lod_count = mesh.lod_count;
  for (std::size_t c = 0; c < mesh.clusters.size(); ++c) {
    pb_texture::ClusterTexture t;
    t.size = size << (c % 2);  // two sizes, so a reader that assumes one fails
    t.chart_texels = std::size_t(t.size) * std::size_t(t.size) / 2 + c;
    // The last as a chart with a flipped UV triangle leaves it (pb_texture::Chart::stretch): a sound package.
    t.stretch = c + 1 == mesh.clusters.size() ? std::numeric_limits<float>::infinity() : 1.0f + 0.125f * float(c);
    for (int lod = 0; lod < mesh.lod_count; ++lod) {
      const int side = t.size >> lod;
      Image8 albedo(side, side, 4), normal(side, side, 4);
      for (int y = 0; y < side; ++y)
        for (int x = 0; x < side; ++x) {
          const std::uint32_t h = (std::uint32_t(x) * 73856093u) ^ (std::uint32_t(y) * 19349663u) ^
                                  (std::uint32_t(c) * 83492791u) ^ (std::uint32_t(lod) * 2654435761u);
          for (int k = 0; k < 3; ++k) {
            albedo.at(x, y, k) =
                std::uint8_t((x * (k + 1) + y * (3 - k) + int(c) * 17 + lod * 29 + int(h >> (8 * k)) % 5) & 255);
            normal.at(x, y, k) = std::uint8_t((128 + (k == 0 ? x : k == 1 ? y : -x - y) + int(h % 3)) & 255);
          }
          albedo.at(x, y, 3) = 255;
          normal.at(x, y, 3) = 255;
        }
      t.albedo.push_back(std::move(albedo));
      t.normal.push_back(std::move(normal));
    }
    set.clusters.push_back(std::move(t));
  }
  return set;
}

bool same_image(const Image8& a, const Image8& b) {
  return a.width == b.width && a.height == b.height && a.channels == b.channels && a.pixels == b.pixels;
}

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
    textures_ = new pb_texture::TextureSet(synthetic_textures(*mesh_, 16));
    auto atlas = pb_texture::build_coarse_atlas(*mesh_, *textures_);
    ASSERT_TRUE(atlas) << atlas.error().message;
    atlas_ = new pb_texture::CoarseAtlas(std::move(*atlas));
    atlas_coarse_ = new cbh::CoarseBuffer(*coarse_);
    ASSERT_TRUE(pb_texture::rewrite_coarse_uvs(*atlas_, *atlas_coarse_));
  }
  static void TearDownTestSuite() {
    delete mesh_;
    delete coarse_;
    delete textures_;
    delete atlas_;
    delete atlas_coarse_;
  }
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ictinus_package_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::create_directories(dir_);
    path_ = dir_ / "sphere.ipb";
    // The damage tests run on a textured package: texture chunks get the same checks.
    auto written =
        pipeline::write_package(path_, *mesh_, *atlas_coarse_, {}, {textures_, &atlas_->albedo, &atlas_->normal});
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
    auto all = pipeline::read_mesh(*package);
    if (!all) return all.error();
    auto coarse = pipeline::read_cbh(*package);
    if (!coarse) return coarse.error();
    if (!package->info().has_textures) return make_error(p.string(), "the textures are gone");
    auto textures = pipeline::read_textures(*package);
    if (!textures) return textures.error();
    if (package->info().cbh_atlas_size == 0) return make_error(p.string(), "the CBH atlas is gone");
    auto atlas = package->read_cbh_atlas();
    if (!atlas) return atlas.error();
    return {};
  }

  static pb_geometry::ProgressiveMesh* mesh_;
  static cbh::CoarseBuffer* coarse_;
  static pb_texture::TextureSet* textures_;
  static pb_texture::CoarseAtlas* atlas_;
  static cbh::CoarseBuffer* atlas_coarse_;  // coarse_ with its UVs in atlas_ coordinates
  fs::path dir_, path_;
  WriteReport report_;
  std::vector<char> bytes_;
};
pb_geometry::ProgressiveMesh* PackageTest::mesh_ = nullptr;
cbh::CoarseBuffer* PackageTest::coarse_ = nullptr;
pb_texture::TextureSet* PackageTest::textures_ = nullptr;
pb_texture::CoarseAtlas* PackageTest::atlas_ = nullptr;
cbh::CoarseBuffer* PackageTest::atlas_coarse_ = nullptr;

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

// The source frame is recorded as given and read back, and the info's version is
// the file's (the u32 after the magic), not the reader's.
TEST_F(PackageTest, TheSourceFrameAndTheFilesVersionAreReadBack) {
  const SourceFrame inches_x_down{Axis::kNegX, 0.0254};
  auto written = pipeline::write_package(dir_ / "framed.ipb", *mesh_, *coarse_, {}, {}, {}, inches_x_down);
  ASSERT_TRUE(written) << written.error().message;
  auto package = Package::open(dir_ / "framed.ipb");
  ASSERT_TRUE(package) << package.error().message;
  EXPECT_EQ(package->info().source_frame, inches_x_down);
  std::ifstream in(dir_ / "framed.ipb", std::ios::binary);
  char header[8] = {};
  in.read(header, 8);
  std::uint32_t version = 0;
  std::memcpy(&version, header + 4, 4);
  EXPECT_EQ(package->info().version, version);
  EXPECT_EQ(version, 3u);
  auto plain = Package::open(path_);  // written without a frame
  ASSERT_TRUE(plain) << plain.error().message;
  EXPECT_TRUE(plain->info().source_frame.identity());
}

TEST_F(PackageTest, RoundTripIsExactWithoutQuantization) {
  WriteOptions lossless;
  lossless.quantize = false;
  auto written = pipeline::write_package(dir_ / "lossless.ipb", *mesh_, *coarse_, lossless);
  ASSERT_TRUE(written) << written.error().message;
  auto package = Package::open(dir_ / "lossless.ipb");
  ASSERT_TRUE(package) << package.error().message;
  EXPECT_EQ(package->file_bytes(), written->file_bytes);
  EXPECT_EQ(package->info().lod_count, mesh_->lod_count);
  auto mesh = pipeline::read_mesh(*package);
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
  auto coarse = pipeline::read_cbh(*package);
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
  auto mesh = pipeline::read_mesh(*package);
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
  // The CBH holds the coarsest LOD's vertices: each decodes to exactly what the static
  // buffers decode the same input to (no pop into the CBH, no crack beside it).
  auto coarse = pipeline::read_cbh(*package);
  ASSERT_TRUE(coarse) << coarse.error().message;
  ASSERT_EQ(coarse->vertices.size(), coarse_->vertices.size());
  for (std::size_t i = 0; i < coarse_->vertices.size(); ++i) {
    const vec3 p = coarse_->vertices[i].position;
    const auto it = decoded_at.find({p.x, p.y, p.z});
    ASSERT_NE(it, decoded_at.end()) << "CBH vertex " << i << " is in no static buffer";
    EXPECT_EQ(it->second, coarse->vertices[i].position) << "CBH vertex " << i;
  }
}

TEST_F(PackageTest, ChunksCompressAndTheCodecsPay) {
  // Every buffer and texture in its own chunk, plus the meta, CBH and CBH atlas chunks.
  EXPECT_EQ(report_.chunks, 3 + mesh_->clusters.size() * std::size_t(mesh_->lod_count) * 5);
  EXPECT_LT(report_.file_bytes, report_.raw_bytes / 2);
  WriteOptions plain;
  plain.meshopt_codecs = false;
  auto zstd_only = pipeline::write_package(dir_ / "plain.ipb", *mesh_, *coarse_, plain);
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

TEST_F(PackageTest, TexturesRoundTripExactly) {
  auto package = Package::open(path_);
  ASSERT_TRUE(package) << package.error().message;
  const PackageInfo& info = package->info();
  ASSERT_TRUE(info.has_textures);
  EXPECT_EQ(info.occlusion_channels, 0);
  ASSERT_EQ(info.clusters.size(), textures_->clusters.size());
  for (std::uint32_t c = 0; c < info.clusters.size(); ++c) {
    const pb_texture::ClusterTexture& want = textures_->clusters[c];
    EXPECT_EQ(info.clusters[c].texture_size, want.size);
    EXPECT_EQ(info.clusters[c].chart_texels, want.chart_texels);
    EXPECT_EQ(info.clusters[c].stretch, want.stretch);
    for (int lod = 0; lod < info.lod_count; ++lod) {
      // Decoded sizes: (size >> lod)^2 RGBA8 twice, each LOD exactly 1/4 of the finer one.
      EXPECT_EQ(package->texture_bytes(c, lod), std::uint64_t(want.size >> lod) * std::uint64_t(want.size >> lod) * 8);
      auto got = package->read_texture(c, lod);
      ASSERT_TRUE(got) << got.error().message;
      EXPECT_TRUE(same_image(got->albedo, want.albedo[std::size_t(lod)])) << "cluster " << c << " LOD " << lod;
      EXPECT_TRUE(same_image(got->normal, want.normal[std::size_t(lod)])) << "cluster " << c << " LOD " << lod;
      EXPECT_TRUE(got->occlusion.empty());
    }
  }
  // read_lod brings a buffer's texture and the next coarser one's; the coarsest only its own.
  for (int lod = 0; lod < info.lod_count; ++lod) {
    auto buffers = package->read_lod(1, lod, /*textures=*/true);
    ASSERT_TRUE(buffers) << buffers.error().message;
    ASSERT_EQ(buffers->textures.size(), lod + 1 < info.lod_count ? 2u : 1u);
    for (std::size_t i = 0; i < buffers->textures.size(); ++i)
      EXPECT_TRUE(same_image(buffers->textures[i].albedo, textures_->clusters[1].albedo[std::size_t(lod) + i]));
    auto plain = package->read_lod(1, lod);
    ASSERT_TRUE(plain);
    EXPECT_TRUE(plain->textures.empty());
  }
  auto all = pipeline::read_textures(*package);
  ASSERT_TRUE(all) << all.error().message;
  EXPECT_EQ(all->lod_count, textures_->lod_count);
  EXPECT_EQ(all->texels(0), textures_->texels(0));
}

TEST_F(PackageTest, TheCbhAtlasAndItsUvsRoundTrip) {
  const pb_texture::CoarseAtlas* atlas = atlas_;
  const cbh::CoarseBuffer& rewritten = *atlas_coarse_;
  auto package = Package::open(path_);
  ASSERT_TRUE(package);
  EXPECT_EQ(package->info().cbh_atlas_size, atlas->size);
  auto stored = package->read_cbh_atlas();
  ASSERT_TRUE(stored) << stored.error().message;
  EXPECT_TRUE(same_image(stored->albedo, atlas->albedo));
  EXPECT_TRUE(same_image(stored->normal, atlas->normal));
  auto coarse = pipeline::read_cbh(*package);
  ASSERT_TRUE(coarse);
  ASSERT_EQ(coarse->vertices.size(), rewritten.vertices.size());
  for (std::size_t i = 0; i < rewritten.vertices.size(); ++i) {
    EXPECT_EQ(coarse->vertices[i].u, rewritten.vertices[i].u) << i;
    EXPECT_EQ(coarse->vertices[i].v, rewritten.vertices[i].v) << i;
  }
  // Without one there is none; and an atlas needs textures, of the same clusters.
  ASSERT_TRUE(pipeline::write_package(dir_ / "plain.ipb", *mesh_, *coarse_));
  auto plain = Package::open(dir_ / "plain.ipb");
  ASSERT_TRUE(plain);
  EXPECT_EQ(plain->info().cbh_atlas_size, 0);
  EXPECT_FALSE(plain->read_cbh_atlas());
  auto refused = pipeline::write_package(dir_ / "atlas_only.ipb", *mesh_, *atlas_coarse_, {},
                                         {.atlas_albedo = &atlas_->albedo, .atlas_normal = &atlas_->normal});
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("CBH atlas without cluster textures"), std::string::npos)
      << refused.error().message;
}

TEST_F(PackageTest, TexelPredictionPaysOnSmoothTextures) {
  WriteOptions options;
  options.texel_prediction = false;
  auto zstd_only = pipeline::write_package(dir_ / "zstd_textures.ipb", *mesh_, *coarse_, options, {textures_});
  ASSERT_TRUE(zstd_only) << zstd_only.error().message;
  const auto texture = std::size_t(ChunkKind::kTexture);
  EXPECT_LT(report_.bytes_per_kind[texture], zstd_only->bytes_per_kind[texture]);
  // And it is lossless: the predicted package decodes to the same texels (TexturesRoundTripExactly).
  auto package = Package::open(path_);
  ASSERT_TRUE(package);
  std::size_t predicted = 0;
  for (const ChunkEntry& e : package->chunks()) predicted += (e.codec & kCodecTexelPredict) != 0;
  EXPECT_GT(predicted, 0u);
}

TEST_F(PackageTest, TexturesThatDoNotFitTheMeshAreOneClearError) {
  pb_texture::TextureSet wrong = *textures_;
  const pipeline::PackageTextures textures{&wrong};
  wrong.clusters.pop_back();
  auto r = pipeline::write_package(dir_ / "wrong.ipb", *mesh_, *coarse_, {}, textures);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("textures:"), std::string::npos) << r.error().message;

  wrong = *textures_;
  wrong.clusters[2].albedo[1] = Image8(3, 3, 4);
  r = pipeline::write_package(dir_ / "wrong.ipb", *mesh_, *coarse_, {}, textures);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("cluster 2 texture LOD 1"), std::string::npos) << r.error().message;

  wrong = *textures_;
  wrong.clusters[0].size = 24;  // not a power of two
  r = pipeline::write_package(dir_ / "wrong.ipb", *mesh_, *coarse_, {}, textures);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("cluster 0 texture: side 24"), std::string::npos) << r.error().message;

  // A package without textures says so.
  auto written = pipeline::write_package(dir_ / "plain.ipb", *mesh_, *coarse_);
  ASSERT_TRUE(written);
  auto plain = Package::open(dir_ / "plain.ipb");
  ASSERT_TRUE(plain);
  EXPECT_FALSE(plain->info().has_textures);
  EXPECT_EQ(plain->texture_bytes(0, 0), 0u);
  auto none = plain->read_texture(0, 0);
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("no textures"), std::string::npos) << none.error().message;
}

TEST_F(PackageTest, DamagedTextureChunkIsNamedAndGeometryStillReads) {
  auto package = Package::open(path_);
  ASSERT_TRUE(package);
  const ChunkEntry* e = package->find(1, 1, ChunkKind::kTexture);
  ASSERT_NE(e, nullptr);
  std::vector<char> damaged = bytes_;
  damaged[e->offset + e->stored_bytes / 2] ^= 0x01;
  const fs::path p = dir_ / "bad_texture.ipb";
  std::ofstream(p, std::ios::binary).write(damaged.data(), std::streamsize(damaged.size()));
  auto opened = Package::open(p);
  ASSERT_TRUE(opened);
  EXPECT_TRUE(opened->read_lod(1, 1)) << "geometry without textures is untouched";
  auto bad = opened->read_lod(1, 1, /*textures=*/true);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("(cluster 1, LOD 1, texture): checksum mismatch"), std::string::npos)
      << bad.error().message;
  // LOD 0's buffer blends towards LOD 1's texture: it needs the damaged chunk too.
  EXPECT_FALSE(opened->read_lod(1, 0, true));
  EXPECT_TRUE(opened->read_lod(1, 2, true));
}

TEST_F(PackageTest, OcclusionTexturesRoundTrip) {
  pb_texture::TextureSet with = *textures_;
  for (pb_texture::ClusterTexture& t : with.clusters)
    for (int lod = 0; lod < with.lod_count; ++lod) {
      const int side = (t.size >> lod) / 2;
      Image8 o(side, side, 1);
      for (std::size_t i = 0; i < o.pixels.size(); ++i)
        o.pixels[i] = std::uint8_t(200 - (i * 7 + std::size_t(lod)) % 61);
      t.occlusion.push_back(std::move(o));
    }
  ASSERT_TRUE(pipeline::write_package(dir_ / "occlusion.ipb", *mesh_, *coarse_, {}, {&with}));
  auto package = Package::open(dir_ / "occlusion.ipb");
  ASSERT_TRUE(package) << package.error().message;
  EXPECT_EQ(package->info().occlusion_channels, 1);
  auto back = pipeline::read_textures(*package);
  ASSERT_TRUE(back) << back.error().message;
  for (std::size_t c = 0; c < with.clusters.size(); ++c) {
    ASSERT_EQ(back->clusters[c].occlusion.size(), with.clusters[c].occlusion.size());
    for (std::size_t l = 0; l < with.clusters[c].occlusion.size(); ++l)
      EXPECT_TRUE(same_image(back->clusters[c].occlusion[l], with.clusters[c].occlusion[l])) << c << " " << l;
  }
}

}  // namespace

namespace {

TEST(PackageAmbient, TheAmbientStreamRoundTripsExactlyLosslessAndKeepsNoPopQuantized) {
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
  WriteOptions lossless;
  lossless.quantize = false;
  auto exact = pipeline::write_package(path, *pm, *coarse, lossless);
  ASSERT_TRUE(exact);
  auto package = Package::open(path);
  ASSERT_TRUE(package) << package.error().message;
  EXPECT_TRUE(package->info().has_ambient);
  auto back = pipeline::read_mesh(*package);
  ASSERT_TRUE(back) << back.error().message;
  for (std::size_t c = 0; c < pm->clusters.size(); ++c)
    for (int lod = 0; lod < pm->lod_count; ++lod) {
      const auto& a = back->clusters[c].lods[std::size_t(lod)];
      const auto& b = pm->clusters[c].lods[std::size_t(lod)];
      EXPECT_TRUE(same_bytes(a.ambient, b.ambient)) << "cluster " << c << " LOD " << lod;
      EXPECT_TRUE(same_bytes(a.ambient_coarse, b.ambient_coarse)) << "cluster " << c << " LOD " << lod;
    }
  auto coarse_back = pipeline::read_cbh(*package);
  ASSERT_TRUE(coarse_back) << coarse_back.error().message;
  EXPECT_TRUE(same_bytes(coarse_back->ambient, coarse->ambient));

  // Quantized (the default): 8 bytes a vertex before compression instead of 16, close
  // to the input, and still bit for bit the same where the geometry needs it.
  auto small = pipeline::write_package(path, *pm, *coarse);
  ASSERT_TRUE(small);
  const auto kind = std::size_t(ChunkKind::kAmbient);
  EXPECT_LT(2 * small->bytes_per_kind[kind], exact->bytes_per_kind[kind]);
  package = Package::open(path);
  ASSERT_TRUE(package) << package.error().message;
  back = pipeline::read_mesh(*package);
  ASSERT_TRUE(back) << back.error().message;
  std::map<std::tuple<float, float, float, float>, vec4> decoded_at;  // input value -> decoded, over all clusters
  std::size_t shared = 0;
  for (std::size_t c = 0; c < pm->clusters.size(); ++c)
    for (int lod = 0; lod < pm->lod_count; ++lod) {
      const auto& got = back->clusters[c].lods[std::size_t(lod)];
      const auto& want = pm->clusters[c].lods[std::size_t(lod)];
      ASSERT_EQ(got.ambient.size(), want.ambient.size());
      for (std::size_t i = 0; i < want.ambient.size(); ++i) {
        const vec4 a = got.ambient[i], b = want.ambient[i];
        EXPECT_GE(glm::dot(vec3(a), glm::normalize(vec3(b))), 1.0f - 1e-7f) << c << " " << lod << " " << i;
        EXPECT_LE(std::abs(a.w - b.w), 0.5f / 65535.0f + 1e-7f);
        auto [it, inserted] = decoded_at.try_emplace({b.x, b.y, b.z, b.w}, a);
        if (!inserted) {
          ++shared;
          EXPECT_TRUE(std::memcmp(&it->second, &a, sizeof a) == 0) << "one input, two decoded values";
        }
      }
      // No pop: each coarse ambient value is bit for bit its parent's in the next LOD.
      const auto& parent_lod = back->clusters[c].lods[std::size_t(std::min(lod + 1, pm->lod_count - 1))];
      for (std::size_t j = 0; j < got.ambient_coarse.size(); ++j)
        ASSERT_EQ(std::memcmp(&got.ambient_coarse[j], &parent_lod.ambient[got.parent[j]], sizeof(vec4)), 0)
            << "cluster " << c << " LOD " << lod << " vertex " << j;
    }
  EXPECT_GT(shared, 100u);
  fs::remove(path);
}

}  // namespace

namespace {

// The container alone, no typed layer: bytes in, the same bytes out.
template <class T>
std::vector<std::byte> bytes_of(const std::vector<T>& values) {
  const auto b = std::as_bytes(std::span(values));
  return {b.begin(), b.end()};
}

struct Floats8 {  // a progressive-buffer vertex as the container sees it: 8 floats
  float f[8];
};

TEST(PackageContainer, ChunksComeBackAsTheBytesWritten) {
  const fs::path path = fs::temp_directory_path() / "ictinus_container_bytes.ipb";
  const Aabb bounds{vec3(-1.0f), vec3(1.0f)};
  WriteOptions lossless;
  lossless.quantize = false;
  auto writer = PackageWriter::create(path, {bounds, 2, true, -1.0f}, lossless);
  ASSERT_TRUE(writer) << writer.error().message;
  // Two clusters, LOD 0 of 4 vertices and 2 triangles, LOD 1 of 3 vertices and 1 triangle.
  std::vector<std::vector<std::byte>> keep;  // the spans below point into these
  auto buffer = [&](std::vector<std::byte> b) -> std::span<const std::byte> { return keep.emplace_back(std::move(b)); };
  std::vector<ClusterChunks> clusters(2);
  for (std::uint32_t c = 0; c < 2; ++c) {
    ClusterChunks& cluster = clusters[c];
    cluster.bounds = {vec3(float(c), 0.0f, 0.0f), 0.5f};
    for (const std::uint32_t n : {4u, 3u}) {
      std::vector<Floats8> fine(n), coarse(n);
      for (std::uint32_t i = 0; i < n; ++i)
        for (int k = 0; k < 8; ++k) {
          fine[i].f[k] = 0.1f * float(k) - 0.01f * float(i) + float(c);
          coarse[i].f[k] = fine[i].f[k] * 0.5f;
        }
      std::vector<std::uint32_t> indices =
          n == 4 ? std::vector<std::uint32_t>{0, 1, 2, 2, 1, 3} : std::vector<std::uint32_t>{0, 1, 2};
      std::vector<std::uint32_t> parents(n, 0);  // every vertex's parent: vertex 0 of the next LOD
      ClusterChunks::Lod& lod = cluster.lods.emplace_back();
      lod.indices = buffer(bytes_of(indices));
      lod.fine = buffer(bytes_of(fine));
      lod.coarse = buffer(bytes_of(coarse));
      lod.parents = buffer(bytes_of(parents));
      lod.acmr = 1.5f;
    }
    auto id = writer->add_cluster(cluster);
    ASSERT_TRUE(id) << id.error().message;
    EXPECT_EQ(*id, c);
  }
  // The CBH chunk is the typed layer's business: any bytes do here.
  const std::vector<std::byte> cbh(24, std::byte{7});
  ASSERT_TRUE(writer->finish(cbh));

  auto package = Package::open(path);
  ASSERT_TRUE(package) << package.error().message;
  EXPECT_EQ(package->info().clusters.size(), 2u);
  EXPECT_EQ(package->info().clusters[1].lods[0].vertices, 4u);
  EXPECT_EQ(package->info().clusters[1].lods[1].indices, 3u);
  for (std::uint32_t c = 0; c < 2; ++c)
    for (int l = 0; l < 2; ++l) {
      auto got = package->read_lod(c, l);
      ASSERT_TRUE(got) << got.error().message;
      const ClusterChunks::Lod& want = clusters[c].lods[std::size_t(l)];
      auto same = [](const std::vector<std::byte>& a, std::span<const std::byte> b) {
        return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin());
      };
      EXPECT_TRUE(same(got->indices, want.indices)) << c << " " << l;
      EXPECT_TRUE(same(got->fine, want.fine)) << c << " " << l;
      EXPECT_TRUE(same(got->coarse, want.coarse)) << c << " " << l;
      EXPECT_TRUE(same(got->parents, want.parents)) << c << " " << l;
      EXPECT_EQ(got->vertex_count(), want.fine.size() / kVertexBytes);
    }
  auto stored_cbh = package->read_raw(package->cbh_chunk());
  ASSERT_TRUE(stored_cbh);
  EXPECT_EQ(*stored_cbh, cbh);
  fs::remove(path);
}

TEST(PackageContainer, RefusesChunksThatDoNotFitTheCluster) {
  const fs::path path = fs::temp_directory_path() / "ictinus_container_refuses.ipb";
  auto writer = PackageWriter::create(path, {Aabb{vec3(0.0f), vec3(1.0f)}, 1, false, -1.0f});
  ASSERT_TRUE(writer);
  const std::vector<std::byte> vertices(3 * kVertexBytes), indices(12), parents(12);
  ClusterChunks cluster;
  cluster.lods.push_back({.indices = indices, .fine = vertices, .coarse = vertices, .parents = parents});
  ClusterChunks short_coarse = cluster;
  short_coarse.lods[0].coarse = std::span(vertices).first(kVertexBytes);
  auto r = writer->add_cluster(short_coarse);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("cluster 0 LOD 0: buffers of different sizes"), std::string::npos)
      << r.error().message;
  ClusterChunks textured = cluster;
  textured.texture_size = 4;
  const std::vector<std::byte> texels(4 * 4 * 8 - 1);  // one byte short of two 4^2 RGBA8 images
  textured.lods[0].texture = texels;
  r = writer->add_cluster(textured);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("cluster 0 texture LOD 0: not two 4^2 RGBA images"), std::string::npos)
      << r.error().message;
  EXPECT_TRUE(writer->add_cluster(cluster)) << "a refused cluster leaves the writer usable";
  fs::remove(path);
}

}  // namespace
