// The main.cpp of the project README.md shows in "Use one module in your own
// CMake project" (run_doc_examples.cmake builds that CMakeLists.txt exactly as
// written): a header of each tier it asks for, and a function of the compiled one
// kept (volatile), so that its library and what that links (libepoxy, GLFW) are on
// the link line. Runs without a display.
#include <ictinus/pb_geometry/gl_renderer.hpp>
#include <ictinus/shlight/sh.hpp>

int main() {
  ictinus::shlight::SH9Color sky;
  sky[0] = ictinus::vec3(1.0f);  // a uniform sky
  const ictinus::vec3 radiance = ictinus::shlight::sh_evaluate(sky, {0.0f, 0.0f, 1.0f});
  auto* volatile create = &ictinus::pb_geometry::GlRenderer::create;
  return create != nullptr && radiance.x > 0.0f ? 0 : 1;
}
