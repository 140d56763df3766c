#include <ictinus/pipeline/pack_scene.hpp>
int main(int argc, char** argv) {
  auto result = ictinus::pipeline::pack_scene(argv[1], argv[2], ictinus::pipeline::PackOptions{});
  return result ? 0 : 1;
}
