// No popping when a cluster moves from its coarsest static buffer into the CBH
// (issue #5), with textures: the coarse buffer, its UVs rewritten into the CBH
// atlas (build_coarse_atlas + rewrite_coarse_uvs) and drawn in one call by
// cbh::GlRenderer with pb_texture/textured.frag sampling the atlas, against
// pb_texture's pb_texture::GlRenderer drawing every cluster's coarsest static buffer
// with its own mipmapped texture (force_lod = coarsest). Same vertices, same
// texels (tests/pb_texture/coarse_atlas_test.cpp proves the bilinear samples
// equal in exact arithmetic), same fragment shader.
//
// Why not zero differing pixels: the rasterizer interpolates the UV in float,
// a0 + dadx x + dady y from the three vertex values. The atlas UV is
// (uv S + offset) / A (S the cluster texture's side, A the atlas's), and an
// offset does not commute with float rounding: the interpolated atlas position
// differs from the exact image of the interpolated cluster position by a few
// ulps of the atlas coordinate, ~2^-24 A ~ 1e-5..1e-4 texel. That moves the
// sRGB albedo's filtered value (llvmpipe filters it in float) by far less than a
// level: it flips an 8-bit rounding for ~1 pixel in 10^4. The RGBA8 normal map
// is filtered with 8-bit fixed-point weights: where a position lies within that
// distance of a 1/256-texel step, one weight moves by 1/256, the normal by up to
// a level, and lighting plus the sRGB encode (steep near black) make that up to
// 2 levels of output, on ~1-2% of the pixels (measured: 0.9-2.0%). Only a UV that stayed in
// cluster coordinates (scaled by a power of two) would round identically, and
// the CBH has one UV per vertex. The bounds asserted are those: at most 1 level
// (2 with the normal map), on at most 0.05% (3%) of the covered pixels; a UV
// error of a quarter texel, checked last, breaks them by far.
#include <ictinus/cbh/build.hpp>
#include <ictinus/cbh/gl_renderer.hpp>
#include <ictinus/gl/capture.hpp>
#include <ictinus/gl/context.hpp>
#include <ictinus/pb_texture/gl_renderer.hpp>
#include <ictinus/pb_texture/pack.hpp>

#include <ictinus/pb_geometry/pb_interface.h>
#include <ictinus/pb_texture/pbt_interface.h>
#include "../pb_texture/textured_sphere.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>

using namespace ictinus;
using namespace ictinus::pb_texture;

namespace {

constexpr int kSize = 256;

struct Diff {
  std::size_t differing = 0, covered = 0;
  int max_channel = 0;
};

Diff compare(const Image8& a, const Image8& b) {
  Diff d;
  for (std::size_t i = 0; i < a.pixels.size(); i += 4) {
    bool differs = false, covered = false;
    for (std::size_t k = 0; k < 3; ++k) {
      const int delta = std::abs(int(a.pixels[i + k]) - int(b.pixels[i + k]));
      d.max_channel = std::max(d.max_channel, delta);
      differs |= delta != 0;
      covered |= a.pixels[i + k] != 0;
    }
    d.differing += differs;
    d.covered += covered;
  }
  return d;
}

gl::Texture upload(const Image8& image, GLenum format) {
  gl::Texture t = gl::Texture::create_2d(format, image.width, image.height, 1);
  glTextureSubImage2D(t.id(), 0, 0, 0, image.width, image.height, GL_RGBA, GL_UNSIGNED_BYTE, image.pixels.data());
  glTextureParameteri(t.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);  // one level: the coarsest LOD's texels
  glTextureParameteri(t.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTextureParameteri(t.id(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTextureParameteri(t.id(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  return t;
}

TEST(CoarseAtlasGl, CbhWithTheAtlasDrawsTheCoarsestStaticBuffersPixelForPixel) {
  const auto& s = atlas_testing::textured_sphere();
  ASSERT_TRUE(s.error.empty()) << s.error;
  auto context = gl::Context::create({}, Reporter::stderr_reporter());
  ASSERT_TRUE(context.ok()) << context.error().message;
  auto target = gl::Framebuffer::create(kSize, kSize);
  ASSERT_TRUE(target.ok()) << target.error().message;

  auto atlas = build_coarse_atlas(s.pm, s.textures);
  ASSERT_TRUE(atlas.ok()) << atlas.error().message;
  auto coarse = cbh::build_coarse_buffer(s.pm);
  ASSERT_TRUE(coarse.ok()) << coarse.error().message;
  ASSERT_TRUE(rewrite_coarse_uvs(*atlas, *coarse).ok());
  auto cbh_renderer = cbh::GlRenderer::create(*coarse, "pb_texture/textured.frag");
  ASSERT_TRUE(cbh_renderer.ok()) << cbh_renderer.error().message;
  auto reference_renderer = pb_texture::GlRenderer::create(s.pm, s.textures);
  ASSERT_TRUE(reference_renderer.ok()) << reference_renderer.error().message;
  const gl::Texture albedo = upload(atlas->albedo, GL_SRGB8_ALPHA8);
  const gl::Texture normal = upload(atlas->normal, GL_RGBA8);

  const vec3 to_light = glm::normalize(vec3(0.3f, 1.0f, 0.5f));
  const int coarsest = s.pm.lod_count - 1;
  std::size_t compared = 0;
  for (const vec3 eye : {vec3(0.4f, 0.8f, 2.6f), vec3(-1.9f, -0.3f, 1.4f), vec3(0.1f, 2.2f, -0.9f)}) {
    Camera camera;
    camera.eye = eye;
    camera.target = {0, 0, 0};
    camera.aspect = 1.0f;
    camera.fit_depth_range(Sphere{{0, 0, 0}, 1.0f});
    for (const bool normal_map : {false, true}) {
      target->bind();
      glClearColor(0, 0, 0, 1);
      glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
      TexturedDrawOptions options;
      options.force_lod = coarsest;
      options.normal_map = normal_map;
      options.to_light = to_light;
      reference_renderer->draw(camera, options);
      const Image8 reference = gl::read_pixels(*target);

      glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
      const gl::Program& p = cbh_renderer->program();
      p.set(PB_UNIFORM_LOD, coarsest);
      p.set(PBT_UNIFORM_BLEND, int(PBT_BLEND_TWO_FETCH));
      p.set(PBT_UNIFORM_VIEW, int(PBT_VIEW_TEXTURED));
      p.set(PBT_UNIFORM_NORMAL_MAP, normal_map ? 1 : 0);
      glBindTextureUnit(PBT_SAMPLER_ALBEDO, albedo.id());
      glBindTextureUnit(PBT_SAMPLER_NORMAL, normal.id());
      const cbh::DrawRange all[] = {cbh_renderer->everything()};
      const cbh::DrawStats stats = cbh_renderer->draw(camera.view_projection(), all, {.to_light = to_light});
      EXPECT_EQ(stats.draw_calls, 1u);
      const Image8 through_cbh = gl::read_pixels(*target);

      const Diff d = compare(through_cbh, reference);
      ASSERT_GT(d.covered, std::size_t(kSize * kSize / 10)) << "the sphere is not in view";
      const std::string what = "eye (" + std::to_string(eye.x) + ", " + std::to_string(eye.y) + ", " +
                               std::to_string(eye.z) + "), normal map " + std::to_string(normal_map) + ": " +
                               std::to_string(d.differing) + " of " + std::to_string(d.covered) +
                               " pixels differ, by up to " + std::to_string(d.max_channel);
      std::printf("%s\n", what.c_str());
      EXPECT_LE(d.max_channel, normal_map ? 2 : 1) << what;
      EXPECT_LE(double(d.differing), (normal_map ? 0.03 : 0.0005) * double(d.covered)) << what;
      ++compared;

      if (!normal_map && compared == 1) {
        // The test's teeth: the same draw with every atlas UV off by a quarter texel in u.
        cbh::CoarseBuffer shifted = *coarse;
        for (auto& v : shifted.vertices) v.u += 0.25f / float(atlas->size);
        auto wrong = cbh::GlRenderer::create(shifted, "pb_texture/textured.frag");
        ASSERT_TRUE(wrong.ok()) << wrong.error().message;
        const gl::Program& q = wrong->program();
        q.set(PB_UNIFORM_LOD, coarsest);
        q.set(PBT_UNIFORM_NORMAL_MAP, 0);
        glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        const cbh::DrawRange whole[] = {wrong->everything()};
        wrong->draw(camera.view_projection(), whole, {.to_light = to_light});
        const Diff bad = compare(gl::read_pixels(*target), reference);
        std::printf("quarter-texel UV error: %zu pixels differ, by up to %d\n", bad.differing, bad.max_channel);
        EXPECT_GT(bad.max_channel, 2);
        EXPECT_GT(double(bad.differing), 0.05 * double(bad.covered));
      }
    }
  }
  EXPECT_EQ(compared, 6u);
}

}  // namespace
