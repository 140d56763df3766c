// ictinus/occlusion/gl_depth_pyramid.hpp (target ictinus::occlusion_gl): the depth
// pyramid of two-pass occlusion culling in OpenGL 4.5 compute shaders
// (shaders/occlusion/pyramid.comp, cull_boxes.comp), and bounding boxes tested
// against it on the GPU. depth_pyramid.hpp is the CPU reference and says how it works.
//
//   auto pyramid = occlusion::GlDepthPyramid::create(size);
//   each frame: draw last frame's visible clusters, then
//     pyramid->build(depth_texture);
//     pyramid->test(boxes, camera.view_projection(), visible);  // 0: hidden by what is drawn
//     draw the rest whose flag is 1
#pragma once

#include <ictinus/core/bounds.hpp>
#include <ictinus/core/math.hpp>
#include <ictinus/core/result.hpp>
#include <ictinus/gl/objects.hpp>
#include <ictinus/gl/program.hpp>

#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

namespace ictinus::occlusion {

class GlDepthPyramid {
 public:
  // An R32F texture with every level of a `size` depth buffer's pyramid, and the two
  // programs (from `shader_dirs`, default gl::default_shader_dirs()). Needs a current
  // context. Errors: a size outside 1..16384, a shader that does not compile.
  static Result<GlDepthPyramid> create(ivec2 size, std::span<const std::filesystem::path> shader_dirs = {});

  // Builds every level from `depth_texture` (window depth, the size given to
  // create(); its compare mode must be off).
  void build(GLuint depth_texture);
  // One flag per box into `visible` (resized): 1 where the box may be visible with
  // `view_projection`, 0 where the pyramid last built hides it. Waits for the GPU
  // (the flags are read back).
  void test(std::span<const Aabb> boxes, const mat4& view_projection, std::vector<std::uint8_t>& visible);

  GLuint texture() const { return pyramid_.id(); }
  ivec2 size() const { return size_; }
  int levels() const { return levels_; }

 private:
  GlDepthPyramid() = default;
  gl::Texture pyramid_;
  gl::Program build_, cull_;
  gl::Buffer boxes_, flags_;
  std::vector<vec4> packed_;
  std::vector<std::uint32_t> read_;
  ivec2 size_{0};
  int levels_ = 0;
};

}  // namespace ictinus::occlusion
