// The camera path file: what it accepts, what it refuses (with the element named),
// and how it is sampled.
#include <camera_path.hpp>

#include <gtest/gtest.h>

using namespace ictinus;
using ictinus::samples::CameraPath;

namespace {

constexpr const char* kTwoKeys = R"({"normalized": true, "keyframes": [
  {"time": 1, "eye": [0, 0, 2], "target": [0, 0, 0], "fov_y_deg": 40},
  {"time": 3, "eye": [2, 0, 0], "target": [0, 1, 0], "fov_y_deg": 60}]})";

TEST(CameraPath, SamplesEvenlyFromFirstToLastKeyframeInclusive) {
  auto path = CameraPath::parse(kTwoKeys, "p.json");
  ASSERT_TRUE(path.ok()) << path.error().message;
  EXPECT_FLOAT_EQ(path->frame_time(0, 5), 1.0f);
  EXPECT_FLOAT_EQ(path->frame_time(4, 5), 3.0f);
  EXPECT_FLOAT_EQ(path->frame_time(2, 5), 2.0f);
  EXPECT_FLOAT_EQ(path->frame_time(0, 1), 1.0f);
}

TEST(CameraPath, InterpolatesBetweenAndClampsOutside) {
  auto path = CameraPath::parse(kTwoKeys, "p.json");
  ASSERT_TRUE(path.ok());
  const auto mid = path->at(2.0f);
  EXPECT_FLOAT_EQ(mid.eye.x, 1.0f);
  EXPECT_FLOAT_EQ(mid.eye.z, 1.0f);
  EXPECT_FLOAT_EQ(mid.target.y, 0.5f);
  EXPECT_FLOAT_EQ(mid.fov_y_deg, 50.0f);
  EXPECT_EQ(path->at(-5.0f).eye, vec3(0, 0, 2));
  EXPECT_EQ(path->at(9.0f).eye, vec3(2, 0, 0));
}

TEST(CameraPath, NormalizedCoordinatesAreInUnitsOfTheSceneSphere) {
  auto path = CameraPath::parse(kTwoKeys, "p.json");
  ASSERT_TRUE(path.ok());
  const Sphere scene{{10, 20, 30}, 5};
  const Camera c = path->camera(1.0f, scene, 1.5f);
  EXPECT_EQ(c.eye, vec3(10, 20, 40));
  EXPECT_EQ(c.target, scene.center);
  EXPECT_FLOAT_EQ(c.fov_y, glm::radians(40.0f));
  // The depth range holds the whole scene.
  EXPECT_LT(c.z_near, glm::length(c.eye - scene.center) - scene.radius);
  EXPECT_GT(c.z_far, glm::length(c.eye - scene.center) + scene.radius);
}

TEST(CameraPath, AbsoluteCoordinatesAreUsedAsGiven) {
  auto path = CameraPath::parse(R"({"keyframes": [{"time": 0, "eye": [1, 2, 3], "target": [4, 5, 6]}]})", "p.json");
  ASSERT_TRUE(path.ok());
  const Camera c = path->camera(0.0f, Sphere{{100, 0, 0}, 2}, 1.0f);
  EXPECT_EQ(c.eye, vec3(1, 2, 3));
  EXPECT_EQ(c.target, vec3(4, 5, 6));
  EXPECT_FLOAT_EQ(c.fov_y, glm::radians(45.0f));  // the documented default
}

void expect_error(const char* json, const char* mentions) {
  auto path = CameraPath::parse(json, "p.json");
  ASSERT_FALSE(path.ok()) << json;
  EXPECT_NE(path.error().message.find("p.json"), std::string::npos) << path.error().message;
  EXPECT_NE(path.error().message.find(mentions), std::string::npos) << path.error().message;
}

TEST(CameraPath, MalformedFilesNameTheFileAndTheElement) {
  expect_error("{ nope", "not valid JSON");
  expect_error("[1, 2]", "keyframes");
  expect_error(R"({"keyframes": []})", "keyframes");
  expect_error(R"({"normalized": 1, "keyframes": [{"time": 0, "eye": [0,0,1], "target": [0,0,0]}]})", "normalized");
  expect_error(R"({"keyframes": [{"eye": [0,0,1], "target": [0,0,0]}]})", "keyframes[0].time");
  expect_error(R"({"keyframes": [{"time": 0, "eye": [0,0], "target": [0,0,0]}]})", "keyframes[0].eye");
  expect_error(R"({"keyframes": [{"time": 0, "eye": [0,0,1], "target": [0,"a",0]}]})", "keyframes[0].target");
  expect_error(R"({"keyframes": [{"time": 0, "eye": [0,0,1], "target": [0,0,0], "fov_y_deg": 180}]})", "fov_y_deg");
  expect_error(R"({"keyframes": [{"time": 0, "eye": [0,0,0], "target": [0,0,0]}]})", "same point");
  expect_error(R"({"keyframes": [{"time": 1, "eye": [0,0,1], "target": [0,0,0]},
                                 {"time": 1, "eye": [0,0,2], "target": [0,0,0]}]})",
               "keyframes[1].time");
  // The eye flies through the target between two keys: a frame with no view.
  expect_error(R"({"keyframes": [{"time": 0, "eye": [0,0,2], "target": [0,0,0]},
                                 {"time": 1, "eye": [0,0,-2], "target": [0,0,0]}]})",
               "keyframes[0] to [1]: the eye passes through the target");
  // Past it on a line beside it is fine.
  EXPECT_TRUE(CameraPath::parse(R"({"keyframes": [{"time": 0, "eye": [0.5,0,2], "target": [0,0,0]},
                                                  {"time": 1, "eye": [0.5,0,-2], "target": [0,0,0]}]})",
                                "p.json"));
}

TEST(CameraPath, AFolderIsNotAPathFile) {
  auto path = CameraPath::load(std::filesystem::temp_directory_path());
  ASSERT_FALSE(path.ok());
  EXPECT_NE(path.error().message.find("is a folder, not a camera path file"), std::string::npos)
      << path.error().message;
}

TEST(CameraPath, MissingFileIsAnErrorNamingIt) {
  auto path = CameraPath::load("/no/such/path.json");
  ASSERT_FALSE(path.ok());
  EXPECT_NE(path.error().message.find("/no/such/path.json"), std::string::npos);
}

}  // namespace
