// Uses a header-only part (bounds), compiled parts (mesh IO, the progressive
// buffer build) and the gl module's shader expansion over the installed shaders.
#include <ictinus/core/bounds.hpp>
#include <ictinus/core/mesh.hpp>
#include <ictinus/gl/program.hpp>
#include <ictinus/pb_geometry/build.hpp>
#include <ictinus/pb_geometry/gl_renderer.hpp>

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
  const std::filesystem::path dirs[] = {SHADER_DIR};
  auto shader = ictinus::gl::expand_shader(std::filesystem::path(SHADER_DIR) / "viewer/mesh.frag", dirs);
  if (!shader) {
    std::fprintf(stderr, "%s\n", shader.error().message.c_str());
    return 1;
  }
  std::printf("consumer: ok (%zu shader files)\n", shader->files.size());
  return 0;
}
