// pipeline::lod0_edge_length: the mean LOD 0 edge a package gives without reading
// LOD 0 (the CBH's area over LOD 0's triangle count) against the exact one of the
// in-memory mesh (pb_geometry::lod0_edge_length): the streamed samples' default k
// rests on it.
#include <ictinus/cbh/build.hpp>
#include <ictinus/pb_geometry/build.hpp>
#include <ictinus/pipeline/package_io.hpp>
#include <ictinus/streaming/package.hpp>

#include "../pb_geometry/test_meshes.hpp"

#include <gtest/gtest.h>

#include <filesystem>

namespace fs = std::filesystem;
using namespace ictinus;

namespace {

TEST(PackageIo, Lod0EdgeLengthFromTheCbhIsTheMeshs) {
  auto pm = pb_geometry::build_progressive_mesh(pb_geometry::testing_meshes::icosphere(5), {.cluster_triangles = 1024});
  ASSERT_TRUE(pm) << pm.error().message;
  auto coarse = cbh::build_coarse_buffer(*pm);
  ASSERT_TRUE(coarse) << coarse.error().message;
  const fs::path path = fs::temp_directory_path() / "ictinus_package_io_edge.ipb";
  ASSERT_TRUE(pipeline::write_package(path, *pm, *coarse));
  auto package = streaming::Package::open(path);
  ASSERT_TRUE(package) << package.error().message;
  auto read = pipeline::read_cbh(*package);
  ASSERT_TRUE(read) << read.error().message;
  const float exact = pb_geometry::lod0_edge_length(*pm);
  const float estimate = pipeline::lod0_edge_length(package->info(), *read);
  fs::remove(path);
  ASSERT_GT(exact, 0.0f);
  // The coarsest LOD (about 80 triangles of this sphere's 20480) covers about 9 %
  // less area than LOD 0: the estimate is about 5 % short. Not LOD 4's edge (16
  // times as long), nor LOD 0's over the index count (sqrt(3) times too short).
  EXPECT_LE(estimate, exact * 1.0001f);
  EXPECT_GT(estimate, 0.9f * exact);
  // Every triangle counts: twice the package, the same edge.
  streaming::PackageInfo twice = package->info();
  twice.clusters.insert(twice.clusters.end(), package->info().clusters.begin(), package->info().clusters.end());
  EXPECT_NEAR(pipeline::lod0_edge_length(twice, *read), estimate / std::sqrt(2.0f), 1e-4f * estimate);
  EXPECT_EQ(pipeline::lod0_edge_length(streaming::PackageInfo{}, *read), 0.0f);
}

}  // namespace
