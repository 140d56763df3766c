#version 450 core
// Bounding boxes against the depth pyramid: 1 where a box may be visible, 0 where
// the pyramid hides it. include/ictinus/occlusion/depth_pyramid.hpp (box_footprint,
// pyramid_rect, occluded) in GLSL.
#include "occlusion_interface.h"

layout(local_size_x = OCCLUSION_CULL_GROUP) in;

layout(std430, binding = OCCLUSION_BUFFER_BOXES) readonly buffer Boxes { vec4 boxes[]; };  // min, max per box
layout(std430, binding = OCCLUSION_BUFFER_VISIBLE) writeonly buffer Visible { uint visible[]; };
layout(binding = OCCLUSION_UNIT_PYRAMID) uniform sampler2D u_pyramid;
layout(location = OCCLUSION_UNIFORM_CULL_VIEW_PROJECTION) uniform mat4 u_view_projection;
layout(location = OCCLUSION_UNIFORM_CULL_COUNT) uniform int u_count;
layout(location = OCCLUSION_UNIFORM_CULL_SIZE) uniform ivec2 u_size;
layout(location = OCCLUSION_UNIFORM_CULL_LEVELS) uniform int u_levels;

bool occluded(vec3 box_min, vec3 box_max) {
  vec2 uv_min = vec2(1e30), uv_max = vec2(-1e30);
  float nearest = 1.0;
  for (int k = 0; k < 8; ++k) {
    const vec3 corner = mix(box_min, box_max, vec3((k & 1) != 0, (k & 2) != 0, (k & 4) != 0));
    const vec4 clip = u_view_projection * vec4(corner, 1.0);
    if (!(clip.w > 1e-6)) return false;  // behind the eye's near side: never culled
    const vec3 ndc = clip.xyz / clip.w;
    uv_min = min(uv_min, ndc.xy * 0.5 + 0.5);
    uv_max = max(uv_max, ndc.xy * 0.5 + 0.5);
    nearest = min(nearest, ndc.z * 0.5 + 0.5);
  }
  if (any(lessThan(uv_max, vec2(0.0))) || any(greaterThan(uv_min, vec2(1.0)))) return false;  // off screen
  uv_min = clamp(uv_min, vec2(0.0), vec2(1.0));
  uv_max = clamp(uv_max, vec2(0.0), vec2(1.0));
  const vec2 pixels = (uv_max - uv_min) * vec2(u_size);
  const float span = max(pixels.x, pixels.y) / float(OCCLUSION_CULL_SPAN);
  const int level = clamp(int(ceil(log2(max(span, 1.0)))), 0, u_levels - 1);
  // The level's size as depth_pyramid.hpp computes it (llvmpipe's textureSize with a
  // level that is not a constant gave level 0's).
  const ivec2 last = max(u_size >> level, ivec2(1)) - 1;
  const ivec2 first_texel = clamp(ivec2(floor(uv_min * vec2(u_size))) >> level, ivec2(0), last);
  const ivec2 last_texel = clamp(ivec2(floor(uv_max * vec2(u_size))) >> level, ivec2(0), last);
  float farthest = 0.0;
  for (int y = first_texel.y; y <= last_texel.y; ++y)
    for (int x = first_texel.x; x <= last_texel.x; ++x)
      farthest = max(farthest, texelFetch(u_pyramid, ivec2(x, y), level).x);
  return nearest > farthest;
}

void main() {
  const uint i = gl_GlobalInvocationID.x;
  if (i >= uint(u_count)) return;
  visible[i] = occluded(boxes[2 * i].xyz, boxes[2 * i + 1].xyz) ? 0u : 1u;
}
