#version 450 core
// One level of the depth pyramid: level 0 copied from the depth texture, each level
// above the farthest of the 2x2 texels below (3 wide or high at an odd edge).
// include/ictinus/occlusion/depth_pyramid.hpp is the reference.
#include "occlusion_interface.h"

layout(local_size_x = OCCLUSION_PYRAMID_GROUP, local_size_y = OCCLUSION_PYRAMID_GROUP) in;

layout(binding = OCCLUSION_UNIT_PYRAMID_SOURCE) uniform sampler2D u_source;
layout(binding = OCCLUSION_IMAGE_PYRAMID_TARGET, r32f) uniform writeonly image2D u_target;
layout(location = OCCLUSION_UNIFORM_PYRAMID_SOURCE_LEVEL) uniform int u_source_level;

void main() {
  const ivec2 texel = ivec2(gl_GlobalInvocationID.xy);
  if (any(greaterThanEqual(texel, imageSize(u_target)))) return;
  float depth;
  if (u_source_level < 0) {
    depth = texelFetch(u_source, texel, 0).x;
  } else {
    // The 2x2 below, and at an odd edge below the last row or column as well.
    const ivec2 below_size = textureSize(u_source, u_source_level);
    const ivec2 last = imageSize(u_target) - 1;
    const ivec2 first = 2 * texel;
    const ivec2 end = min(mix(first + 1, below_size - 1, equal(texel, last)), below_size - 1);
    depth = 0.0;
    for (int y = first.y; y <= end.y; ++y)
      for (int x = first.x; x <= end.x; ++x) depth = max(depth, texelFetch(u_source, ivec2(x, y), u_source_level).x);
  }
  imageStore(u_target, texel, vec4(depth));
}
