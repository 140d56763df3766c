// GlDepthPyramid on a real headless context: every level holds the farthest depth it
// covers; the GPU's box test agrees with the CPU reference (depth_pyramid.hpp); a box
// it hides is hidden (it passes no sample against the depth), and the boxes behind a
// wall are hidden.
#include <ictinus/occlusion/depth_pyramid.hpp>
#include <ictinus/occlusion/gl_depth_pyramid.hpp>

#include <ictinus/core/camera.hpp>
#include <ictinus/core/hash.hpp>
#include <ictinus/gl/context.hpp>
#include <ictinus/gl/program.hpp>

#include <ictinus/occlusion/occlusion_interface.h>

#include <gtest/gtest.h>

#include "unit_cube.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <vector>

using namespace ictinus;
using namespace ictinus::occlusion;

namespace {

std::vector<float> read_level(GLuint texture, int level, ivec2 size) {
  std::vector<float> v(std::size_t(size.x) * size.y);
  glGetTextureImage(texture, level, GL_RED, GL_FLOAT, GLsizei(v.size() * sizeof(float)), v.data());
  return v;
}

gl::Texture depth_texture(ivec2 size) {
  gl::Texture t = gl::Texture::create_2d(GL_DEPTH_COMPONENT32F, size.x, size.y);
  glTextureParameteri(t.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTextureParameteri(t.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  return t;
}

class DepthPyramidGl : public ::testing::Test {
 protected:
  void SetUp() override {
    auto created = gl::Context::create({}, {});
    ASSERT_TRUE(created.ok()) << created.error().message;
    context_ = std::move(*created);
  }
  std::unique_ptr<gl::Context> context_;
};

TEST_F(DepthPyramidGl, EveryLevelHoldsTheFarthestDepthItCovers) {
  const ivec2 size(203, 117);  // odd both ways: the edge texels cover fewer below
  std::vector<float> depth(std::size_t(size.x) * size.y);
  for (std::size_t i = 0; i < depth.size(); ++i) depth[i] = 0.999f * unit_float(hash32(std::uint32_t(i) * 7919u));
  const gl::Texture source = depth_texture(size);
  glTextureSubImage2D(source.id(), 0, 0, 0, size.x, size.y, GL_DEPTH_COMPONENT, GL_FLOAT, depth.data());
  auto pyramid = GlDepthPyramid::create(size);
  ASSERT_TRUE(pyramid.ok()) << pyramid.error().message;
  pyramid->build(source.id());
  ASSERT_EQ(pyramid->levels(), pyramid_levels(size));
  EXPECT_EQ(pyramid->levels(), 8) << "203 -> 101 -> 50 -> 25 -> 12 -> 6 -> 3 -> 1, as GL's mip levels";
  int wrong = 0;
  for (int level = 0; level < pyramid->levels(); ++level) {
    const ivec2 s = pyramid_level_size(size, level);
    const auto texels = read_level(pyramid->texture(), level, s);
    for (int y = 0; y < s.y; ++y)
      for (int x = 0; x < s.x; ++x) {
        // Independently: the level-0 pixels this texel covers, its 2^l x 2^l block, the
        // last row's and column's through the image's edge.
        const int x_end = x == s.x - 1 ? size.x : (x + 1) << level;
        const int y_end = y == s.y - 1 ? size.y : (y + 1) << level;
        float farthest = 0.0f;
        for (int py = y << level; py < y_end; ++py)
          for (int px = x << level; px < x_end; ++px)
            farthest = std::max(farthest, depth[std::size_t(py) * size.x + px]);
        wrong += texels[std::size_t(y) * s.x + x] != farthest;
      }
  }
  EXPECT_EQ(wrong, 0);
}

// A wall across the middle of the view and boxes all around it.
TEST_F(DepthPyramidGl, HiddenBoxesAreCulledAndNoCulledBoxShows) {
  const ivec2 size(160, 90);
  const gl::ShaderStage stages[] = {{GL_VERTEX_SHADER, "occlusion/probe.vert"},
                                    {GL_FRAGMENT_SHADER, "occlusion/probe.frag"}};
  auto program = gl::Program::load(stages);
  ASSERT_TRUE(program.ok()) << program.error().message;
  const test::UnitCube cube = test::UnitCube::create();

  const gl::Texture depth = depth_texture(size);
  GLuint fbo = 0;
  glCreateFramebuffers(1, &fbo);
  glNamedFramebufferTexture(fbo, GL_DEPTH_ATTACHMENT, depth.id(), 0);
  glNamedFramebufferDrawBuffer(fbo, GL_NONE);
  ASSERT_EQ(glCheckNamedFramebufferStatus(fbo, GL_FRAMEBUFFER), GLenum(GL_FRAMEBUFFER_COMPLETE));

  Camera camera;
  camera.eye = vec3(0, 0, 0);
  camera.target = vec3(0, 0, -1);
  camera.fov_y = glm::radians(60.0f);
  camera.aspect = float(size.x) / float(size.y);
  camera.z_near = 0.1f;
  camera.z_far = 100.0f;
  const mat4 vp = camera.view_projection();
  auto draw_box = [&](const Aabb& box) {
    program->set(OCCLUSION_UNIFORM_VIEW_PROJECTION, vp);
    program->set(OCCLUSION_UNIFORM_BOX_MIN, box.min);
    program->set(OCCLUSION_UNIFORM_BOX_MAX, box.max);
    program->use();
    glBindVertexArray(cube.array.id());
    glDrawArrays(GL_TRIANGLES, 0, test::UnitCube::kCorners);
  };
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glViewport(0, 0, size.x, size.y);
  glClearDepth(1.0);
  glDepthMask(GL_TRUE);
  glClear(GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDisable(GL_CULL_FACE);
  const Aabb wall{vec3(-3, -1.5f, -6.1f), vec3(3, 1.5f, -6)};  // covers the middle of the view
  draw_box(wall);

  // Boxes from 2 to 30 m away, across and beyond the view, 5 cm to 2 m, some flat.
  std::vector<Aabb> boxes;
  for (std::uint32_t k = 0; boxes.size() < 2000; ++k) {
    const float u = unit_float(hash32(5 * k)), v = unit_float(hash32(5 * k + 1));
    const float w = unit_float(hash32(5 * k + 2)), r = unit_float(hash32(5 * k + 3));
    const float distance = 2.0f + 28.0f * w;
    const vec3 centre((u - 0.5f) * 1.4f * distance, (v - 0.5f) * 0.8f * distance, -distance);
    const vec3 half = (0.05f + 1.95f * r * r) * vec3(1.0f, 0.2f + 0.8f * unit_float(hash32(5 * k + 4)), 0.6f);
    boxes.push_back({centre - half, centre + half});
  }
  auto pyramid = GlDepthPyramid::create(size);
  ASSERT_TRUE(pyramid.ok()) << pyramid.error().message;
  pyramid->build(depth.id());
  std::vector<std::uint8_t> visible;
  pyramid->test(boxes, vp, visible);
  ASSERT_EQ(visible.size(), boxes.size());

  // The GPU against the CPU reference over the read-back pyramid.
  std::vector<std::vector<float>> levels;
  for (int l = 0; l < pyramid->levels(); ++l)
    levels.push_back(read_level(pyramid->texture(), l, pyramid_level_size(size, l)));
  const auto farthest = [&](int level, ivec2 t) {
    return levels[std::size_t(level)][std::size_t(t.y) * pyramid_level_size(size, level).x + std::size_t(t.x)];
  };
  // The wall's face at 6 m on the screen, in pixels.
  const float tan_half = std::tan(0.5f * camera.fov_y);
  const vec2 wall_half_ndc(3.0f / (6.0f * tan_half * camera.aspect), 1.5f / (6.0f * tan_half));
  const vec2 wall_lo = (0.5f - 0.5f * wall_half_ndc) * vec2(size), wall_hi = (0.5f + 0.5f * wall_half_ndc) * vec2(size);
  int disagree = 0, culled = 0, behind_wall = 0, behind_wall_culled = 0;
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const bool cpu_hidden = occluded(box_footprint(vp, boxes[i]), size, pyramid->levels(), farthest);
    disagree += cpu_hidden != (visible[i] == 0);
    culled += visible[i] == 0;
    // Bound to be culled: the box wholly behind the wall's face (6 m), and its screen
    // rectangle, grown by twice its size each way (more than the texels it is tested
    // over can reach past it), inside the wall's.
    const Footprint f = box_footprint(vp, boxes[i]);
    const vec2 grow = 2.0f * (f.uv_max - f.uv_min) * vec2(size);  // pixels
    const vec2 lo = f.uv_min * vec2(size) - grow, hi = f.uv_max * vec2(size) + grow;
    const bool inside =
        -boxes[i].max.z > 6.0f && glm::all(glm::greaterThan(lo, wall_lo)) && glm::all(glm::lessThan(hi, wall_hi));
    behind_wall += inside;
    behind_wall_culled += inside && visible[i] == 0;
  }
  EXPECT_EQ(disagree, 0) << "the GPU's decisions against the CPU reference's";
  EXPECT_GT(behind_wall, 100);
  EXPECT_EQ(behind_wall_culled, behind_wall) << "boxes the wall hides with room to spare";

  // Every culled box is hidden: it passes no sample.
  glDepthMask(GL_FALSE);
  glDepthFunc(GL_LESS);
  GLuint query = 0;
  glGenQueries(1, &query);
  int shown = 0;
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    if (visible[i] != 0) continue;
    glBeginQuery(GL_ANY_SAMPLES_PASSED, query);
    draw_box(boxes[i]);
    glEndQuery(GL_ANY_SAMPLES_PASSED);
    GLuint passed = 0;
    glGetQueryObjectuiv(query, GL_QUERY_RESULT, &passed);
    shown += passed != 0;
  }
  glDeleteQueries(1, &query);
  glDepthMask(GL_TRUE);
  glDeleteFramebuffers(1, &fbo);
  std::printf("%d of %zu boxes culled, %d of %d well behind the wall\n", culled, boxes.size(), behind_wall_culled,
              behind_wall);
  EXPECT_EQ(shown, 0) << "culled boxes that show";
}

}  // namespace
