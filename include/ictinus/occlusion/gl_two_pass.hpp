// ictinus/occlusion/gl_two_pass.hpp (target ictinus::occlusion_gl): two-pass
// occlusion culling of caller-drawn clusters in OpenGL 4.5 (two_pass.hpp's
// bookkeeping, GlDepthPyramid's test), for a camera moving at any speed.
//
//   auto culler = occlusion::GlTwoPassCuller::create(size, spheres);  // a bounding sphere per cluster
//   each frame, the depth buffer cleared, `candidates` the clusters in the frustum:
//     for (c : culler->first_pass(candidates)) draw(c);          // visible last frame
//     (the draws reach the depth texture)
//     for (c : culler->second_pass(depth_texture, camera)) draw(c);  // newly visible
//
// second_pass() builds the pyramid from the first pass's depth and tests every
// candidate's sphere against it with this frame's camera (the clusters in its space): what it hides is hidden by
// what is drawn, so the second pass draws everything that shows. It waits for the GPU
// (the flags are read back).
#pragma once

#include <ictinus/core/bounds.hpp>
#include <ictinus/core/camera.hpp>
#include <ictinus/core/result.hpp>
#include <ictinus/occlusion/gl_depth_pyramid.hpp>
#include <ictinus/occlusion/two_pass.hpp>

#include <cstdint>
#include <filesystem>
#include <span>
#include <utility>
#include <vector>

namespace ictinus::occlusion {

class GlTwoPassCuller {
 public:
  // For a `size` depth buffer and clusters 0 .. spheres.size() - 1, each bounded by
  // its sphere (which must hold every triangle it may draw: every LOD, geomorphed).
  // Needs a current context. Errors: GlDepthPyramid::create's.
  static Result<GlTwoPassCuller> create(ivec2 size, std::vector<Sphere> spheres,
                                        std::span<const std::filesystem::path> shader_dirs = {}) {
    auto pyramid = GlDepthPyramid::create(size, shader_dirs);
    if (!pyramid) return pyramid.error();
    return GlTwoPassCuller(std::move(*pyramid), std::move(spheres));
  }

  std::span<const std::uint32_t> first_pass(std::span<const std::uint32_t> candidates) {
    return visibility_.begin_frame(candidates);
  }
  // `depth_texture`: window depth of the create() size, compare mode off.
  std::span<const std::uint32_t> second_pass(GLuint depth_texture, const Camera& camera) {
    pyramid_.build(depth_texture);
    tested_.clear();
    for (std::uint32_t c : visibility_.candidates()) tested_.push_back(spheres_[c]);
    pyramid_.test(tested_, camera.view(), camera.projection(), flags_);
    return visibility_.end_frame(flags_);
  }
  const TwoPassCounts& counts() const { return visibility_.counts(); }
  const TwoPassVisibility& visibility() const { return visibility_; }
  std::span<const Sphere> spheres() const { return spheres_; }
  const GlDepthPyramid& pyramid() const { return pyramid_; }

 private:
  GlTwoPassCuller(GlDepthPyramid pyramid, std::vector<Sphere> spheres)
      : pyramid_(std::move(pyramid)), spheres_(std::move(spheres)), visibility_(spheres_.size()) {}
  GlDepthPyramid pyramid_;
  std::vector<Sphere> spheres_;
  TwoPassVisibility visibility_;
  std::vector<Sphere> tested_;
  std::vector<std::uint8_t> flags_;
};

}  // namespace ictinus::occlusion
