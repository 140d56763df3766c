// pipeline::pack_scene: what a user's mistakes and a real scan's flaws cost. A
// package aimed at its own input, however the path is spelled, is refused before
// anything is written; a scan with non-manifold edges, a bow-tie vertex and a
// duplicate face is repaired, said so once, and packed.
#include <ictinus/core/mesh_io.hpp>
#include <ictinus/pipeline/pack_scene.hpp>
#include <ictinus/pipeline/package_io.hpp>
#include <ictinus/streaming/package.hpp>

#include "../pb_geometry/test_meshes.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace ictinus;

namespace {

const fs::path kBunny = fs::path(ICTINUS_DATA_DIR) / "meshes/bunny00.off";

std::vector<char> bytes_of(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

TEST(PackScene, AnOutputThatIsTheInputIsRefusedAndTheInputKept) {
  if (!fs::exists(kBunny)) GTEST_SKIP() << kBunny << " missing: run scripts/setup.sh";
  const fs::path dir = fs::temp_directory_path() / ("ictinus_pack_scene_" + std::to_string(::getpid()));
  fs::create_directories(dir / "sub");
  const fs::path input = dir / "scan.off";
  fs::copy_file(kBunny, input, fs::copy_options::overwrite_existing);
  fs::create_symlink(input, dir / "link.off");
  const std::vector<char> before = bytes_of(input);
  // The same file by its own name, a detour through a folder, and a symbolic link.
  for (const fs::path& output : {input, dir / "sub" / ".." / "scan.off", dir / "link.off"}) {
    auto r = pipeline::pack_scene(input, output);
    ASSERT_FALSE(r) << output;
    EXPECT_NE(r.error().message.find("would overwrite the input"), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find(output.string()), std::string::npos) << r.error().message;
  }
  // With textures, the .ipt written beside the package counts too.
  const fs::path ipt_named = dir / "scan.ipt";
  fs::copy_file(input, ipt_named);
  pipeline::PackOptions textured;
  textured.textures = true;
  auto r = pipeline::pack_scene(ipt_named, dir / "scan.ipb", textured);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("would overwrite the input"), std::string::npos) << r.error().message;
  EXPECT_EQ(bytes_of(input), before) << "the input is untouched";
  EXPECT_EQ(bytes_of(ipt_named), before);
  for (const auto& entry : fs::directory_iterator(dir))
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << "left behind: " << entry.path();
  fs::remove_all(dir);
}

TEST(PackScene, AMessyScanIsRepairedWithOneWarningAndPacked) {
  const fs::path dir = fs::temp_directory_path() / ("ictinus_messy_scan_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  Mesh scan = pb_geometry::testing_meshes::icosphere(3);
  const auto n = static_cast<std::uint32_t>(scan.positions.size());
  const std::uint32_t a = scan.indices[0], b = scan.indices[1], c = scan.indices[3 * 40];
  // Two fins on an existing edge (non-manifold edges), a duplicate face, and a
  // triangle hanging off one vertex only (a bow tie).
  scan.positions.insert(scan.positions.end(), {vec3(2, 2, 2), vec3(-2, 2, 2), vec3(3, 0, 0), vec3(3, 1, 0)});
  scan.indices.insert(scan.indices.end(), {a, b, n, b, a, n + 1});
  scan.indices.insert(scan.indices.end(), {scan.indices[6], scan.indices[7], scan.indices[8]});
  scan.indices.insert(scan.indices.end(), {c, n + 2, n + 3});
  scan.normals.clear();
  const fs::path input = dir / "scan.off";
  ASSERT_TRUE(save_mesh(input, scan));

  std::vector<std::string> warnings;
  Reporter reporter;
  reporter.log = [&](LogLevel level, std::string_view text) {
    if (level >= LogLevel::kWarning) warnings.emplace_back(text);
  };
  auto packed = pipeline::pack_scene(input, dir / "scan.ipb", {}, reporter);
  ASSERT_TRUE(packed) << packed.error().message;
  std::vector<std::string> repairs;
  for (const std::string& w : warnings)
    if (w.find("repaired to a manifold") != std::string::npos) repairs.push_back(w);
  ASSERT_EQ(repairs.size(), 1u) << "one warning says what was repaired";
  EXPECT_NE(repairs[0].find("scan.off"), std::string::npos) << repairs[0];
  EXPECT_NE(repairs[0].find("1 duplicate triangles dropped"), std::string::npos) << repairs[0];
  auto package = streaming::Package::open(dir / "scan.ipb");
  ASSERT_TRUE(package) << package.error().message;
  EXPECT_EQ(packed->input_triangles, scan.triangle_count() - 1) << "only the duplicate is gone";
  fs::remove_all(dir);
}

}  // namespace

namespace {

// A Z-up scan in millimetres (the bunny turned so its up is +z, in mm) packs into
// the SDK's frame, +Y up in metres, as the bunny itself does, and the package says
// what the input was.
TEST(PackScene, AZUpScanInMillimetresIsPackedYUpInMetresAndSaysSo) {
  if (!fs::exists(kBunny)) GTEST_SKIP() << kBunny << " missing: run scripts/setup.sh";
  const fs::path dir = fs::temp_directory_path() / ("ictinus_z_up_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  auto bunny = load_mesh(kBunny);
  ASSERT_TRUE(bunny) << bunny.error().message;
  Mesh z_up = *bunny;
  for (vec3& p : z_up.positions) p = vec3(p.x, -p.z, p.y) * 1000.0f;  // y up -> z up, metres -> mm
  for (vec3& n : z_up.normals) n = vec3(n.x, -n.z, n.y);
  ASSERT_TRUE(save_mesh(dir / "z_up.ply", z_up));

  pipeline::PackOptions options;
  options.frame = {Axis::kPosZ, 0.001};
  auto packed = pipeline::pack_scene(dir / "z_up.ply", dir / "z_up.ipb", options);
  ASSERT_TRUE(packed) << packed.error().message;
  auto package = streaming::Package::open(dir / "z_up.ipb");
  ASSERT_TRUE(package) << package.error().message;
  EXPECT_EQ(package->info().source_frame, options.frame);
  const Aabb expected = bunny->bounds(), got = package->info().bounds;
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(got.min[a], expected.min[a], 1e-5f) << "axis " << a;
    EXPECT_NEAR(got.max[a], expected.max[a], 1e-5f) << "axis " << a;
  }
  // Turned, not mirrored: the triangles keep facing outward (their winding's normal
  // agrees with the file's normals), as in the bunny's own package.
  auto mesh = pipeline::read_mesh(*package);
  ASSERT_TRUE(mesh) << mesh.error().message;
  std::size_t agree = 0, triangles = 0;
  for (const auto& c : mesh->clusters) {
    const auto& l = c.lods[0];
    for (std::size_t i = 0; i < l.indices.size(); i += 3, ++triangles) {
      const auto &a = l.fine[l.indices[i]], &b = l.fine[l.indices[i + 1]], &d = l.fine[l.indices[i + 2]];
      agree +=
          glm::dot(glm::cross(b.position - a.position, d.position - a.position), a.normal + b.normal + d.normal) > 0;
    }
  }
  EXPECT_GT(double(agree), 0.99 * double(triangles));
  // An input already in the SDK's frame records nothing.
  auto plain = pipeline::pack_scene(kBunny, dir / "bunny.ipb");
  ASSERT_TRUE(plain) << plain.error().message;
  EXPECT_TRUE(streaming::Package::open(dir / "bunny.ipb")->info().source_frame.identity());
  fs::remove_all(dir);
}

}  // namespace
