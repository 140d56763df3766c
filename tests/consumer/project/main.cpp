// Uses header-only parts (bounds, PCF kernels), compiled parts (mesh IO, the
// progressive buffer build, the CBH, a package written and read back, SH
// projection) and the gl module's shader expansion over the installed shaders.
#include <ictinus/core/bounds.hpp>
#include <ictinus/core/mesh.hpp>
#include <ictinus/gl/program.hpp>
#include <ictinus/pb_geometry/build.hpp>
#include <ictinus/pb_geometry/gl_renderer.hpp>
#include <ictinus/cbh/gl_renderer.hpp>
#include <ictinus/shadows/pcf.hpp>
#include <ictinus/shlight/projection.hpp>
#include <ictinus/streaming/gl_streamer.hpp>

#include <cstdio>
#include <fstream>

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const std::filesystem::path obj = std::filesystem::path(argv[1]) / "triangle.obj";
  std::ofstream(obj) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  auto mesh = ictinus::load_mesh(obj);
  if (!mesh || mesh->triangle_count() != 1) return 1;
  const ictinus::Sphere s = ictinus::Sphere::of(mesh->positions);
  if (!(s.radius > 0.5f)) return 1;
  // A single triangle is a valid (if tiny) progressive mesh: one cluster.
  auto pb = ictinus::pb_geometry::build_progressive_mesh(*mesh);
  if (!pb) {
    std::fprintf(stderr, "%s\n", pb.error().message.c_str());
    return 1;
  }
  auto coarse = ictinus::cbh::build_coarse_buffer(*pb);
  if (!coarse) return 1;
  const std::filesystem::path package = std::filesystem::path(argv[1]) / "triangle.ipb";
  if (!ictinus::streaming::write_package(package, *pb, *coarse)) return 1;
  auto opened = ictinus::streaming::Package::open(package);
  if (!opened || opened->info().clusters.size() != pb->clusters.size()) return 1;
  const ictinus::ImageF white(8, 4, 3, 1.0f);  // a constant latlong sky
  const auto sh = ictinus::shlight::project_environment_unchecked(white, ictinus::shlight::EnvLayout::kLatlong);
  if (!(sh[0].x > 3.5f && sh[0].x < 3.6f)) return 1;  // 2 sqrt(pi)
  if (ictinus::shadows::poisson_disk(16).size() != 16) return 1;
  const std::filesystem::path dirs[] = {SHADER_DIR};
  auto shader = ictinus::gl::expand_shader(std::filesystem::path(SHADER_DIR) / "viewer/mesh.frag", dirs);
  if (!shader) {
    std::fprintf(stderr, "%s\n", shader.error().message.c_str());
    return 1;
  }
  std::printf("consumer: ok (%zu shader files)\n", shader->files.size());
  return 0;
}
