// Texture LOD on the GPU (llvmpipe), on the textured bunny (procedural marble):
//   - the one-fetch blend (mip LOD + t) agrees with the two-fetch blend within
//     8-bit quantization;
//   - no texture seam shift at a buffer switch: at the switch distance a cluster
//     drawn from LOD i's buffer (geomorphed, t = 1) and from LOD i + 1's (t = 0)
//     gives the identical image, for both blends;
//   - textured progressive buffers against the full-resolution textured mesh at
//     the distance where LOD 2 is drawn: PSNR >= 30 dB.
#include <ictinus/gl/capture.hpp>
#include <ictinus/gl/context.hpp>
#include <ictinus/pb_geometry/build.hpp>
#include <ictinus/pb_texture/bake.hpp>
#include <ictinus/pb_texture/charts.hpp>
#include <ictinus/pb_texture/gl_renderer.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

namespace fs = std::filesystem;
using namespace ictinus;
using namespace ictinus::pb_texture;

namespace {

const fs::path kBunny = fs::path(ICTINUS_DATA_DIR) / "meshes/bunny00.off";
constexpr int kSize = 256;

struct Scene {
  pb_geometry::ProgressiveMesh pm;
  TextureSet textures;
  Sphere bounds;
};

const Scene& scene() {
  static Scene s = [] {
    Scene out;
    auto mesh = load_mesh(kBunny);
    EXPECT_TRUE(mesh.ok());
    if (!mesh.ok()) return out;
    auto charts = std::make_shared<ChartSet>();
    pb_geometry::BuildOptions build;
    build.chart_uvs = chart_uv_provider(charts);
    auto pm = pb_geometry::build_progressive_mesh(*mesh, build);
    EXPECT_TRUE(pm.ok()) << pm.error().message;
    BakeOptions bake;
    bake.texel_budget = 1 << 20;
    auto textures = bake_textures(*mesh, *charts, bake);
    EXPECT_TRUE(textures.ok()) << textures.error().message;
    if (!pm.ok() || !textures.ok()) return out;
    out.pm = std::move(*pm);
    out.textures = std::move(*textures);
    out.bounds = Sphere::around(out.pm.bounds);
    return out;
  }();
  return s;
}

class TextureLod : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kBunny)) GTEST_SKIP() << kBunny << " missing: run scripts/setup.sh";
    auto context = gl::Context::create({}, Reporter::stderr_reporter());
    ASSERT_TRUE(context.ok()) << context.error().message;
    context_ = std::move(*context);
    ASSERT_FALSE(scene().pm.clusters.empty());
    auto renderer = TexturedRenderer::create(scene().pm, scene().textures);
    ASSERT_TRUE(renderer.ok()) << renderer.error().message;
    renderer_.emplace(std::move(*renderer));
    auto target = gl::Framebuffer::create(kSize, kSize);
    ASSERT_TRUE(target.ok()) << target.error().message;
    target_.emplace(std::move(*target));
    options_.bands.k = pb_geometry::LodBands::min_k(scene().pm.max_cluster_radius, options_.bands.s);
  }

  Image8 render(const Camera& camera, const TexturedDrawOptions& options,
                pb_geometry::DrawStats* stats = nullptr) const {
    target_->bind();
    glClearColor(0.0f, 0.0f, 0.0f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    const pb_geometry::DrawStats s = renderer_->draw(camera, options);
    if (stats) *stats = s;
    return gl::read_pixels(*target_);
  }

  // Looking at `target` (radius r) from `distance` along `direction`.
  static Camera look_at(const Sphere& target, vec3 direction, float distance) {
    Camera c;
    c.aspect = 1.0f;
    c.eye = target.center + glm::normalize(direction) * distance;
    c.target = target.center;
    c.fov_y = 2.0f * std::asin(std::min(0.99f, 1.1f * target.radius / distance));
    c.fit_depth_range(target);
    return c;
  }

  std::unique_ptr<gl::Context> context_;
  std::optional<TexturedRenderer> renderer_;
  std::optional<gl::Framebuffer> target_;
  TexturedDrawOptions options_;
};

std::size_t differing_pixels(const Image8& a, const Image8& b) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.pixels.size(); i += 4)
    n += a.pixels[i] != b.pixels[i] || a.pixels[i + 1] != b.pixels[i + 1] || a.pixels[i + 2] != b.pixels[i + 2];
  return n;
}

int max_difference(const Image8& a, const Image8& b) {
  int worst = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i)
    worst = std::max(worst, std::abs(int(a.pixels[i]) - int(b.pixels[i])));
  return worst;
}

bool covered(const Image8& image, int x, int y) {
  return image.at(x, y, 0) != 0 || image.at(x, y, 1) != 0 || image.at(x, y, 2) != 0;
}

}  // namespace

TEST_F(TextureLod, OneFetchAgreesWithTwoFetchWithinQuantization) {
  const Sphere& s = scene().bounds;
  const float k = options_.bands.k;
  int worst = 0;
  std::size_t morphing_views = 0;
  for (const float distance : {1.3f * k, 1.8f * k, 2.7f * k, 3.6f * k}) {
    const Camera camera = look_at(s, vec3(0.3f, 0.35f, 1.0f), distance + s.radius);
    TexturedDrawOptions two = options_;
    two.view = TextureView::kAlbedo;  // the fetched values themselves, before lighting and sRGB encoding
    TexturedDrawOptions one = two;
    two.blend = TextureBlend::kTwoFetch;
    one.blend = TextureBlend::kOneFetch;
    pb_geometry::DrawStats stats;
    const Image8 a = render(camera, two, &stats), b = render(camera, one);
    TexturedDrawOptions unmorphed = two;
    unmorphed.geomorph = false;  // t = 0 everywhere: differs where the views morph
    morphing_views += max_difference(a, render(camera, unmorphed)) > 0;
    worst = std::max(worst, max_difference(a, b));
  }
  std::printf("one-fetch vs two-fetch: max channel difference %d / 255\n", worst);
  EXPECT_GT(morphing_views, 0u);
  EXPECT_LE(worst, 1);
}

// At the switch distance d_{i+1} (just past it, so float rounding cannot make
// t < 1), a cluster whose nearest point is there draws LOD i + 1 with t = 0; its
// LOD i buffer, geomorphed, has t = 1 at every vertex: the same positions, the
// same UVs (a parent's UV in the same chart) and, since LOD i + 1's texture is mip
// level i + 1, the same texels. The images must be identical.
TEST_F(TextureLod, NoTextureSeamShiftAtABufferSwitch) {
  const pb_geometry::LodBands bands{options_.bands.k, options_.bands.s, scene().pm.lod_count};
  const Sphere& mesh = scene().bounds;
  int switches = 0;
  for (std::size_t c = 0; c < renderer_->cluster_count(); c += 3) {
    const Sphere& cluster = renderer_->cluster_bounds(c);
    const vec3 outward = cluster.center - mesh.center;
    for (int lod = 0; lod + 1 < bands.lod_count - 1; ++lod) {
      const float at =
          bands.band_start(lod + 1) * (1.0f + 1e-5f) + cluster.radius * pb_geometry::LodBands::kRadiusPadding;
      const Camera camera = look_at(cluster, glm::length(outward) > 0.0f ? outward : vec3(0, 0, 1), at);
      for (const TextureBlend blend : {TextureBlend::kTwoFetch, TextureBlend::kOneFetch}) {
        TexturedDrawOptions after = options_;
        after.blend = blend;
        after.only_cluster = int(c);
        pb_geometry::DrawStats stats;
        const Image8 coarse = render(camera, after, &stats);
        ASSERT_EQ(stats.lod_histogram[std::size_t(lod + 1)], 1u) << "cluster " << c << " should draw LOD " << lod + 1;
        TexturedDrawOptions before = after;
        before.force_lod = lod;
        before.force_geomorph = true;
        const Image8 fine = render(camera, before);
        std::size_t pixels = 0;
        for (int y = 0; y < kSize; ++y)
          for (int x = 0; x < kSize; ++x) pixels += covered(coarse, x, y);
        EXPECT_GT(pixels, 100u) << "cluster " << c << " not visible";
        // pb_geometry also lists a surviving face's corners in the same rotation in
        // both buffers, so even the rasterizer's interpolation is bit-identical.
        const std::string what = "cluster " + std::to_string(c) + " LOD " + std::to_string(lod) + " -> " +
                                 std::to_string(lod + 1) +
                                 (blend == TextureBlend::kOneFetch ? " one-fetch" : " two-fetch");
        EXPECT_EQ(max_difference(coarse, fine), 0) << differing_pixels(coarse, fine) << " pixels differ, " << what;
        ++switches;
      }
    }
  }
  EXPECT_GT(switches, 0);
}

// PSNR of the textured PB at the LOD 2 distance against the full-resolution
// textured mesh (LOD 0 geometry, LOD 0 texture with GL's own mip selection).
// Asserted over the pixels both renders cover: what the textures and shading
// decide. Silhouette pixels (covered by one render only: LOD 2's coarser outline,
// pb_geometry's business) are reported separately with the PSNR over all covered
// pixels, which they dominate.
TEST_F(TextureLod, PsnrAgainstFullResolutionAtTheLod2Distance) {
  const Sphere& s = scene().bounds;
  const float k = options_.bands.k;
  // Every cluster's nearest point in band 2, [2k, 4k).
  const Camera camera = look_at(s, vec3(0.3f, 0.35f, 1.0f), 2.0f * k + 2.0f * s.radius);
  pb_geometry::DrawStats stats;
  const Image8 pb = render(camera, options_, &stats);
  TexturedDrawOptions full = options_;
  full.force_lod = 0;
  full.blend = TextureBlend::kHardware;
  const Image8 reference = render(camera, full);
  std::uint32_t drawn = 0;
  for (std::uint32_t n : stats.lod_histogram) drawn += n;
  EXPECT_GE(2 * stats.lod_histogram[2], drawn) << "LOD 2 should be the main LOD at this distance";
  double squared_both = 0.0, squared_any = 0.0;
  std::size_t both = 0, any = 0;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const bool a = covered(pb, x, y), b = covered(reference, x, y);
      if (!a && !b) continue;
      double squared = 0.0;
      for (int ch = 0; ch < 3; ++ch) {
        const double d = double(pb.at(x, y, ch)) - double(reference.at(x, y, ch));
        squared += d * d;
      }
      squared_any += squared;
      ++any;
      if (a && b) squared_both += squared, ++both;
    }
  ASSERT_GT(both, std::size_t(kSize * kSize / 10));
  auto psnr = [](double squared, std::size_t pixels) {
    return 10.0 * std::log10(255.0 * 255.0 / std::max(squared / double(3 * pixels), 1e-12));
  };
  const double inside = psnr(squared_both, both), overall = psnr(squared_any, any);
  std::printf(
      "textured PB (LOD 2) vs full-resolution textured mesh: PSNR %.2f dB over the %zu pixels both cover; "
      "%.2f dB over all %zu covered pixels (%zu silhouette pixels covered by one only)\n",
      inside, both, overall, any, any - both);
  RecordProperty("psnr_db", std::to_string(inside));
  RecordProperty("psnr_with_silhouette_db", std::to_string(overall));
  EXPECT_GE(inside, 30.0);
}
