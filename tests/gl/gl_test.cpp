// The gl module on a real headless context: context, programs and their error
// mapping, framebuffer read-back orientation, timers that never stall and the
// pass timer that does, GL errors counted, video.
#include <ictinus/gl/capture.hpp>
#include <ictinus/gl/context.hpp>
#include <ictinus/gl/program.hpp>
#include <ictinus/gl/timer.hpp>

#include <gtest/gtest.h>
#include <opencv2/videoio.hpp>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using namespace ictinus;

namespace {

class GlTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto created = gl::Context::create({}, reporter_);
    ASSERT_TRUE(created.ok()) << created.error().message;
    context_ = std::move(*created);
    dir_ = fs::temp_directory_path() /
           ("ictinus_gl_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  void write(const std::string& name, const std::string& text) { std::ofstream(dir_ / name) << text; }

  std::vector<std::string> errors_;
  Reporter reporter_{[this](LogLevel level, std::string_view m) {
                       if (level == LogLevel::kError) errors_.emplace_back(m);
                     },
                     {}};
  std::unique_ptr<gl::Context> context_;
  fs::path dir_;
};

TEST_F(GlTest, HeadlessContextIsCoreProfile45) {
  EXPECT_TRUE(context_->headless());
  EXPECT_GE(epoxy_gl_version(), 45);
  GLint mask = 0;
  glGetIntegerv(GL_CONTEXT_PROFILE_MASK, &mask);
  EXPECT_TRUE(mask & GL_CONTEXT_CORE_PROFILE_BIT);
  EXPECT_NE(context_->platform().find("egl"), std::string::npos);
}

TEST_F(GlTest, DriverCompileErrorNamesIncludedFileAndLine) {
  write("shade.frag",
        "#version 450 core\n#include \"helper.glsl\"\nlayout(location = 0) out vec4 c;\nvoid main() { c = vec4(f()); "
        "}\n");
  write("helper.glsl", "// helper\nfloat f() {\n  return undefined_name;\n}\n");
  const gl::ShaderStage stages[] = {{GL_FRAGMENT_SHADER, "shade.frag"}};
  const fs::path dirs[] = {dir_};
  auto program = gl::Program::load(stages, {}, dirs);
  ASSERT_FALSE(program.ok());
  EXPECT_NE(program.error().message.find("helper.glsl:3"), std::string::npos) << program.error().message;
}

TEST_F(GlTest, DefinesAreVisibleAndProgramLinks) {
  write("d.comp", "#version 450 core\nlayout(local_size_x = WIDTH) in;\nvoid main() {}\n");
  const gl::ShaderStage stages[] = {{GL_COMPUTE_SHADER, "d.comp"}};
  const fs::path dirs[] = {dir_};
  const std::pair<std::string, std::string> defines[] = {{"WIDTH", "8"}};
  auto program = gl::Program::load(stages, defines, dirs);
  ASSERT_TRUE(program.ok()) << program.error().message;
  GLint size[3] = {};
  glGetProgramiv(program->id(), GL_COMPUTE_WORK_GROUP_SIZE, size);
  EXPECT_EQ(size[0], 8);
}

// A renderer sets its own uniform list on an application's shaders; where one of
// those locations is free in the application's shader, the linker may put a sampler
// there. set() must not rebind that sampler to another unit.
TEST_F(GlTest, SetNeverRebindsASampler) {
  write("s.frag",
        "#version 450 core\nlayout(location = 0) uniform float u_scale;\nlayout(binding = 3) uniform sampler2D "
        "u_a;\nlayout(binding = 4) uniform sampler2D u_b;\nlayout(location = 0) out vec4 c;\nvoid main() { c = "
        "u_scale * (texture(u_a, vec2(0.5)) + texture(u_b, vec2(0.5))); }\n");
  const gl::ShaderStage stages[] = {{GL_FRAGMENT_SHADER, "s.frag"}};
  const fs::path dirs[] = {dir_};
  auto program = gl::Program::load(stages, {}, dirs);
  ASSERT_TRUE(program.ok()) << program.error().message;
  const GLint locations[] = {glGetUniformLocation(program->id(), "u_a"), glGetUniformLocation(program->id(), "u_b")};
  for (const GLint l : locations) {
    ASSERT_GE(l, 0);
    EXPECT_FALSE(program->active(l));
    program->set(l, 7);  // what a renderer setting "its" uniform at this location does
  }
  GLint units[2] = {-1, -1};
  glGetUniformiv(program->id(), locations[0], &units[0]);
  glGetUniformiv(program->id(), locations[1], &units[1]);
  EXPECT_EQ(units[0], 3);
  EXPECT_EQ(units[1], 4);
  EXPECT_TRUE(program->active(0)) << "a plain uniform stays settable";
}

TEST_F(GlTest, IncludeCycleAndMissingIncludeAreErrorsWithLocation) {
  write("a.glsl", "#include \"b.glsl\"\n");
  write("b.glsl", "\n#include \"a.glsl\"\n");
  write("cycle.frag", "#version 450\n#include \"a.glsl\"\nvoid main() {}\n");
  write("missing.frag", "#version 450\n\n#include \"nowhere.glsl\"\nvoid main() {}\n");
  const fs::path dirs[] = {dir_};
  auto cycle = gl::expand_shader(dir_ / "cycle.frag", dirs);
  ASSERT_FALSE(cycle.ok());
  EXPECT_NE(cycle.error().message.find("b.glsl:2"), std::string::npos) << cycle.error().message;
  auto missing = gl::expand_shader(dir_ / "missing.frag", dirs);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("missing.frag:3"), std::string::npos) << missing.error().message;
}

TEST_F(GlTest, ReadPixelsReturnsTopRowFirst) {
  auto fb = gl::Framebuffer::create(8, 6);
  ASSERT_TRUE(fb.ok()) << fb.error().message;
  fb->bind();
  glClearColor(0, 0, 1, 1);
  glClear(GL_COLOR_BUFFER_BIT);
  glEnable(GL_SCISSOR_TEST);
  glScissor(0, 3, 8, 3);  // GL's y is up: this is the top half
  glClearColor(1, 0, 0, 1);
  glClear(GL_COLOR_BUFFER_BIT);
  glDisable(GL_SCISSOR_TEST);
  const Image8 image = gl::read_pixels(*fb);
  ASSERT_EQ(image.width, 8);
  ASSERT_EQ(image.height, 6);
  EXPECT_EQ(image.at(0, 0, 0), 255);  // top-left is red
  EXPECT_EQ(image.at(0, 0, 2), 0);
  EXPECT_EQ(image.at(7, 5, 0), 0);  // bottom-right is blue
  EXPECT_EQ(image.at(7, 5, 2), 255);
  EXPECT_TRUE(errors_.empty());
}

TEST_F(GlTest, GpuTimerReportsEachMeasuredFrameOnceAndInOrder) {
  auto fb = gl::Framebuffer::create(64, 64);
  ASSERT_TRUE(fb.ok());
  gl::GpuTimer timer;
  std::vector<gl::GpuTimer::Sample> samples;
  for (int frame = 0; frame < 20; ++frame) {
    timer.begin(frame);
    fb->bind();
    glClear(GL_COLOR_BUFFER_BIT);
    timer.end();
    timer.collect(samples);
  }
  timer.finish(samples);
  ASSERT_FALSE(samples.empty());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    EXPECT_GE(samples[i].milliseconds, 0.0);
    EXPECT_LT(samples[i].milliseconds, 1000.0) << "frame " << samples[i].frame << ": not a frame's GPU time";
    if (i > 0) {
      EXPECT_GT(samples[i].frame, samples[i - 1].frame);
    }
  }
  EXPECT_LE(samples.size(), 20u);
  // finish() drained everything in flight: the ring is free again, so the next
  // frame is measured and is the only new sample.
  samples.clear();
  timer.begin(100);
  glClear(GL_COLOR_BUFFER_BIT);
  timer.end();
  timer.finish(samples);
  ASSERT_EQ(samples.size(), 1u);
  EXPECT_EQ(samples[0].frame, 100);
}

TEST_F(GlTest, ErrorsAreCountedAndEachKindIsSaidOnce) {
  ASSERT_EQ(context_->errors(), 0u);
  for (int i = 0; i < 3; ++i) glBindBuffer(GL_TEXTURE_2D, 0);  // not a buffer target: GL_INVALID_ENUM
  while (glGetError() != GL_NO_ERROR) {
  }
  EXPECT_EQ(context_->errors(), 3u);
  ASSERT_EQ(errors_.size(), 1u) << "a message per call would flood the log";
  EXPECT_NE(errors_[0].find("GL: "), std::string::npos) << errors_[0];
}

TEST_F(GlTest, PassTimerGivesEachPassItsOwnTimeInOrder) {
  auto fb = gl::Framebuffer::create(2048, 2048);
  ASSERT_TRUE(fb.ok());
  fb->bind();
  gl::PassTimer timer;
  for (int frame = 0; frame < 2; ++frame) {  // the second frame reuses the queries
    timer.begin();
    timer.mark("empty");
    for (int i = 0; i < 40; ++i) {
      glClearColor(float(i % 2), 0.0f, 0.0f, 1.0f);
      glClear(GL_COLOR_BUFFER_BIT);
    }
    timer.mark("clears");
    const auto passes = timer.end();
    ASSERT_EQ(passes.size(), 2u);
    EXPECT_EQ(passes[0].first, "empty");
    EXPECT_EQ(passes[1].first, "clears");
    EXPECT_GE(passes[0].second, 0.0);
    EXPECT_GT(passes[1].second, passes[0].second) << "40 clears of 2048^2 took no longer than nothing";
  }
}

TEST_F(GlTest, VideoWriterWritesEveryFrame) {
  const fs::path video = dir_ / "clip.mp4";
  {
    auto writer = gl::VideoWriter::open(video, 64, 48);
    ASSERT_TRUE(writer.ok()) << writer.error().message;
    for (int i = 0; i < 7; ++i) {
      Image8 frame(64, 48, 4, static_cast<std::uint8_t>(30 * i));
      ASSERT_TRUE((*writer)->write(frame).ok());
    }
    EXPECT_FALSE((*writer)->write(Image8(32, 32, 4)).ok());  // wrong size is refused
    EXPECT_FALSE(fs::exists(video)) << "the video appears only when finished";
    ASSERT_TRUE((*writer)->finish().ok());
  }
  cv::VideoCapture reader(video.string());
  ASSERT_TRUE(reader.isOpened());
  int frames = 0;
  for (cv::Mat m; reader.read(m);) ++frames;
  EXPECT_EQ(frames, 7);
  for (const auto& entry : fs::directory_iterator(dir_))
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << "left behind: " << entry.path();
}

TEST_F(GlTest, AVideoNeverFinishedLeavesThePreviousOne) {
  const fs::path video = dir_ / "clip.mp4";
  std::ofstream(video) << "the previous video";
  {
    auto writer = gl::VideoWriter::open(video, 64, 48);
    ASSERT_TRUE(writer.ok()) << writer.error().message;
    ASSERT_TRUE((*writer)->write(Image8(64, 48, 4, 9)).ok());
  }  // an error path: destroyed unfinished
  std::ifstream in(video);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "the previous video");
  for (const auto& entry : fs::directory_iterator(dir_))
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << "left behind: " << entry.path();
}

}  // namespace
