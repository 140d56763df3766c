// The viewer sample end to end, headless: what it draws is checked against an
// independent CPU rasterization, the backfaces view against a closed and an open
// mesh, and the common options (camera path, capture, stats, bad input).
#include <ictinus/core/camera.hpp>
#include <ictinus/core/image.hpp>
#include <ictinus/core/image_io.hpp>
#include <ictinus/core/mesh.hpp>
#include <ictinus/core/mesh_io.hpp>

#include "../common/sample_runner.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using namespace ictinus;

namespace {

const fs::path kBunny = fs::path(ICTINUS_DATA_DIR) / "meshes/bunny00.off";
constexpr std::uint8_t kBackground[3] = {18, 20, 26};  // the viewer's clear colour 0.07, 0.08, 0.10

class ViewerTest : public sample_test::SampleTest {
 protected:
  void SetUp() override {
    if (!fs::exists(kBunny)) GTEST_SKIP() << kBunny << " missing: run scripts/setup.sh";
    SampleTest::SetUp();
  }
  sample_test::SampleRun viewer(const std::string& args) const { return run(SAMPLE_EXE, args); }
};

bool is_background(const Image8& image, int x, int y) {
  for (int c = 0; c < 3; ++c)
    if (std::abs(int(image.at(x, y, c)) - int(kBackground[c])) > 6) return false;
  return true;
}

// Pixel-centre coverage of the mesh's triangles seen by `camera`: an independent
// reference for what the GPU must cover (rows top to bottom, like captures).
std::vector<bool> cpu_coverage(const Mesh& mesh, const Camera& camera, int width, int height) {
  std::vector<bool> covered(std::size_t(width) * height, false);
  const mat4 vp = camera.view_projection();
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
    vec2 p[3];
    for (int c = 0; c < 3; ++c) {
      const vec4 clip = vp * vec4(mesh.positions[mesh.indices[3 * t + c]], 1.0f);
      p[c] = {(clip.x / clip.w + 1.0f) * 0.5f * width, (1.0f - clip.y / clip.w) * 0.5f * height};
    }
    const float area = (p[1].x - p[0].x) * (p[2].y - p[0].y) - (p[2].x - p[0].x) * (p[1].y - p[0].y);
    if (area == 0.0f) continue;
    const int x0 = std::max(0, int(std::floor(std::min({p[0].x, p[1].x, p[2].x}))));
    const int x1 = std::min(width - 1, int(std::ceil(std::max({p[0].x, p[1].x, p[2].x}))));
    const int y0 = std::max(0, int(std::floor(std::min({p[0].y, p[1].y, p[2].y}))));
    const int y1 = std::min(height - 1, int(std::ceil(std::max({p[0].y, p[1].y, p[2].y}))));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const vec2 q{x + 0.5f, y + 0.5f};
        float e[3];
        for (int i = 0; i < 3; ++i) {
          const vec2 a = p[i], b = p[(i + 1) % 3];
          e[i] = ((b.x - a.x) * (q.y - a.y) - (q.x - a.x) * (b.y - a.y)) * (area > 0 ? 1.0f : -1.0f);
        }
        if (e[0] >= 0 && e[1] >= 0 && e[2] >= 0) covered[std::size_t(y) * width + x] = true;
      }
  }
  return covered;
}

constexpr const char* kFrontPath =
    R"({"normalized": true, "keyframes": [{"time": 0, "eye": [0.6, 0.5, 2.4], "target": [0, 0, 0], "fov_y_deg": 40}]})";

TEST_F(ViewerTest, BunnyCoversTheSamePixelsAsACpuRasterization) {
  const fs::path png = dir_ / "bunny.png";
  const sample_test::SampleRun run = viewer("--size 320x240 --camera-path " + write_path(kFrontPath).string() +
                                            " --capture " + png.string() + " " + kBunny.string());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(run.err, "") << "a clean run logs no GL error or warning";
  auto image = load_image_8bit(png);
  ASSERT_TRUE(image.ok()) << image.error().message;
  ASSERT_EQ(image->width, 320);
  ASSERT_EQ(image->height, 240);

  auto mesh = load_mesh(kBunny);
  ASSERT_TRUE(mesh.ok());
  const Sphere bounds = Sphere::around(mesh->bounds());
  Camera camera;
  camera.eye = bounds.center + vec3(0.6f, 0.5f, 2.4f) * bounds.radius;
  camera.target = bounds.center;
  camera.fov_y = glm::radians(40.0f);
  camera.aspect = 320.0f / 240.0f;
  camera.fit_depth_range(bounds);
  const std::vector<bool> expected = cpu_coverage(*mesh, camera, 320, 240);

  std::size_t both = 0, either = 0, expected_count = 0;
  for (int y = 0; y < 240; ++y)
    for (int x = 0; x < 320; ++x) {
      const bool want = expected[std::size_t(y) * 320 + x];
      const bool got = !is_background(*image, x, y);
      both += want && got;
      either += want || got;
      expected_count += want;
    }
  EXPECT_GT(expected_count, 320u * 240u / 10) << "the reference should see a sizeable bunny";
  EXPECT_GT(double(both) / double(either), 0.97) << "rendered and reference coverage disagree";
}

TEST_F(ViewerTest, BackfacesViewOfClosedMeshHasNoMagentaButAnOpenOneHas) {
  for (const char* eye : {"[0.6, 0.5, 2.4]", "[-2.5, 0.3, -0.5]", "[0.1, 2.6, 0.2]"}) {
    const std::string path =
        std::string(R"({"normalized": true, "keyframes": [{"time": 0, "eye": )") + eye + R"(, "target": [0, 0, 0]}]})";
    const fs::path png = dir_ / "closed.png";
    const sample_test::SampleRun run =
        viewer("--size 256x256 --debug-view backfaces --camera-path " + write_path(path).string() + " --capture " +
               png.string() + " " + kBunny.string());
    ASSERT_EQ(run.exit_code, 0) << run.err;
    EXPECT_EQ(run.err, "");
    auto image = load_image_8bit(png);
    ASSERT_TRUE(image.ok());
    EXPECT_EQ(sample_test::count_magenta(*image), 0u) << "eye " << eye;
  }
  // Negative control: a box without its +z face, seen from +z, shows its inside.
  const fs::path box = dir_ / "open_box.obj";
  std::ofstream(box) << "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
                        "f 1 4 3 2\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
  const fs::path png = dir_ / "open.png";
  const sample_test::SampleRun run = viewer(
      "--size 128x128 --debug-view backfaces --camera-path " +
      write_path(R"({"normalized": true, "keyframes": [{"time": 0, "eye": [0.2, 0.3, 2.5], "target": [0, 0, 0]}]})")
          .string() +
      " --capture " + png.string() + " " + box.string());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  auto image = load_image_8bit(png);
  ASSERT_TRUE(image.ok());
  EXPECT_GT(sample_test::count_magenta(*image), 500u);
}

TEST_F(ViewerTest, CameraPathRendersTheRequestedFramesWithStats) {
  const fs::path frames = dir_ / "frames";
  const fs::path stats = dir_ / "stats.json";
  const fs::path path = write_path(R"({"normalized": true, "keyframes": [
      {"time": 0, "eye": [0, 0.3, 2.5], "target": [0, 0, 0]},
      {"time": 2, "eye": [2.5, 0.3, 0], "target": [0, 0, 0], "fov_y_deg": 30}]})");
  const sample_test::SampleRun run = viewer("--size 96x64 --frames 5 --camera-path " + path.string() + " --capture " +
                                            frames.string() + "/ --stats " + stats.string() + " " + kBunny.string());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  std::size_t files = 0;
  for (const auto& entry : fs::directory_iterator(frames)) files += entry.path().extension() == ".png";
  EXPECT_EQ(files, 5u);
  EXPECT_TRUE(fs::exists(frames / "frame_0000.png"));
  EXPECT_TRUE(fs::exists(frames / "frame_0004.png"));

  const nlohmann::json doc = nlohmann::json::parse(sample_test::slurp(stats));
  ASSERT_EQ(doc["frames"].size(), 5u);
  for (const auto& f : doc["frames"]) {
    EXPECT_EQ(f["triangles"].get<int>(), 75408);
    EXPECT_EQ(f["draw_calls"].get<int>(), 1);
    EXPECT_GT(f["cpu_ms"].get<double>(), 0.0);
    ASSERT_TRUE(f["gpu_ms"].is_number());
    EXPECT_LT(f["gpu_ms"].get<double>(), 1000.0);
  }
  EXPECT_EQ(doc["summary"]["frames"].get<int>(), 5);
  // The path moves the camera: first and last frames differ.
  auto first = load_image_8bit(frames / "frame_0000.png");
  auto last = load_image_8bit(frames / "frame_0004.png");
  ASSERT_TRUE(first.ok() && last.ok());
  EXPECT_NE(first->pixels, last->pixels);
}

TEST_F(ViewerTest, VideoCaptureSaysWhereItWrote) {
  const fs::path video = dir_ / "turntable.mp4";
  const sample_test::SampleRun run =
      viewer("--size 64x48 --frames 6 --capture " + video.string() + " " + kBunny.string());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_GT(fs::file_size(video), 0u);
  EXPECT_NE(run.out.find(video.string()), std::string::npos) << run.out;
}

TEST_F(ViewerTest, BadInputFailsWithOneLineNamingIt) {
  sample_test::expect_one_line_error(viewer("/no/such/mesh.ply"), "/no/such/mesh.ply");
  const fs::path bad_path = write_path(R"({"keyframes": [{"time": 0, "eye": [0, 0], "target": [0, 0, 0]}]})");
  sample_test::expect_one_line_error(viewer("--camera-path " + bad_path.string() + " " + kBunny.string()),
                                     "keyframes[0].eye");
  sample_test::expect_one_line_error(
      viewer("--camera-path " + write_path("{ not json").string() + " " + kBunny.string()), "path.json");
  sample_test::expect_one_line_error(viewer("--size 12by5 " + kBunny.string()), "--size");
  sample_test::expect_one_line_error(viewer("--debug-view sideways " + kBunny.string()), "sideways");
  sample_test::expect_one_line_error(viewer("--capture out.gif " + kBunny.string()), "out.gif");
  // The right reason, not a nearby one.
  sample_test::expect_one_line_error(viewer("--size 100000x100000 " + kBunny.string()),
                                     "--size 100000x100000: is larger than 16384 pixels a side");
  sample_test::expect_one_line_error(viewer("--camera-path " + dir_.string() + " " + kBunny.string()),
                                     "is a folder, not a camera path file");
  const sample_test::SampleRun negative = viewer("--frames -1 " + kBunny.string());
  sample_test::expect_one_line_error(negative, "--frames");
  EXPECT_EQ(negative.err.find("e+308"), std::string::npos) << negative.err;
  EXPECT_EQ(negative.err.find("1797693"), std::string::npos) << negative.err;
  for (const char* up : {"--up w", "--units furlong", "--units -1"})
    sample_test::expect_one_line_error(viewer(std::string(up) + " " + kBunny.string()), std::string(up).substr(0, 4));
}

// --up z: a Z-up mesh is turned into the SDK's +Y up and framed as the same mesh
// Y-up is: the two captures are the same image.
TEST_F(ViewerTest, AZUpMeshWithUpZLooksLikeTheYUpOne) {
  auto bunny = load_mesh(kBunny);
  ASSERT_TRUE(bunny.ok());
  Mesh z_up = *bunny;
  for (vec3& p : z_up.positions) p = vec3(p.x, -p.z, p.y);
  for (vec3& n : z_up.normals) n = vec3(n.x, -n.z, n.y);
  const fs::path z_path = dir_ / "z_up.ply";
  ASSERT_TRUE(save_mesh(z_path, z_up).ok());
  const fs::path y_png = dir_ / "y.png", z_png = dir_ / "z.png", z_wrong = dir_ / "z_wrong.png";
  ASSERT_EQ(viewer("--size 96x64 --capture " + y_png.string() + " " + kBunny.string()).exit_code, 0);
  ASSERT_EQ(viewer("--size 96x64 --up z --capture " + z_png.string() + " " + z_path.string()).exit_code, 0);
  ASSERT_EQ(viewer("--size 96x64 --capture " + z_wrong.string() + " " + z_path.string()).exit_code, 0);
  auto y = load_image_8bit(y_png), z = load_image_8bit(z_png), wrong = load_image_8bit(z_wrong);
  ASSERT_TRUE(y.ok() && z.ok() && wrong.ok());
  std::size_t differ = 0, differ_wrong = 0;
  for (std::size_t i = 0; i < y->pixels.size(); ++i) {
    differ += std::abs(int(y->pixels[i]) - int(z->pixels[i])) > 2;
    differ_wrong += std::abs(int(y->pixels[i]) - int(wrong->pixels[i])) > 2;
  }
  EXPECT_LT(differ, y->pixels.size() / 1000) << "the turned mesh frames like the upright one";
  EXPECT_GT(differ_wrong, y->pixels.size() / 20) << "without --up z it is seen another way";
}

}  // namespace
