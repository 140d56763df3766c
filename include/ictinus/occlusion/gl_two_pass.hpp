// ictinus/occlusion/gl_two_pass.hpp (target ictinus::occlusion_gl): two-pass
// occlusion culling of caller-drawn clusters in OpenGL 4.5 (two_pass.hpp's
// bookkeeping, GlDepthPyramid's test), for a camera moving at any speed.
//
//   auto culler = occlusion::GlTwoPassCuller::create(size, cluster_count);
//   each frame, the depth buffer cleared, `candidates` the clusters in the frustum:
//     for (c : culler->first_pass(candidates)) draw(c);  // visible last frame
//     (the draws reach the depth texture)
//     for (c : culler->second_pass(depth_texture, view_projection, bounds_of)) draw(c);  // newly visible
//
// second_pass() builds the pyramid from the first pass's depth and tests every
// candidate's box (bounds_of(c): an Aabb holding every triangle cluster c draws this
// frame) against it with this frame's view: what it hides is hidden by what is drawn,
// so the second pass draws everything that shows. It waits for the GPU (the flags are
// read back).
#pragma once

#include <ictinus/core/bounds.hpp>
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
  // For a `size` depth buffer and clusters 0 .. cluster_count - 1. Needs a current
  // context. Errors: GlDepthPyramid::create's.
  static Result<GlTwoPassCuller> create(ivec2 size, std::size_t cluster_count,
                                        std::span<const std::filesystem::path> shader_dirs = {}) {
    auto pyramid = GlDepthPyramid::create(size, shader_dirs);
    if (!pyramid) return pyramid.error();
    return GlTwoPassCuller(std::move(*pyramid), cluster_count);
  }

  std::span<const std::uint32_t> first_pass(std::span<const std::uint32_t> candidates) {
    return visibility_.begin_frame(candidates);
  }
  // `depth_texture`: window depth of the create() size, compare mode off.
  template <class BoundsOf>
  std::span<const std::uint32_t> second_pass(GLuint depth_texture, const mat4& view_projection, BoundsOf&& bounds_of) {
    pyramid_.build(depth_texture);
    boxes_.clear();
    for (std::uint32_t c : visibility_.candidates()) boxes_.push_back(bounds_of(c));
    pyramid_.test(boxes_, view_projection, flags_);
    return visibility_.end_frame(flags_);
  }

  const TwoPassCounts& counts() const { return visibility_.counts(); }
  const TwoPassVisibility& visibility() const { return visibility_; }

 private:
  GlTwoPassCuller(GlDepthPyramid pyramid, std::size_t cluster_count)
      : pyramid_(std::move(pyramid)), visibility_(cluster_count) {}
  GlDepthPyramid pyramid_;
  TwoPassVisibility visibility_;
  std::vector<Aabb> boxes_;
  std::vector<std::uint8_t> flags_;
};

}  // namespace ictinus::occlusion
