// pb_texture baking and the texture package: texel counts per LOD, atlas
// efficiency on the bunny (and against the charts' own UV area), the baked texel
// is the material and normal at the texel's surface point, package round trip and
// its errors.
#include <ictinus/pb_geometry/build.hpp>
#include <ictinus/pb_texture/bake.hpp>
#include <ictinus/pb_texture/charts.hpp>
#include <ictinus/pb_texture/texture_package.hpp>

#include "../pb_geometry/test_meshes.hpp"

#include <gtest/gtest.h>

#include <cstring>

#include <cstdio>
#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using namespace ictinus;
using namespace ictinus::pb_texture;

namespace {

struct Baked {
  Mesh mesh;
  std::shared_ptr<ChartSet> charts = std::make_shared<ChartSet>();
  pb_geometry::ProgressiveMesh pm;
  TextureSet textures;
};

// The bunny with DEFAULT settings everywhere (build, charts, bake), cached per process.
const Baked& bunny() {
  static Baked b = [] {
    Baked out;
    out.mesh = pb_geometry::testing_meshes::real_mesh("bunny00.off");
    pb_geometry::BuildOptions build;
    build.chart_uvs = chart_uv_provider(out.charts);
    auto pm = pb_geometry::build_progressive_mesh(out.mesh, build);
    EXPECT_TRUE(pm.ok()) << pm.error().message;
    if (pm.ok()) out.pm = std::move(*pm);
    BakeOptions bake;
    bake.lod_count = out.pm.lod_count;
    auto textures = bake_textures(out.mesh, *out.charts, bake);
    EXPECT_TRUE(textures.ok()) << textures.error().message;
    if (textures.ok()) out.textures = std::move(*textures);
    return out;
  }();
  return b;
}

bool have_bunny() { return fs::exists(fs::path(ICTINUS_DATA_DIR) / "meshes/bunny00.off"); }

// A small textured case for the exact checks: a curved grid as 4 clusters.
struct Small {
  Mesh mesh;
  ChartSet charts;
  TextureSet textures;
};
Small small_case(MaterialSource material) {
  Small s;
  s.mesh = pb_geometry::testing_meshes::uv_grid(32);
  s.mesh.colors.assign(s.mesh.vertex_count(), vec4(0.0f));
  for (std::size_t v = 0; v < s.mesh.vertex_count(); ++v)
    s.mesh.colors[v] = vec4(s.mesh.positions[v].x, s.mesh.positions[v].y, 0.5f, 1.0f);
  std::vector<std::uint32_t> ids(s.mesh.triangle_count());
  for (std::size_t t = 0; t < ids.size(); ++t) {
    const vec3 c = s.mesh.positions[s.mesh.indices[3 * t]];
    ids[t] = (c.x < 0.5f ? 0u : 1u) + (c.y < 0.5f ? 0u : 2u);
  }
  ChartOptions chart_options;
  chart_options.texture = {.lod_count = 3, .occlusion = true, .texel_budget = 4 * 128 * 128};
  auto charts = build_charts(s.mesh, ids, 4, chart_options);
  EXPECT_TRUE(charts.ok()) << charts.error().message;
  s.charts = std::move(*charts);
  BakeOptions options;
  options.lod_count = 3;
  options.material = material;
  auto textures = bake_textures(s.mesh, s.charts, options);
  EXPECT_TRUE(textures.ok()) << textures.error().message;
  s.textures = std::move(*textures);
  return s;
}

vec3 barycentric(vec2 a, vec2 b, vec2 c, vec2 q) {
  const float area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
  const float wa = ((b.x - q.x) * (c.y - q.y) - (b.y - q.y) * (c.x - q.x)) / area;
  const float wb = ((c.x - q.x) * (a.y - q.y) - (c.y - q.y) * (a.x - q.x)) / area;
  return {wa, wb, 1.0f - wa - wb};
}

// For texels well inside a chart triangle: the expected value from the texel's
// own surface point, computed here from the chart UVs and the mesh.
template <typename Expected>
void expect_texels(const Small& s, bool normals, Expected expected) {
  std::size_t checked = 0, wrong = 0;
  for (std::size_t c = 0; c < s.charts.charts.size(); ++c) {
    const Chart& chart = s.charts.charts[c];
    const ClusterTexture& texture = s.textures.clusters[c];
    const Image8& image = normals ? texture.normal[0] : texture.albedo[0];
    const float size = float(texture.size);
    for (std::uint32_t t : chart.triangles) {
      const std::uint32_t* i = &s.mesh.indices[3 * t];
      const vec2 a = chart.uv_of(i[0]) * size, b = chart.uv_of(i[1]) * size, d = chart.uv_of(i[2]) * size;
      for (int y = int(std::min({a.y, b.y, d.y})); y <= int(std::max({a.y, b.y, d.y})) && y < texture.size; ++y)
        for (int x = int(std::min({a.x, b.x, d.x})); x <= int(std::max({a.x, b.x, d.x})) && x < texture.size; ++x) {
          const vec3 w = barycentric(a, b, d, vec2(float(x) + 0.5f, float(y) + 0.5f));
          if (w.x < 0.02f || w.y < 0.02f || w.z < 0.02f) continue;  // well inside: no tie with a neighbour
          const vec3 want = expected(i, w);
          if (want.x < 0.0f) continue;  // the case does not check this texel
          for (int ch = 0; ch < 3; ++ch)
            wrong +=
                std::abs(int(image.at(x, y, ch)) - int(std::lround(std::clamp(want[ch], 0.0f, 1.0f) * 255.0f))) > 1;
          ++checked;
        }
    }
  }
  EXPECT_GT(checked, 1000u);
  EXPECT_EQ(wrong, 0u) << "of " << checked << " texels";
}

std::string file_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

}  // namespace

TEST(PbTextureBake, EachLodHasExactlyAQuarterOfTheTexelsOfTheFinerOne) {
  if (!have_bunny()) GTEST_SKIP() << "bunny00.off missing";
  const TextureSet& t = bunny().textures;
  ASSERT_EQ(t.lod_count, bunny().pm.lod_count);
  ASSERT_EQ(t.clusters.size(), bunny().pm.clusters.size());
  for (std::size_t c = 0; c < t.clusters.size(); ++c) {
    const ClusterTexture& texture = t.clusters[c];
    ASSERT_EQ(int(texture.albedo.size()), t.lod_count);
    ASSERT_EQ(int(texture.normal.size()), t.lod_count);
    EXPECT_EQ(texture.albedo[0].width, texture.size);
    for (int lod = 1; lod < t.lod_count; ++lod) {
      const Image8& finer = texture.albedo[std::size_t(lod - 1)];
      const Image8& coarser = texture.albedo[std::size_t(lod)];
      EXPECT_EQ(std::size_t(coarser.width) * coarser.height * 4, std::size_t(finer.width) * finer.height)
          << "cluster " << c << " LOD " << lod;
      EXPECT_EQ(coarser.width, coarser.height);
      EXPECT_EQ(texture.normal[std::size_t(lod)].width, coarser.width);
    }
  }
  for (int lod = 1; lod < t.lod_count; ++lod) EXPECT_EQ(4 * t.texels(lod), t.texels(lod - 1)) << "LOD " << lod;
}

// Efficiency >= 0.7 with default settings, and it agrees with the charts' own UV
// area (shoelace of each outline) times the texel counts.
TEST(PbTextureBake, PackingEfficiencyOnTheBunnyIsAtLeast70Percent) {
  if (!have_bunny()) GTEST_SKIP() << "bunny00.off missing";
  const Baked& b = bunny();
  const double efficiency = b.textures.efficiency();
  std::printf("atlas efficiency (chart texels / texels) on bunny00, default settings: %.3f\n", efficiency);
  RecordProperty("efficiency", std::to_string(efficiency));
  EXPECT_GE(efficiency, 0.7);
  double area_texels = 0.0, all = 0.0;
  for (std::size_t c = 0; c < b.charts->charts.size(); ++c) {
    const Chart& chart = b.charts->charts[c];
    double area = 0.0;
    for (std::size_t j = 0; j < chart.boundary.size(); ++j) {
      const vec2 p = chart.uv_of(chart.boundary[j]), q = chart.uv_of(chart.boundary[(j + 1) % chart.boundary.size()]);
      area += 0.5 * (double(p.x) * q.y - double(q.x) * p.y);
    }
    const double texels = double(b.textures.clusters[c].size) * b.textures.clusters[c].size;
    area_texels += area * texels;
    all += texels;
  }
  EXPECT_NEAR(efficiency, area_texels / all, 0.02);
}

// Marble at the texel's surface point (p - box centre) / box diagonal, and the
// interpolated LOD 0 normal.
TEST(PbTextureBake, TexelsHoldTheMaterialAndNormalOfTheirSurfacePoint) {
  const Small s = small_case(MaterialSource::kMarble);
  const Aabb box = s.mesh.bounds();
  const float diagonal = glm::length(box.max - box.min);
  expect_texels(s, false, [&](const std::uint32_t* i, vec3 w) {
    const vec3 p = s.mesh.positions[i[0]] * w.x + s.mesh.positions[i[1]] * w.y + s.mesh.positions[i[2]] * w.z;
    const vec3 m = procedural_marble((p - box.center()) / diagonal, BakeOptions{}.marble_frequency);
    return vec3(srgb_encode(m.x), srgb_encode(m.y), srgb_encode(m.z));
  });
  expect_texels(s, true, [&](const std::uint32_t* i, vec3 w) {
    const vec3 n = glm::normalize(s.mesh.normals[i[0]] * w.x + s.mesh.normals[i[1]] * w.y + s.mesh.normals[i[2]] * w.z);
    return n * 0.5f + 0.5f;
  });
}

TEST(PbTextureBake, VertexColoursAreInterpolatedAtTheSurfacePoint) {
  const Small s = small_case(MaterialSource::kVertexColors);
  expect_texels(s, false, [&](const std::uint32_t* i, vec3 w) {
    const vec4 c = s.mesh.colors[i[0]] * w.x + s.mesh.colors[i[1]] * w.y + s.mesh.colors[i[2]] * w.z;
    return vec3(srgb_encode(c.x), srgb_encode(c.y), srgb_encode(c.z));
  });
}

// The mesh's own base-colour texture through its own UVs (uv_grid: uv = (x, y)):
// left half red, right half blue, times the material factor, decoded from sRGB.
TEST(PbTextureBake, BaseColourTextureIsSampledThroughTheMeshUvs) {
  Small s = small_case(MaterialSource::kMarble);
  Material m;
  m.base_color = vec4(0.5f, 1.0f, 1.0f, 1.0f);
  m.base_color_texture = Image8(64, 64, 4, 255);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      m.base_color_texture.at(x, y, 0) = x < 32 ? 200 : 0;
      m.base_color_texture.at(x, y, 1) = 0;
      m.base_color_texture.at(x, y, 2) = x < 32 ? 0 : 180;
    }
  s.mesh.materials = {m};
  BakeOptions options;
  options.lod_count = 3;
  auto textures = bake_textures(s.mesh, s.charts, options);  // kAuto picks the texture
  ASSERT_TRUE(textures.ok()) << textures.error().message;
  s.textures = std::move(*textures);
  const float red = srgb_encode(0.5f * srgb_decode(200.0f / 255.0f)), blue = srgb_decode(180.0f / 255.0f);
  std::size_t checked = 0;
  expect_texels(s, false, [&](const std::uint32_t* i, vec3 w) {
    const vec2 uv = s.mesh.uvs[i[0]] * w.x + s.mesh.uvs[i[1]] * w.y + s.mesh.uvs[i[2]] * w.z;
    ++checked;
    // Away from the colour edge (and the wrap-around at u = 0 and 1) the texture is constant.
    if (uv.x > 0.03f && uv.x < 0.47f) return vec3(red, 0.0f, 0.0f);
    if (uv.x > 0.53f && uv.x < 0.97f) return vec3(0.0f, 0.0f, srgb_encode(blue));
    return vec3(-1.0f);  // not checked
  });
  EXPECT_GT(checked, 1000u);
}

TEST(PbTextureBake, BadInputIsOneClearError) {
  Small s = small_case(MaterialSource::kMarble);
  s.mesh.colors.clear();
  BakeOptions options;
  options.material = MaterialSource::kVertexColors;
  auto no_colours = bake_textures(s.mesh, s.charts, options);
  ASSERT_FALSE(no_colours.ok());
  EXPECT_NE(no_colours.error().message.find("vertex colours"), std::string::npos) << no_colours.error().message;
  options.material = MaterialSource::kBaseColorTexture;
  EXPECT_FALSE(bake_textures(s.mesh, s.charts, options).ok());
  ChartOptions chart_options;
  chart_options.texture.max_size = 100;
  auto size = build_charts(s.mesh, std::vector<std::uint32_t>(s.mesh.triangle_count(), 0), 1, chart_options);
  ASSERT_FALSE(size.ok());
  EXPECT_NE(size.error().message.find("max_size"), std::string::npos) << size.error().message;
  options = {};
  options.lod_count = 9;  // textures of 32^2 and more: too small for 9 LODs
  auto too_many = bake_textures(s.mesh, s.charts, options);
  ASSERT_FALSE(too_many.ok());
  EXPECT_NE(too_many.error().message.find("below 2^8"), std::string::npos) << too_many.error().message;
  // Same triangle count, other vertices: the charts do not fit.
  Mesh shifted = s.mesh;
  for (std::uint32_t& i : shifted.indices) i = (i + 1) % std::uint32_t(shifted.vertex_count());
  auto wrong_charts = bake_textures(shifted, s.charts, {});
  ASSERT_FALSE(wrong_charts.ok());
  EXPECT_NE(wrong_charts.error().message.find("does not match"), std::string::npos) << wrong_charts.error().message;
  const Mesh other = pb_geometry::testing_meshes::icosphere(1);
  auto mismatch = bake_textures(other, s.charts, {});
  ASSERT_FALSE(mismatch.ok());
  EXPECT_NE(mismatch.error().message.find("triangles"), std::string::npos) << mismatch.error().message;
}

TEST(PbTexturePackage, RoundTripAndSingleLodReads) {
  const Small s = small_case(MaterialSource::kMarble);
  const fs::path path = fs::temp_directory_path() / "pb_texture_round_trip.ipt";
  ASSERT_TRUE(write_texture_package(path, s.textures).ok());
  auto read = read_texture_package(path);
  ASSERT_TRUE(read.ok()) << read.error().message;
  ASSERT_EQ(read->lod_count, s.textures.lod_count);
  ASSERT_EQ(read->clusters.size(), s.textures.clusters.size());
  for (std::size_t c = 0; c < s.textures.clusters.size(); ++c) {
    EXPECT_EQ(read->clusters[c].size, s.textures.clusters[c].size);
    EXPECT_EQ(read->clusters[c].chart_texels, s.textures.clusters[c].chart_texels);
    EXPECT_EQ(read->clusters[c].stretch, s.textures.clusters[c].stretch);
    for (int lod = 0; lod < s.textures.lod_count; ++lod) {
      EXPECT_EQ(read->clusters[c].albedo[std::size_t(lod)].pixels,
                s.textures.clusters[c].albedo[std::size_t(lod)].pixels);
      EXPECT_EQ(read->clusters[c].normal[std::size_t(lod)].pixels,
                s.textures.clusters[c].normal[std::size_t(lod)].pixels);
    }
  }
  auto one = read_texture_lod(path, 2, 1);
  ASSERT_TRUE(one.ok()) << one.error().message;
  EXPECT_EQ(one->first.pixels, s.textures.clusters[2].albedo[1].pixels);
  EXPECT_EQ(one->second.pixels, s.textures.clusters[2].normal[1].pixels);
  EXPECT_FALSE(read_texture_lod(path, 99, 0).ok());
  Image8 none(1, 1, 1);
  ASSERT_TRUE(read_texture_lod(path, 2, 1, &none).ok());
  EXPECT_TRUE(none.empty()) << "no AO in this package";

  // With AO textures (a synthetic AO of the point): they round-trip too, and one
  // (cluster, LOD) read returns its AO level.
  BakeOptions bake;
  bake.lod_count = 3;
  bake.threads = 2;
  bake.ambient_occlusion = [](std::span<const vec3> p, std::span<const vec3>, std::uint32_t) {
    std::vector<float> ao(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) ao[i] = std::clamp(p[i].x, 0.0f, 1.0f);
    return Result<std::vector<float>>(std::move(ao));
  };
  auto with_ao = bake_textures(s.mesh, s.charts, bake);
  ASSERT_TRUE(with_ao.ok()) << with_ao.error().message;
  ASSERT_TRUE(write_texture_package(path, *with_ao).ok());
  auto read_ao = read_texture_package(path);
  ASSERT_TRUE(read_ao.ok()) << read_ao.error().message;
  for (std::size_t c = 0; c < with_ao->clusters.size(); ++c) {
    ASSERT_EQ(read_ao->clusters[c].occlusion.size(), 3u);
    for (int lod = 0; lod < 3; ++lod) {
      EXPECT_EQ(read_ao->clusters[c].occlusion[std::size_t(lod)].pixels,
                with_ao->clusters[c].occlusion[std::size_t(lod)].pixels);
      EXPECT_EQ(read_ao->clusters[c].occlusion[std::size_t(lod)].channels, 1);
    }
  }
  Image8 ao;
  auto one_ao = read_texture_lod(path, 1, 2, &ao);
  ASSERT_TRUE(one_ao.ok()) << one_ao.error().message;
  EXPECT_EQ(ao.pixels, with_ao->clusters[1].occlusion[2].pixels);
  EXPECT_EQ(one_ao->first.pixels, with_ao->clusters[1].albedo[2].pixels);
  fs::remove(path);
}

// Version 2 files (FNV-1a 64 checksums, the format before XXH64) still read: the
// same file rewritten as version 2 with its blocks' FNV-1a sums reads back equal.
TEST(PbTexturePackage, ReadsVersion2FilesWithFnvChecksums) {
  const Small s = small_case(MaterialSource::kMarble);
  const fs::path path = fs::temp_directory_path() / "pb_texture_version2.ipt";
  ASSERT_TRUE(write_texture_package(path, s.textures).ok());
  std::string bytes = file_bytes(path);
  auto u32 = [&](std::size_t at) {
    std::uint32_t v;
    std::memcpy(&v, bytes.data() + at, 4);
    return v;
  };
  auto u64 = [&](std::size_t at) {
    std::uint64_t v;
    std::memcpy(&v, bytes.data() + at, 8);
    return v;
  };
  ASSERT_EQ(u32(4), 3u);
  const std::uint32_t lods = u32(8), clusters = u32(12);
  bytes[4] = 2;
  const std::size_t table = 20 + std::size_t(clusters) * 12;
  for (std::size_t b = 0; b < std::size_t(clusters) * lods; ++b) {
    const std::size_t entry = table + b * 24;
    std::uint64_t fnv = 14695981039346656037ull;  // FNV-1a 64 over the block
    for (std::uint64_t i = 0; i < u64(entry + 8); ++i)
      fnv = (fnv ^ std::uint8_t(bytes[std::size_t(u64(entry) + i)])) * 1099511628211ull;
    std::memcpy(bytes.data() + entry + 16, &fnv, 8);
  }
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  auto read = read_texture_package(path);
  ASSERT_TRUE(read.ok()) << read.error().message;
  ASSERT_EQ(read->clusters.size(), s.textures.clusters.size());
  for (std::size_t c = 0; c < s.textures.clusters.size(); ++c)
    EXPECT_EQ(read->clusters[c].albedo[0].pixels, s.textures.clusters[c].albedo[0].pixels);
  fs::remove(path);
}

TEST(PbTexturePackage, CorruptFilesGiveOneErrorNamingTheFile) {
  const Small s = small_case(MaterialSource::kMarble);
  const fs::path path = fs::temp_directory_path() / "pb_texture_corrupt.ipt";
  ASSERT_TRUE(write_texture_package(path, s.textures).ok());
  std::string bytes = file_bytes(path);
  auto write = [&](const std::string& data) { std::ofstream(path, std::ios::binary | std::ios::trunc) << data; };
  auto expect_error = [&](const std::string& part) {
    auto r = read_texture_package(path);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find(path.string()), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find(part), std::string::npos) << r.error().message;
  };
  std::string v4 = bytes;
  v4[4] = 4;
  write(v4);
  expect_error("version 4");
  write(bytes.substr(0, bytes.size() / 2));
  expect_error("past the end");
  std::string flipped = bytes;
  flipped[bytes.size() - 5] ^= 0x40;
  write(flipped);
  expect_error("checksum");
  write("IPB0 not a texture package");
  expect_error("not a texture package");
  fs::remove(path);
  auto missing = read_texture_package(path);
  ASSERT_FALSE(missing.ok());
}
