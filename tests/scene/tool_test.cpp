// ictinus-scene: the files it writes (a mesh core reads back, scene.json with the
// part list and a camera path that keeps clear of the temple) and its one-line errors.
#include <ictinus/core/mesh.hpp>
#include <ictinus/core/mesh_io.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

namespace {

using namespace ictinus;
using nlohmann::json;

struct ToolRun {
  int status = -1;
  std::string output;  // stdout and stderr
};

ToolRun run(const std::string& args) {
  ToolRun r;
  const std::string command = std::string(TOOL_EXE) + " " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buffer{};
  while (std::fgets(buffer.data(), int(buffer.size()), pipe)) r.output += buffer.data();
  const int status = pclose(pipe);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::filesystem::path temp_dir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / ("ictinus_scene_" + name + "_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  return dir;
}

vec3 to_vec3(const json& a) { return {a[0].get<float>(), a[1].get<float>(), a[2].get<float>()}; }

TEST(SceneTool, WritesAMeshAndASceneDescription) {
  const auto dir = temp_dir("ply");
  const ToolRun r = run("parthenon -q -o " + dir.string() + " --triangles 80000 --seed 3");
  ASSERT_EQ(r.status, 0) << r.output;
  auto mesh = load_mesh(dir / "parthenon.ply", MeshLoadOptions{false, false, false});
  ASSERT_TRUE(mesh.ok()) << mesh.error().message;
  EXPECT_NEAR(double(mesh->triangle_count()), 80000.0, 8000.0);
  EXPECT_EQ(mesh->colors.size(), mesh->vertex_count());
  EXPECT_EQ(mesh->normals.size(), mesh->vertex_count());

  std::ifstream in(dir / "scene.json");
  const json scene = json::parse(in, nullptr, false);
  ASSERT_FALSE(scene.is_discarded());
  EXPECT_EQ(scene["triangles"].get<std::size_t>(), mesh->triangle_count());
  EXPECT_EQ(scene["vertices"].get<std::size_t>(), mesh->vertex_count());
  std::size_t sum = 0, columns = 0;
  std::vector<Aabb> solid;
  for (const json& p : scene["parts"]) {
    sum += p["triangles"].get<std::size_t>();
    columns += p["kind"] == "column";
    if (p["kind"] != "terrain") solid.push_back({to_vec3(p["bounds"]["min"]), to_vec3(p["bounds"]["max"])});
  }
  EXPECT_EQ(sum, mesh->triangle_count());
  EXPECT_EQ(columns, 46u);
  const Aabb bounds{to_vec3(scene["bounds"]["min"]), to_vec3(scene["bounds"]["max"])};
  EXPECT_TRUE(bounds.contains(mesh->bounds().min) && bounds.contains(mesh->bounds().max));

  // The camera path: absolute, strictly increasing times, and, sampled densely with
  // the linear interpolation the samples use, never inside a part's bounding box.
  const json& path = scene["camera_path"];
  EXPECT_EQ(path["normalized"], false);
  const json& keys = path["keyframes"];
  ASSERT_GE(keys.size(), 2u);
  for (std::size_t k = 0; k + 1 < keys.size(); ++k) {
    ASSERT_LT(keys[k]["time"].get<float>(), keys[k + 1]["time"].get<float>());
    const vec3 a = to_vec3(keys[k]["eye"]), b = to_vec3(keys[k + 1]["eye"]);
    for (int i = 0; i <= 200; ++i) {
      const vec3 eye = a + (b - a) * (float(i) / 200.0f);
      for (const Aabb& box : solid) ASSERT_FALSE(box.contains(eye)) << "keyframe " << k << " step " << i;
    }
  }
  std::filesystem::remove_all(dir);
}

TEST(SceneTool, WritesObjOnRequest) {
  const auto dir = temp_dir("obj");
  const ToolRun r = run("parthenon -q -o " + dir.string() + " --triangles 60000 --format obj");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "parthenon.obj"));
  EXPECT_TRUE(std::filesystem::exists(dir / "scene.json"));
  std::filesystem::remove_all(dir);
}

TEST(SceneTool, BadOptionsGiveOneLineAndExitOne) {
  const auto dir = temp_dir("bad");
  for (const std::string& args :
       {"parthenon -q -o " + dir.string() + " --triangles 10", "parthenon -q -o " + dir.string() + " --format stl"}) {
    const ToolRun r = run(args);
    EXPECT_EQ(r.status, 1) << args;
    EXPECT_EQ(r.output.rfind("ictinus-scene: ", 0), 0u) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  }
  EXPECT_NE(
      run("parthenon -q -o " + dir.string() + " --triangles 10").output.find("--triangles: Value 10 not in range"),
      std::string::npos);
  EXPECT_EQ(run("parthenon --triangles 100000").status, 1);  // -o is required
  EXPECT_EQ(run("").status, 1);                              // a subcommand is required
  EXPECT_FALSE(std::filesystem::exists(dir / "parthenon.ply"));
}

TEST(SceneTool, HelpExplainsTheScene) {
  const ToolRun r = run("--help");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.output.find("parthenon"), std::string::npos);
  const ToolRun sub = run("parthenon --help");
  EXPECT_EQ(sub.status, 0);
  EXPECT_NE(sub.output.find("--triangles"), std::string::npos);
  EXPECT_NE(sub.output.find("--seed"), std::string::npos);
}

}  // namespace
