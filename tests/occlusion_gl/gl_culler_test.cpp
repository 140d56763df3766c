// GlCuller on a real headless context: a wall, a box that the camera moves
// behind it, and what the culler draws frame by frame.
#include <ictinus/occlusion/gl_culler.hpp>

#include <ictinus/gl/capture.hpp>
#include <ictinus/gl/context.hpp>
#include <ictinus/gl/program.hpp>

#include <ictinus/occlusion/occlusion_interface.h>

#include <gtest/gtest.h>

#include "unit_cube.hpp"

#include <array>
#include <chrono>
#include <vector>

using namespace ictinus;
using namespace ictinus::occlusion;

namespace {

constexpr std::uint32_t kWall = 7, kHidden = 42;  // cluster ids (not indices, on purpose)

class GlCullerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto created = gl::Context::create({}, {});
    ASSERT_TRUE(created.ok()) << created.error().message;
    context_ = std::move(*created);
    auto fb = gl::Framebuffer::create(128, 128);
    ASSERT_TRUE(fb.ok());
    target_.emplace(std::move(*fb));
    // The probe shader with colour on is a flat-colour box: the clusters' own geometry.
    const gl::ShaderStage stages[] = {{GL_VERTEX_SHADER, "occlusion/probe.vert"},
                                      {GL_FRAGMENT_SHADER, "occlusion/probe.frag"}};
    auto program = gl::Program::load(stages);
    ASSERT_TRUE(program.ok()) << program.error().message;
    program_ = std::move(*program);
    cube_ = test::UnitCube::create();

    // The wall reaches into the view from beside it too: otherwise it would itself be
    // culled there and come back a frame late when the camera moves behind it.
    clusters_ = {{kWall, {vec3(-12, -5, -3), vec3(5.5f, 5, -2.9f)}},
                 {kHidden, {vec3(-0.5f, -0.5f, -10.5f), vec3(0.5f, 0.5f, -9.5f)}}};
    auto culler = GlCuller::create(clusters_);
    ASSERT_TRUE(culler.ok()) << culler.error().message;
    culler_.emplace(std::move(*culler));
  }

  static Camera camera_at(float x) {
    Camera c;
    c.eye = vec3(x, 0, 0);
    c.target = vec3(x, 0, -1);
    c.fov_y = glm::radians(90.0f);
    c.aspect = 1.0f;
    c.z_near = 0.1f;
    c.z_far = 50.0f;
    return c;
  }

  // One frame; returns which cluster ids the callback drew.
  std::vector<std::uint32_t> frame(const Camera& camera, FrameReport* report = nullptr) {
    target_->bind();
    glClearColor(0, 0, 0, 1);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    std::vector<std::uint32_t> drawn;
    const FrameReport r = culler_->render(camera, [&](std::uint32_t id) {
      const Aabb& box = id == kWall ? clusters_[0].box : clusters_[1].box;
      program_.set(OCCLUSION_UNIFORM_VIEW_PROJECTION, camera.view_projection());
      program_.set(OCCLUSION_UNIFORM_BOX_MIN, box.min);
      program_.set(OCCLUSION_UNIFORM_BOX_MAX, box.max);
      program_.set(OCCLUSION_UNIFORM_COLOR, id == kWall ? vec4(0, 0, 1, 1) : vec4(1, 0, 0, 1));
      program_.use();
      glBindVertexArray(cube_.array.id());
      glDrawArrays(GL_TRIANGLES, 0, test::UnitCube::kCorners);
      drawn.push_back(id);
    });
    EXPECT_EQ(r.query_waits, 0u);
    EXPECT_EQ(r.clusters_drawn, drawn.size());
    if (report) *report = r;
    return drawn;
  }
  static bool has(const std::vector<std::uint32_t>& ids, std::uint32_t id) {
    return std::find(ids.begin(), ids.end(), id) != ids.end();
  }
  std::size_t red_pixels() const {
    const Image8 image = gl::read_pixels(*target_);
    std::size_t n = 0;
    for (int y = 0; y < image.height; ++y)
      for (int x = 0; x < image.width; ++x) n += image.at(x, y, 0) == 255 && image.at(x, y, 2) == 0;
    return n;
  }

  std::unique_ptr<gl::Context> context_;
  std::optional<gl::Framebuffer> target_;
  gl::Program program_;
  test::UnitCube cube_;
  std::vector<ClusterInput> clusters_;
  std::optional<GlCuller> culler_;
};

// The guarantee, when each frame's results are available by the next frame (a
// glFinish here, as a capture's read-back does): a cluster hidden from frame k on
// is drawn in full at k (its state came from k-1's query) and from k+1 on only
// its probe is drawn; when it comes back into view at frame j, the probe of j
// brings it back at j + 1.
TEST_F(GlCullerTest, HiddenClusterStopsBeingDrawnTheFrameAfterItIsHidden) {
  const Camera beside = camera_at(8.0f), behind = camera_at(0.0f);
  for (int f = 0; f < 3; ++f) {
    EXPECT_TRUE(has(frame(beside), kHidden)) << "visible beside the wall, frame " << f;
    EXPECT_GT(red_pixels(), 0u);
    glFinish();
  }
  FrameReport report;
  EXPECT_TRUE(has(frame(behind, &report), kHidden)) << "frame k: still drawn (its state came from k-1)";
  EXPECT_EQ(red_pixels(), 0u) << "and hidden by the wall";
  glFinish();
  for (int f = 1; f <= 3; ++f) {
    const auto drawn = frame(behind, &report);
    EXPECT_FALSE(has(drawn, kHidden)) << "frame k+" << f;
    EXPECT_TRUE(has(drawn, kWall));
    EXPECT_EQ(report.probes_drawn, 1u) << "frame k+" << f;
    EXPECT_EQ(report.results_late, 0u);
    glFinish();
  }
  // Back beside the wall: frame j draws only the probe (the object is missing for one frame) ...
  EXPECT_FALSE(has(frame(beside), kHidden));
  EXPECT_EQ(red_pixels(), 0u);
  glFinish();
  // ... and j + 1 draws it again.
  EXPECT_TRUE(has(frame(beside), kHidden));
  EXPECT_GT(red_pixels(), 0u);
}

// With probes grown by the motion, a jump further than the last probes grew (a cut)
// drops every result: the hidden cluster is drawn in the frame it comes into view,
// not one frame late; standing still, it stays culled.
TEST_F(GlCullerTest, AJumpBeyondTheProbeMarginDrawsTheUncoveredClusterAtOnce) {
  culler_->set_options({.probe_margin = 0.05f, .motion_margin = 1.0f});
  FrameReport report;
  for (int f = 0; f < 4; ++f) {
    frame(camera_at(0.0f), &report);
    glFinish();
  }
  EXPECT_FALSE(has(frame(camera_at(0.0f), &report), kHidden)) << "hidden behind the wall";
  EXPECT_FALSE(report.results_dropped);
  glFinish();
  EXPECT_TRUE(has(frame(camera_at(8.0f), &report), kHidden)) << "8 m beside the wall: drawn at once";
  EXPECT_TRUE(report.results_dropped);
  EXPECT_GT(red_pixels(), 0u);
}

// A cut (a move beyond cut_distance) drops the results even where the last probes
// grew by more: here a steady 8 m a frame, behind the wall, then 8 m out beside it.
TEST_F(GlCullerTest, ACutDropsTheResultsWhateverTheProbesGrew) {
  culler_->set_options({.motion_margin = 1.0f, .cut_distance = 1.0f});
  FrameReport report;
  for (int f = 0; f < 4; ++f) {  // to and fro behind the wall, 8 m a frame: every frame a cut
    frame(camera_at(f % 2 ? -8.0f : 0.0f), &report);
    EXPECT_EQ(report.results_dropped, f > 0) << "frame " << f;
    glFinish();
  }
  EXPECT_TRUE(has(frame(camera_at(8.0f), &report), kHidden));
  EXPECT_TRUE(report.results_dropped);
}

// A cut's frame draws every cluster in the frustum and issues no query (its probes
// would be grown by the cut); the first frame after it queries again, and the one
// after that culls.
TEST_F(GlCullerTest, ACutIssuesNoQueriesAndCullingResumesTwoFramesLater) {
  culler_->set_options({.motion_margin = 1.0f, .cut_distance = 1.0f});
  FrameReport report;
  frame(camera_at(8.0f), &report);
  glFinish();
  for (int f = 0; f < 3; ++f) {  // 8 m a frame: every frame a cut
    const auto drawn = frame(camera_at(f % 2 ? 8.0f : 0.0f), &report);
    EXPECT_TRUE(report.results_dropped) << "frame " << f;
    EXPECT_EQ(report.queries_issued, 0u) << "frame " << f;
    EXPECT_EQ(report.probes_drawn, 0u) << "frame " << f;
    EXPECT_TRUE(has(drawn, kHidden) && has(drawn, kWall)) << "frame " << f;
    glFinish();
  }
  // Now behind the wall (the last cut) and standing still: queries again, then culled.
  EXPECT_TRUE(has(frame(camera_at(0.0f), &report), kHidden)) << "no results yet";
  EXPECT_FALSE(report.results_dropped);
  EXPECT_GT(report.queries_issued, 0u);
  glFinish();
  EXPECT_FALSE(has(frame(camera_at(0.0f), &report), kHidden)) << "culled from the previous frame's query";
}

// Without any synchronisation results arrive when they arrive. Whatever the
// latency, a cluster is drawn in a frame exactly when the last result read (by
// that frame's start) said visible, it is never drawn from a frame whose read said
// hidden, and the CPU never waits.
TEST_F(GlCullerTest, WithoutSyncAClusterIsDrawnExactlyWhileItsLastReadResultSaysVisible) {
  frame(camera_at(8.0f));
  bool stopped = false;
  // Frames as fast as the CPU submits them, for up to 10 s of wall time: under load
  // llvmpipe may take many frames to deliver.
  const auto start = std::chrono::steady_clock::now();
  for (int f = 0; !stopped && std::chrono::steady_clock::now() - start < std::chrono::seconds(10); ++f) {
    FrameReport report;
    const auto drawn = frame(camera_at(0.0f), &report);
    const bool visible = culler_->visibility().state(1) == ClusterState::kVisible;
    EXPECT_EQ(has(drawn, kHidden), visible) << "frame " << f;
    stopped = !visible;
  }
  EXPECT_TRUE(stopped) << "the hidden cluster's result never arrived";
}

TEST_F(GlCullerTest, EyeInsideAnOccludedBoxStillDrawsIt) {
  // Hide the box, then put the eye inside it: the probe would be clipped away.
  frame(camera_at(0.0f));
  glFinish();
  frame(camera_at(0.0f));
  glFinish();
  ASSERT_EQ(culler_->visibility().state(1), ClusterState::kOccluded);
  Camera inside = camera_at(0.0f);
  inside.eye = vec3(0, 0, -10);
  inside.target = vec3(0, 0, -11);
  EXPECT_TRUE(has(frame(inside), kHidden));
}

TEST_F(GlCullerTest, EmptyBoxIsAnErrorNamingTheCluster) {
  const ClusterInput bad[] = {{3, Aabb{}}};
  auto culler = GlCuller::create(bad);
  ASSERT_FALSE(culler.ok());
  EXPECT_EQ(culler.error().message, "cluster 3: empty box");
}

}  // namespace
