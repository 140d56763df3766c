// GlTwoPassCuller on a real headless context: boxes around a wall, and a camera that
// jumps meters a frame. Each frame's image equals the unculled one exactly, though the
// first pass alone (last frame's visible clusters) leaves holes: what was hidden and
// shows now comes in the second pass. And what the wall hides is not drawn.
#include <ictinus/occlusion/gl_two_pass.hpp>

#include <ictinus/core/camera.hpp>
#include <ictinus/core/hash.hpp>
#include <ictinus/core/image.hpp>
#include <ictinus/gl/capture.hpp>
#include <ictinus/gl/context.hpp>
#include <ictinus/gl/program.hpp>

#include <ictinus/occlusion/occlusion_interface.h>

#include <gtest/gtest.h>

#include "unit_cube.hpp"

#include <cmath>
#include <memory>
#include <optional>
#include <vector>

using namespace ictinus;
using namespace ictinus::occlusion;

namespace {

class TwoPassGl : public ::testing::Test {
 protected:
  void SetUp() override {
    auto created = gl::Context::create({}, {});
    ASSERT_TRUE(created.ok()) << created.error().message;
    context_ = std::move(*created);
    auto fb = gl::Framebuffer::create(192, 108);
    ASSERT_TRUE(fb.ok());
    target_.emplace(std::move(*fb));
    const gl::ShaderStage stages[] = {{GL_VERTEX_SHADER, "occlusion/probe.vert"},
                                      {GL_FRAGMENT_SHADER, "occlusion/probe.frag"}};
    auto program = gl::Program::load(stages);  // a flat-colour box
    ASSERT_TRUE(program.ok()) << program.error().message;
    program_ = std::move(*program);
    cube_ = test::UnitCube::create();

    // Box 0: a wall 12 m wide across z = -8; then 600 boxes of 0.2 to 1 m on either
    // side of it, from 2 to 30 m ahead.
    boxes_.push_back({vec3(-6, -1, -8.2f), vec3(6, 4, -8)});
    for (std::uint32_t k = 0; boxes_.size() < 601; ++k) {
      const float u = unit_float(hash32(4 * k)), v = unit_float(hash32(4 * k + 1));
      const float w = unit_float(hash32(4 * k + 2)), s = 0.2f + 0.8f * unit_float(hash32(4 * k + 3));
      const vec3 lo(-20.0f + 40.0f * u, -1.0f + 3.0f * v, -2.0f - 28.0f * w);
      boxes_.push_back({lo, lo + vec3(s)});
    }
  }

  static Camera camera_at(int frame) {
    // Jumps of 2 to 6 m a frame, across the wall and back, turning as it goes.
    Camera c;
    const float x = 14.0f * std::sin(0.9f * float(frame));
    c.eye = vec3(x, 1.5f, 4.0f + 2.0f * std::cos(1.3f * float(frame)));
    c.target = c.eye + vec3(0.3f * std::sin(0.7f * float(frame)) - 0.02f * x, 0.0f, -1.0f);
    c.fov_y = glm::radians(60.0f);
    c.aspect = 192.0f / 108.0f;
    c.z_near = 0.1f;
    c.z_far = 100.0f;
    return c;
  }

  void begin() {
    target_->bind();
    glClearColor(0, 0, 0, 1);
    glClearDepth(1.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDisable(GL_CULL_FACE);
  }
  void draw(const Camera& camera, std::uint32_t id) {
    program_.set(OCCLUSION_UNIFORM_VIEW_PROJECTION, camera.view_projection());
    program_.set(OCCLUSION_UNIFORM_BOX_MIN, boxes_[id].min);
    program_.set(OCCLUSION_UNIFORM_BOX_MAX, boxes_[id].max);
    program_.set(OCCLUSION_UNIFORM_COLOR, vec4(float(id & 255u) / 255.0f, float(id >> 8) / 255.0f, 0.5f, 1.0f));
    program_.use();
    glBindVertexArray(cube_.array.id());
    glDrawArrays(GL_TRIANGLES, 0, test::UnitCube::kCorners);
  }
  std::unique_ptr<gl::Context> context_;
  std::optional<gl::Framebuffer> target_;
  gl::Program program_;
  test::UnitCube cube_;
  std::vector<Aabb> boxes_;
};

TEST_F(TwoPassGl, EveryFrameEqualsTheUnculledOneWhileTheCameraJumps) {
  auto culler = GlTwoPassCuller::create({target_->width(), target_->height()}, boxes_.size());
  ASSERT_TRUE(culler.ok()) << culler.error().message;
  std::size_t holes_after_first_pass = 0, drawn = 0, in_frustum = 0, second_pass = 0;
  for (int frame = 0; frame < 24; ++frame) {
    const Camera camera = camera_at(frame);
    std::vector<std::uint32_t> candidates;  // the boxes in the frustum
    for (std::uint32_t id = 0; id < boxes_.size(); ++id)
      if (camera.frustum().classify(boxes_[id]) != Containment::kOutside) candidates.push_back(id);
    in_frustum += candidates.size();
    begin();
    for (std::uint32_t id : candidates) draw(camera, id);
    const Image8 reference = gl::read_pixels(*target_);

    begin();
    for (std::uint32_t id : culler->first_pass(candidates)) draw(camera, id);
    const std::size_t holes = pixels_off_by_more_than(gl::read_pixels(*target_), reference, 0);
    holes_after_first_pass += frame > 0 ? holes : 0;
    target_->bind();
    const auto bounds = [&](std::uint32_t id) { return boxes_[id]; };
    for (std::uint32_t id : culler->second_pass(target_->depth_texture(), camera.view_projection(), bounds))
      draw(camera, id);
    EXPECT_EQ(pixels_off_by_more_than(gl::read_pixels(*target_), reference, 0), 0u) << "frame " << frame;
    const TwoPassCounts& n = culler->counts();
    drawn += n.first + n.second;
    second_pass += frame > 0 ? n.second : 0;
  }
  std::printf("drew %zu of %zu boxes in the frustum, %zu in second passes; %zu pixels the first passes missed\n", drawn,
              in_frustum, second_pass, holes_after_first_pass);
  EXPECT_GT(holes_after_first_pass, 1000u) << "the walk uncovers what was hidden: the second pass draws it";
  EXPECT_GT(second_pass, 0u);
  EXPECT_LT(drawn, in_frustum * 3 / 4) << "the wall hides a quarter or more";
}

}  // namespace
