// Texture LOD on the GPU (llvmpipe), on the textured bunny (procedural marble):
//   - the one-fetch blend (mip LOD + t) agrees with the two-fetch blend within
//     8-bit quantization;
//   - no texture seam shift at a buffer switch: at the switch distance a cluster
//     drawn from LOD i's buffer (geomorphed, t = 1) and from LOD i + 1's (t = 0)
//     gives the identical image, for both blends;
//   - textured progressive buffers against the full-resolution textured mesh at
//     the distance where LOD 2 is drawn: PSNR >= 30 dB over every covered pixel
//     (4x4 supersampled), and LOD 2's silhouette within a pixel of LOD 0's;
//   - the half-resolution AO texture is fetched and scales the ambient term.
#include <ictinus/core/mesh_io.hpp>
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
  TextureSet textures_ao;  // the same charts with AO textures: AO = 1/2 everywhere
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
    ChartOptions chart_options;
    chart_options.texture = {.occlusion = true, .texel_budget = 1 << 20};
    build.chart_uvs = chart_uv_provider(charts, chart_options);
    auto pm = pb_geometry::build_progressive_mesh(*mesh, build);
    EXPECT_TRUE(pm.ok()) << pm.error().message;
    BakeOptions bake;
    auto textures = bake_textures(*mesh, *charts, bake);
    EXPECT_TRUE(textures.ok()) << textures.error().message;
    bake.ambient_occlusion = [](std::span<const vec3> p, std::span<const vec3>, std::uint32_t) {
      return Result<std::vector<float>>(std::vector<float>(p.size(), 0.5f));
    };
    auto textures_ao = bake_textures(*mesh, *charts, bake);
    EXPECT_TRUE(textures_ao.ok()) << textures_ao.error().message;
    if (!pm.ok() || !textures.ok() || !textures_ao.ok()) return out;
    out.pm = std::move(*pm);
    out.textures = std::move(*textures);
    out.textures_ao = std::move(*textures_ao);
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
    auto renderer = pb_texture::GlRenderer::create(scene().pm, scene().textures);
    ASSERT_TRUE(renderer.ok()) << renderer.error().message;
    renderer_.emplace(std::move(*renderer));
    auto target = gl::Framebuffer::create(kSize, kSize);
    ASSERT_TRUE(target.ok()) << target.error().message;
    target_.emplace(std::move(*target));
    options_.bands.k = LodBands::min_k(scene().pm.max_cluster_radius, options_.bands.s);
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
  std::optional<pb_texture::GlRenderer> renderer_;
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
  const LodBands bands{options_.bands.k, options_.bands.s, scene().pm.lod_count};
  const Sphere& mesh = scene().bounds;
  int switches = 0;
  for (std::size_t c = 0; c < renderer_->cluster_count(); c += 3) {
    const Sphere& cluster = renderer_->cluster_bounds(c);
    const vec3 outward = cluster.center - mesh.center;
    for (int lod = 0; lod + 1 < bands.lod_count - 1; ++lod) {
      const float at = bands.band_start(lod + 1) * (1.0f + 1e-5f) + cluster.radius * kLodRadiusPadding;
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
// textured mesh (LOD 0 geometry, LOD 0 texture with GL's own mip selection),
// over every pixel either render covers, silhouette included.
//
// Both are rendered 4x4 supersampled and box-filtered to kSize^2: with one sample
// per pixel, any two renders of a silhouette against the black background differ
// by full contrast wherever an edge crosses a pixel centre on one side only. That
// aliasing, not LOD 2, is what made the single-sample PSNR over all covered pixels
// low (26.8 dB): the same LOD 0 mesh shifted by half a pixel scores lower still
// (23 dB, printed below), while every pixel that one single-sample render covers
// and the other does not is within one pixel of the other's coverage (asserted:
// LOD 2's silhouette error is below a pixel at its distance; the framing fits
// the bunny in the view at any distance, so the pixel size is what it is here,
// about 1/230 of the bunny).
TEST_F(TextureLod, PsnrAgainstFullResolutionAtTheLod2Distance) {
  const Sphere& s = scene().bounds;
  const float k = options_.bands.k;
  // Every cluster's nearest point in band 2, [2k, 4k).
  const Camera camera = look_at(s, vec3(0.3f, 0.35f, 1.0f), 2.0f * k + 2.0f * s.radius);
  TexturedDrawOptions full = options_;
  full.force_lod = 0;
  full.blend = TextureBlend::kHardware;

  // Single sample: the silhouette error in pixels, and the half-pixel baseline.
  pb_geometry::DrawStats stats;
  const Image8 pb_1 = render(camera, options_, &stats), reference_1 = render(camera, full);
  std::uint32_t drawn = 0;
  for (std::uint32_t n : stats.lod_histogram) drawn += n;
  EXPECT_GE(2 * stats.lod_histogram[2], drawn) << "LOD 2 should be the main LOD at this distance";
  std::size_t one_only = 0, farther = 0;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const bool a = covered(pb_1, x, y), b = covered(reference_1, x, y);
      if (a == b) continue;
      ++one_only;
      // The other render has the same coverage within one pixel (8-neighbourhood).
      const Image8& other = a ? reference_1 : pb_1;
      bool near = false;
      for (int dy = -1; dy <= 1 && !near; ++dy)
        for (int dx = -1; dx <= 1 && !near; ++dx) {
          const int xx = std::clamp(x + dx, 0, kSize - 1), yy = std::clamp(y + dy, 0, kSize - 1);
          near = covered(other, xx, yy) == a;
        }
      farther += !near;
    }
  EXPECT_EQ(farther, 0u) << "of " << one_only << " pixels covered by one render only: LOD 2's silhouette is off by "
                         << "more than a pixel";
  Camera shifted = camera;
  {
    const vec3 forward = glm::normalize(camera.target - camera.eye);
    const vec3 right = glm::normalize(glm::cross(forward, vec3(0.0f, 1.0f, 0.0f)));
    const float pixel = 2.0f * std::tan(0.5f * camera.fov_y) * glm::length(camera.target - camera.eye) / kSize;
    shifted.eye += right * (0.5f * pixel);
    shifted.target += right * (0.5f * pixel);
  }
  const Image8 reference_shifted = render(shifted, full);

  // 4x4 supersampled, box-filtered.
  auto big = gl::Framebuffer::create(4 * kSize, 4 * kSize);
  ASSERT_TRUE(big.ok()) << big.error().message;
  auto supersampled = [&](const TexturedDrawOptions& options) {
    big->bind();
    glClearColor(0.0f, 0.0f, 0.0f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    renderer_->draw(camera, options);
    const Image8 fine = gl::read_pixels(*big);
    Image8 out(kSize, kSize, 4, 255);
    for (int y = 0; y < kSize; ++y)
      for (int x = 0; x < kSize; ++x)
        for (int ch = 0; ch < 3; ++ch) {
          int sum = 0;
          for (int j = 0; j < 16; ++j) sum += fine.at(4 * x + j % 4, 4 * y + j / 4, ch);
          out.at(x, y, ch) = std::uint8_t((sum + 8) / 16);
        }
    return out;
  };
  const Image8 pb = supersampled(options_), reference = supersampled(full);

  struct Psnr {
    double all = 0.0, both = 0.0;
    std::size_t any = 0, both_pixels = 0;
  };
  auto psnr = [](const Image8& a, const Image8& b) {
    double squared_both = 0.0, squared_any = 0.0;
    Psnr out;
    for (int y = 0; y < kSize; ++y)
      for (int x = 0; x < kSize; ++x) {
        const bool ca = covered(a, x, y), cb = covered(b, x, y);
        if (!ca && !cb) continue;
        double squared = 0.0;
        for (int ch = 0; ch < 3; ++ch) {
          const double d = double(a.at(x, y, ch)) - double(b.at(x, y, ch));
          squared += d * d;
        }
        squared_any += squared;
        ++out.any;
        if (ca && cb) squared_both += squared, ++out.both_pixels;
      }
    auto db = [](double squared, std::size_t pixels) {
      return 10.0 * std::log10(255.0 * 255.0 / std::max(squared / double(3 * std::max<std::size_t>(pixels, 1)), 1e-12));
    };
    out.all = db(squared_any, out.any);
    out.both = db(squared_both, out.both_pixels);
    return out;
  };
  const Psnr aa = psnr(pb, reference), single = psnr(pb_1, reference_1),
             baseline = psnr(reference_shifted, reference_1);
  ASSERT_GT(aa.both_pixels, std::size_t(kSize * kSize / 10));
  std::printf(
      "textured PB (LOD 2) vs full-resolution textured mesh, 4x4 supersampled: PSNR %.2f dB over all %zu covered "
      "pixels, %.2f dB over the %zu both cover\n"
      "  one sample per pixel: %.2f dB over all %zu covered pixels (%zu covered by one only, all within a pixel of "
      "the other's coverage), %.2f dB over the %zu both cover\n"
      "  aliasing baseline, LOD 0 vs LOD 0 shifted by half a pixel, one sample: %.2f dB over all covered pixels\n",
      aa.all, aa.any, aa.both, aa.both_pixels, single.all, single.any, one_only, single.both, single.both_pixels,
      baseline.all);
  RecordProperty("psnr_db", std::to_string(aa.all));
  RecordProperty("psnr_both_covered_db", std::to_string(aa.both));
  RecordProperty("psnr_single_sample_db", std::to_string(single.all));
  EXPECT_GE(aa.all, 30.0);
}

// The AO texture: with AO 1/2 baked everywhere the AO view reads 128 on every
// covered pixel (and 255 without AO textures), and with no direct light (the
// ambient term alone) the lit colour is exactly half the linear colour of the
// same render with the AO switched off.
TEST_F(TextureLod, AoTextureScalesTheAmbientTerm) {
  auto with_ao = pb_texture::GlRenderer::create(scene().pm, scene().textures_ao);
  ASSERT_TRUE(with_ao.ok()) << with_ao.error().message;
  EXPECT_GT(with_ao->texture_bytes(), renderer_->texture_bytes());
  const Sphere& s = scene().bounds;
  const Camera camera = look_at(s, vec3(0.3f, 0.35f, 1.0f), 1.8f * options_.bands.k + s.radius);
  auto draw = [&](const pb_texture::GlRenderer& r, const TexturedDrawOptions& o) {
    target_->bind();
    glClearColor(0.0f, 0.0f, 0.0f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    r.draw(camera, o);
    return gl::read_pixels(*target_);
  };
  TexturedDrawOptions view = options_;
  view.view = TextureView::kOcclusion;
  const Image8 ao = draw(*with_ao, view), none = draw(*renderer_, view);
  std::size_t covered_pixels = 0, wrong = 0, wrong_none = 0;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      if (covered(ao, x, y)) {
        ++covered_pixels;
        wrong += std::abs(int(ao.at(x, y, 0)) - 128) > 1;
      }
      if (covered(none, x, y)) wrong_none += none.at(x, y, 0) != 255;
    }
  EXPECT_GT(covered_pixels, std::size_t(kSize * kSize / 10));
  EXPECT_EQ(wrong, 0u) << "of " << covered_pixels << " AO pixels not 128";
  EXPECT_EQ(wrong_none, 0u) << "without AO textures the AO view must be white";

  TexturedDrawOptions ambient = options_;
  ambient.to_light = vec3(0.0f);  // no direct term: colour = albedo * ambient * AO
  const Image8 on = draw(*with_ao, ambient);
  ambient.occlusion = false;
  const Image8 off = draw(*with_ao, ambient);
  int worst = 0;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      if (!covered(off, x, y)) continue;
      for (int ch = 0; ch < 3; ++ch) {
        const float half = srgb_encode(0.5f * srgb_decode(off.at(x, y, ch) / 255.0f)) * 255.0f;
        worst = std::max(worst, int(std::lround(std::abs(half - float(on.at(x, y, ch))))));
      }
    }
  std::printf("AO 1/2, ambient only: lit colour vs half the AO-off colour (linear): max difference %d / 255\n", worst);
  EXPECT_LE(worst, 2);
}
