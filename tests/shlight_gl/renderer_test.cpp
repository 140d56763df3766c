// shade.frag through shlight::GlRenderer against closed forms: a quad facing the camera
// with known AO and bent normal under constant skies and a known sun, read back and
// compared with the display transform of the expected radiance:
//   ambient   albedo * L * AO              (SH irradiance pi L, / pi, x AO)
//   sun       albedo * E cos / pi
//   fade      the mix of the two conditions' results by the weight
//   haze      mix(color, L, 1 - exp(-density * distance))
//   clouds    the sun dimmed by `strength` under a white (cloudy) sky texture, not under a blue
//             one, nor where the lookup is the sun's own glare.
#include <ictinus/gl/capture.hpp>
#include <ictinus/gl/context.hpp>
#include <ictinus/shlight/gl_renderer.hpp>

#include <gtest/gtest.h>

#include <cmath>

using namespace ictinus;
using namespace ictinus::shlight;

namespace {

SH9Color constant_sky(vec3 radiance) {
  SH9Color sh;
  sh[0] = radiance * (2.0f * std::sqrt(kPi));  // L00 of a uniform sky
  return sh;
}

float display(float x) {
  const float c = 1.0f - std::exp(-x);
  return 255.0f * (c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f);
}

class ShlightRendererTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto context = gl::Context::create({}, Reporter::stderr_reporter());
    ASSERT_TRUE(context.ok()) << context.error().message;
    context_ = std::move(*context);
    auto renderer = shlight::GlRenderer::create();
    ASSERT_TRUE(renderer.ok()) << renderer.error().message;
    renderer_.emplace(std::move(*renderer));
    Mesh quad;
    quad.positions = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
    quad.normals.assign(4, vec3(0, 0, 1));
    quad.indices = {0, 1, 2, 0, 2, 3};
    AoBake bake;
    bake.ambient_occlusion.assign(4, 0.5f);
    bake.bent_normals.assign(4, vec3(0, 0, 1));
    auto id = renderer_->upload(quad, bake);
    ASSERT_TRUE(id.ok()) << id.error().message;
    // The quad at x = 20 (model_), looked at from 3 in front: off the scene's centre, so
    // the cloud lookup (from the centre, where the sun ray meets the layer) is far from the sun.
    camera_.eye = {20, 0, 3};
    camera_.target = {20, 0, 0};
    camera_.aspect = 1.0f;
    options_.albedo = vec3(0.6f);
  }

  // The centre pixel's red channel.
  float render(const ShadeOptions& options) {
    auto target = gl::Framebuffer::create(32, 32);
    EXPECT_TRUE(target.ok());
    target->bind();
    glClearColor(0, 0, 0, 1);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    renderer_->draw(0, camera_, model_, options);
    const Image8 pixels = gl::read_pixels(*target);
    return float(pixels.at(16, 16, 0));
  }

  std::unique_ptr<gl::Context> context_;
  std::optional<shlight::GlRenderer> renderer_;
  Camera camera_;
  mat4 model_ = glm::translate(mat4(1.0f), vec3(20, 0, 0));
  ShadeOptions options_;
};

TEST_F(ShlightRendererTest, AmbientIsShIrradianceAtTheBentNormalTimesAo) {
  ShadeOptions o = options_;
  o.a.sky = o.b.sky = constant_sky(vec3(0.8f));
  EXPECT_NEAR(render(o), display(0.6f * 0.8f * 0.5f), 1.0f);
}

TEST_F(ShlightRendererTest, SunIsLambertianOnTheNormal) {
  ShadeOptions o = options_;
  o.a.sun_direction = o.b.sun_direction = glm::normalize(vec3(0.0f, 0.6f, 0.8f));
  o.a.sun_irradiance = o.b.sun_irradiance = vec3(2.0f);
  EXPECT_NEAR(render(o), display(0.6f * 2.0f * 0.8f / kPi), 1.0f);
  o.a.sun_direction = o.b.sun_direction = vec3(0, 0, -1);  // from behind: nothing
  EXPECT_NEAR(render(o), 0.0f, 1.0f);
}

TEST_F(ShlightRendererTest, FadeMixesTheTwoConditions) {
  ShadeOptions o = options_;
  o.a.sky = constant_sky(vec3(0.2f));
  o.b.sky = constant_sky(vec3(1.4f));
  for (const float fade : {0.0f, 0.25f, 1.0f}) {
    o.fade = fade;
    EXPECT_NEAR(render(o), display(0.6f * 0.5f * glm::mix(0.2f, 1.4f, fade)), 1.0f) << "fade " << fade;
  }
}

TEST_F(ShlightRendererTest, HazeBlendsTowardTheShSkyColourByDistance) {
  ShadeOptions o = options_;
  o.a.sky = o.b.sky = constant_sky(vec3(0.8f));
  o.haze_density = 0.3f;
  const float color = 0.6f * 0.8f * 0.5f, haze = 1.0f - std::exp(-0.3f * 3.0f);  // the quad's centre is 3 away
  EXPECT_NEAR(render(o), display(glm::mix(color, 0.8f, haze)), 1.0f);
}

TEST_F(ShlightRendererTest, CloudShadowsDimTheSunUnderACloudySky) {
  ShadeOptions o = options_;
  o.a.sun_direction = o.b.sun_direction = glm::normalize(vec3(0.0f, 0.6f, 0.8f));
  o.a.sun_irradiance = o.b.sun_irradiance = vec3(2.0f);
  o.cloud_height = 10.0f;
  o.cloud_strength = 0.5f;
  o.cloud_start = 0.1f;
  const float sun = 0.6f * 2.0f * 0.8f / kPi;
  ASSERT_TRUE(renderer_->set_skies(ImageF(64, 32, 3, 0.9f), ImageF(64, 32, 3, 0.9f)).ok());  // white: overcast
  EXPECT_NEAR(render(o), display(sun * 0.5f), 1.0f);
  // At the scene's centre the lookup is the sun's own direction: glare, not cloud.
  model_ = mat4(1.0f);
  camera_.eye = {0, 0, 3};
  camera_.target = {0, 0, 0};
  EXPECT_NEAR(render(o), display(sun), 1.0f);
  model_ = glm::translate(mat4(1.0f), vec3(20, 0, 0));
  camera_.eye = {20, 0, 3};
  camera_.target = {20, 0, 0};
  ImageF blue(64, 32, 3);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 64; ++x) blue.at(x, y, 0) = 0.2f, blue.at(x, y, 1) = 0.3f, blue.at(x, y, 2) = 1.0f;
  ASSERT_TRUE(renderer_->set_skies(blue, blue).ok());
  EXPECT_NEAR(render(o), display(sun), 1.0f);
}

TEST_F(ShlightRendererTest, BadUploadsAndSkiesAreErrors) {
  Mesh quad;
  quad.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  quad.normals.assign(3, vec3(0, 0, 1));
  quad.indices = {0, 1, 2};
  AoBake short_bake;
  short_bake.ambient_occlusion.assign(2, 1.0f);
  short_bake.bent_normals.assign(2, vec3(0, 0, 1));
  auto bad = renderer_->upload(quad, short_bake, "statue");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("statue: "), std::string::npos);
  EXPECT_FALSE(renderer_->set_skies(ImageF(32, 32, 3, 1.0f), ImageF(64, 32, 3, 1.0f)).ok());
}

}  // namespace
