// Prints the exported shader folder, then gl::default_shader_dirs(), one per line.
#include <ictinus/gl/program.hpp>

#include <cstdio>

int main() {
  std::printf("%s\n", EXPORTED_SHADER_DIR);
  for (const auto& dir : ictinus::gl::default_shader_dirs()) std::printf("%s\n", dir.c_str());
}
