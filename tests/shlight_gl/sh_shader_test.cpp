// shaders/shlight/sh.glsl against the CPU: the Cartesian evaluation in GLSL equals
// sh_evaluate of the SH coefficients (the basis sum, not the packed form) within
// float precision, in the vertex stage (sh_probe.vert, thousands of normals captured
// with transform feedback) and in the fragment stage (sh_probe.frag: a 128x128
// float image, one octahedral-encoded normal per pixel), for random SH and for the
// irradiance and radiance packings of a real sky's SH.
#include <ictinus/core/image_io.hpp>
#include <ictinus/gl/context.hpp>
#include <ictinus/gl/program.hpp>
#include <ictinus/shlight/projection.hpp>
#include <ictinus/shlight/sh.hpp>

#include <ictinus/shlight/shlight_interface.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <random>

using namespace ictinus;
using namespace ictinus::shlight;

namespace {

class ShShader : public ::testing::Test {
 protected:
  void SetUp() override {
    auto context = gl::Context::create({}, Reporter::stderr_reporter());
    ASSERT_TRUE(context.ok()) << context.error().message;
    context_ = std::move(*context);
    const gl::ShaderStage stages[] = {{GL_VERTEX_SHADER, "shlight/sh_probe.vert"}};
    auto program = gl::Program::load(stages);
    ASSERT_TRUE(program.ok()) << program.error().message;
    program_ = std::move(*program);
  }

  std::vector<vec3> evaluate_on_gpu(const ShCartesian& sh, const std::vector<vec3>& normals) {
    const gl::Buffer block = gl::Buffer::of<ShCartesian>(std::span(&sh, 1));
    const gl::Buffer input = gl::Buffer::of<vec3>(normals);
    const auto vao = gl::VertexArray::create();
    glVertexArrayVertexBuffer(vao.id(), 0, input.id(), 0, sizeof(vec3));
    glEnableVertexArrayAttrib(vao.id(), SHL_ATTRIB_NORMAL);
    glVertexArrayAttribFormat(vao.id(), SHL_ATTRIB_NORMAL, 3, GL_FLOAT, GL_FALSE, 0);
    glVertexArrayAttribBinding(vao.id(), SHL_ATTRIB_NORMAL, 0);
    const std::size_t count = normals.size();
    const gl::Buffer captured = gl::Buffer::create(std::vector<std::byte>(count * sizeof(vec3)), GL_MAP_READ_BIT);
    glBindBufferBase(GL_UNIFORM_BUFFER, SHL_BINDING_PROBE, block.id());
    glBindBufferBase(GL_TRANSFORM_FEEDBACK_BUFFER, 0, captured.id());
    auto target = gl::Framebuffer::create(4, 4);  // headless: no default framebuffer
    EXPECT_TRUE(target.ok());
    target->bind();
    glEnable(GL_RASTERIZER_DISCARD);
    program_.use();
    glBindVertexArray(vao.id());
    glBeginTransformFeedback(GL_POINTS);
    glDrawArrays(GL_POINTS, 0, static_cast<GLsizei>(count));
    glEndTransformFeedback();
    glDisable(GL_RASTERIZER_DISCARD);
    std::vector<vec3> out(count);
    glGetNamedBufferSubData(captured.id(), 0, static_cast<GLsizeiptr>(count * sizeof(vec3)), out.data());
    EXPECT_EQ(glGetError(), GLenum(GL_NO_ERROR));
    return out;
  }

  // GPU vs sh_evaluate(sh, n): relative to the function's scale (float rounding of a
  // sum of nine terms of that size).
  void expect_agree(const SH9Color& sh, int count) {
    std::mt19937 rng(count);
    std::normal_distribution<float> g;
    std::vector<vec3> normals;
    for (int i = 0; i < count; ++i) normals.push_back(glm::normalize(vec3(g(rng), g(rng), g(rng))));
    normals.push_back({0, 1, 0});
    normals.push_back({0, -1, 0});
    const std::vector<vec3> gpu = evaluate_on_gpu(sh_cartesian(sh), normals);
    ASSERT_EQ(gpu.size(), normals.size());
    float scale = 0.0f;
    for (const vec3& c : sh.c) scale = std::max({scale, std::abs(c.x), std::abs(c.y), std::abs(c.z)});
    for (std::size_t i = 0; i < normals.size(); ++i) {
      const vec3 cpu = sh_evaluate(sh, normals[i]);
      EXPECT_LT(glm::length(gpu[i] - cpu), 1e-5f * scale) << "normal " << i << " cpu " << cpu.x << " gpu " << gpu[i].x;
    }
  }

  // Renders sh_probe.frag into a size x size RGBA32F target; returns rgb per pixel, rows bottom up.
  std::vector<vec4> render_image(const ShCartesian& sh, int size) {
    const gl::ShaderStage stages[] = {{GL_VERTEX_SHADER, "shlight/sky.vert"},
                                      {GL_FRAGMENT_SHADER, "shlight/sh_probe.frag"}};
    auto program = gl::Program::load(stages);
    EXPECT_TRUE(program.ok()) << program.error().message;
    if (!program.ok()) return {};
    const gl::Texture color = gl::Texture::create_2d(GL_RGBA32F, size, size);
    GLuint framebuffer = 0;
    glCreateFramebuffers(1, &framebuffer);
    glNamedFramebufferTexture(framebuffer, GL_COLOR_ATTACHMENT0, color.id(), 0);
    EXPECT_EQ(glCheckNamedFramebufferStatus(framebuffer, GL_FRAMEBUFFER), GLenum(GL_FRAMEBUFFER_COMPLETE));
    glBindFramebuffer(GL_FRAMEBUFFER, framebuffer);
    glViewport(0, 0, size, size);
    glDisable(GL_DEPTH_TEST);
    const gl::Buffer block = gl::Buffer::of<ShCartesian>(std::span(&sh, 1));
    glBindBufferBase(GL_UNIFORM_BUFFER, SHL_BINDING_PROBE, block.id());
    const auto vao = gl::VertexArray::create();
    glBindVertexArray(vao.id());
    program->use();
    glDrawArrays(GL_TRIANGLES, 0, 3);
    std::vector<vec4> out(std::size_t(size) * size);
    glGetTextureImage(color.id(), 0, GL_RGBA, GL_FLOAT, GLsizei(out.size() * sizeof(vec4)), out.data());
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glDeleteFramebuffers(1, &framebuffer);
    EXPECT_EQ(glGetError(), GLenum(GL_NO_ERROR));
    return out;
  }

  std::unique_ptr<gl::Context> context_;
  gl::Program program_;
};

// The CPU twin of sh_probe.frag's octahedral decoding.
vec3 octahedral_normal(vec2 e) {
  vec3 n(e, 1.0f - std::abs(e.x) - std::abs(e.y));
  if (n.z < 0.0f)
    n = vec3((1.0f - std::abs(n.y)) * (n.x >= 0.0f ? 1.0f : -1.0f),
             (1.0f - std::abs(n.x)) * (n.y >= 0.0f ? 1.0f : -1.0f), n.z);
  return glm::normalize(n);
}

TEST_F(ShShader, FragmentStageImageEqualsCpu) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  SH9Color sh;
  for (auto& c : sh.c) c = vec3(u(rng), u(rng), u(rng));
  const int size = 128;
  const std::vector<vec4> image = render_image(sh_cartesian(sh), size);
  ASSERT_EQ(image.size(), std::size_t(size) * size);
  float scale = 0.0f;
  for (const vec3& c : sh.c) scale = std::max({scale, std::abs(c.x), std::abs(c.y), std::abs(c.z)});
  int checked = 0;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const vec2 ndc(2.0f * (x + 0.5f) / size - 1.0f, 2.0f * (y + 0.5f) / size - 1.0f);  // GL rows bottom up
      const vec3 cpu = sh_evaluate(sh, octahedral_normal(ndc));
      const vec3 gpu(image[std::size_t(y) * size + x]);
      // Interpolated v_ndc differs from the exact pixel centre by float rounding: 1e-5 of the scale.
      EXPECT_LT(glm::length(gpu - cpu), 1e-5f * scale) << "pixel " << x << "," << y;
      ++checked;
    }
  EXPECT_EQ(checked, size * size);
}

TEST_F(ShShader, RandomShEqualsCpu) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  for (int k = 0; k < 4; ++k) {
    SH9Color sh;
    for (auto& c : sh.c) c = vec3(u(rng), u(rng), u(rng));
    expect_agree(sh, 4096);
  }
}

TEST_F(ShShader, RealSkyIrradianceAndRadianceEqualCpu) {
  const auto path = std::filesystem::path(ICTINUS_DATA_DIR) / "skies/sunrise.exr";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " missing: run scripts/setup.sh";
  auto sky = load_image_float(path);
  ASSERT_TRUE(sky.ok()) << sky.error().message;
  auto radiance = project_environment(*sky, EnvLayout::kLatlong, path.string());
  ASSERT_TRUE(radiance.ok()) << radiance.error().message;
  expect_agree(*radiance, 8192);
  expect_agree(sh_irradiance_from_radiance(*radiance), 8192);
}

}  // namespace
