// pb_geometry_sample end to end, headless, on the closed Stanford bunny. No
// cracks in image space: the backfaces view shows no magenta at cameras that mix
// LODs, while switching buffers without the morph does crack (so the detector is
// not blind). The geometric no-pop and no-crack proofs are tested exactly on the
// CPU in tests/pb_geometry.
#include <ictinus/core/image.hpp>
#include <ictinus/core/image_io.hpp>
#include <ictinus/core/mesh_io.hpp>
#include <ictinus/pb_geometry/build.hpp>

#include "../common/sample_runner.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <set>

namespace fs = std::filesystem;
using namespace ictinus;

namespace {

const fs::path kBunny = fs::path(ICTINUS_DATA_DIR) / "meshes/bunny00.off";

// Small clusters: a small safe k, so near and far views mix several LODs.
const std::string kBuild = "--cluster-triangles 512 ";
// k = the smallest safe k, the samples' default before --pixel-error: the cameras
// below are placed for it (at 1000 pixels per LOD 0 edge, the screen's k is far below).
const std::string kSafeK = "--pixel-error 1000 ";

class PbGeometrySample : public sample_test::SampleTest {
 protected:
  void SetUp() override {
    if (!fs::exists(kBunny)) GTEST_SKIP() << kBunny << " missing: run scripts/setup.sh";
    SampleTest::SetUp();
  }
  sample_test::SampleRun sample(const std::string& args) const { return run(SAMPLE_EXE, args); }

  std::vector<Image8> frames(const fs::path& folder, int count) const {
    std::vector<Image8> images;
    for (int i = 0; i < count; ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%04d.png", i);
      auto image = load_image_8bit(folder / name);
      EXPECT_TRUE(image.ok()) << (folder / name);
      if (image.ok()) images.push_back(std::move(*image));
    }
    return images;
  }
};

// One camera per second; eyes near and far so LODs mix.
constexpr const char* kCrackCameras = R"({"normalized": true, "keyframes": [
  {"time": 0, "eye": [0.6, 0.5, 2.4], "target": [0, 0, 0]},
  {"time": 1, "eye": [-1.5, 0.3, -0.5], "target": [0, 0, 0]},
  {"time": 2, "eye": [0.1, 1.2, 0.9], "target": [0, 0, 0]},
  {"time": 3, "eye": [0.35, 0.2, 1.05], "target": [0, 0, 0]},
  {"time": 4, "eye": [-0.9, -0.2, 0.8], "target": [0, 0, 0]}]})";

TEST_F(PbGeometrySample, NoCracksAtMixedLodsButCracksWithoutGeomorph) {
  const fs::path path = write_path(kCrackCameras);
  std::size_t magenta_with = 0, magenta_without = 0;
  std::set<int> lods_seen;
  for (const bool geomorph : {true, false}) {
    const fs::path out = dir_ / (geomorph ? "with" : "without");
    const fs::path stats = dir_ / "stats.json";
    const auto r = sample("--size 384x384 --frames 5 --debug-view backfaces " + kBuild + kSafeK +
                          (geomorph ? "" : "--no-geomorph ") + "--camera-path " + path.string() + " --capture " +
                          out.string() + "/ --stats " + stats.string() + " " + kBunny.string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const Image8& image : frames(out, 5))
      (geomorph ? magenta_with : magenta_without) += sample_test::count_magenta(image);
    const auto doc = nlohmann::json::parse(sample_test::slurp(stats));
    for (const auto& frame : doc["frames"]) {
      const auto histogram = frame["lod_histogram"].get<std::vector<int>>();
      for (std::size_t lod = 0; lod < histogram.size(); ++lod)
        if (histogram[lod] > 0) lods_seen.insert(static_cast<int>(lod));
    }
  }
  EXPECT_GE(lods_seen.size(), 3u) << "the cameras should mix at least three LODs";
  EXPECT_EQ(magenta_with, 0u) << "back faces seen through cracks";
  EXPECT_GT(magenta_without, 0u) << "without the morph, neighbouring LODs should crack: is the detector blind?";
}

TEST_F(PbGeometrySample, ParentIndexDrawsTheSameImageAsTheCoarseBuffer) {
  const fs::path path = write_path(kCrackCameras);
  std::vector<Image8> images[2];
  for (const bool parent_index : {false, true}) {
    const fs::path out = dir_ / (parent_index ? "index" : "coarse");
    const auto r =
        sample("--size 192x192 --frames 5 --debug-view lod " + kBuild + (parent_index ? "--parent-index " : "") +
               "--camera-path " + path.string() + " --capture " + out.string() + "/ " + kBunny.string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    images[parent_index] = frames(out, 5);
  }
  ASSERT_EQ(images[0].size(), 5u);
  ASSERT_EQ(images[1].size(), 5u);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(images[0][i].pixels, images[1][i].pixels) << "frame " << i;
}

// The default k is max(min_k, screen_k): LOD 0's edges span --pixel-error pixels where
// LOD 0 ends, raised to the safe k; --lod-k overrides it. Recomputed here from the
// input mesh's area and triangle count (LOD 0 keeps every input triangle) and the
// default camera (45 degrees over the --size height), not through LodBands.
TEST_F(PbGeometrySample, DefaultKIsTheScreensBoundRaisedToTheSafeKAndLodKOverridesIt) {
  auto mesh = load_mesh(kBunny);
  ASSERT_TRUE(mesh) << mesh.error().message;
  auto pm = pb_geometry::build_progressive_mesh(*mesh, {.cluster_triangles = 512});
  ASSERT_TRUE(pm) << pm.error().message;
  double area = 0.0;
  for (std::size_t i = 0; i < mesh->indices.size(); i += 3) {
    const glm::dvec3 a = mesh->positions[mesh->indices[i]], b = mesh->positions[mesh->indices[i + 1]],
                     c = mesh->positions[mesh->indices[i + 2]];
    area += 0.5 * glm::length(glm::cross(b - a, c - a));
  }
  // Equilateral triangles of the same total area: area = T sqrt(3) e^2 / 4.
  const double edge = std::sqrt(4.0 * area / (std::sqrt(3.0) * double(mesh->triangle_count())));
  const double safe = 2.0 * double(pm->max_cluster_radius) * (1.0 + 1e-4) / (1.0 - 0.5);
  // An edge e at distance d spans e H / (2 d tan(fov / 2)) pixels.
  const auto screen = [&](int height, double pixels) {
    return edge * double(height) / (2.0 * std::tan(0.5 * glm::radians(45.0)) * pixels);
  };
  const auto lod_k = [&](const std::string& args) {
    const fs::path stats = dir_ / "stats.json";
    const auto r = sample("--frames 1 " + kBuild + "--stats " + stats.string() + " " + args + " " + kBunny.string());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("pb_geometry_sample: k "), std::string::npos) << "no line says the chosen k:\n" << r.err;
    return nlohmann::json::parse(sample_test::slurp(stats))["frames"][0]["lod_k"].get<double>();
  };
  // 384 pixels high: the screen's bound is above the safe k, and is the default.
  ASSERT_GT(screen(384, 2.0), 1.5 * safe);
  EXPECT_NEAR(lod_k("--size 384x384"), screen(384, 2.0), 1e-4 * screen(384, 2.0));
  EXPECT_NEAR(lod_k("--size 384x384 --pixel-error 4"), screen(384, 4.0), 1e-4 * screen(384, 4.0));
  // 64 pixels high: it falls below the safe k, which wins.
  ASSERT_LT(screen(64, 2.0), 0.75 * safe);
  EXPECT_NEAR(lod_k("--size 64x64"), safe, 1e-4 * safe);
  // --lod-k overrides both, above the safe k and below it (with a warning).
  EXPECT_NEAR(lod_k("--size 384x384 --lod-k 3.5"), 3.5, 1e-6);
  EXPECT_NEAR(lod_k("--size 384x384 --lod-k 0.25"), 0.25, 1e-6);
}

TEST_F(PbGeometrySample, BadInputFailsWithOneLineNamingIt) {
  sample_test::expect_one_line_error(sample("/no/such/mesh.off"), "/no/such/mesh.off");
  const fs::path junk = dir_ / "junk.ipb";
  std::ofstream(junk) << "not a package";
  sample_test::expect_one_line_error(sample(junk.string()), "junk.ipb");
  sample_test::expect_one_line_error(sample("--force-lod 99 " + kBunny.string()), "force-lod");
  for (const std::string option : {"--pixel-error 0", "--pixel-error nan", "--pixel-error -1"})
    sample_test::expect_one_line_error(sample(option + " " + kBunny.string()), "--pixel-error");
}

}  // namespace
