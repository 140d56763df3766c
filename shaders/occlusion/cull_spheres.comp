#version 450 core
// Bounding spheres against the depth pyramid: 1 where a sphere may be visible, 0
// where the pyramid hides it. include/ictinus/occlusion/depth_pyramid.hpp
// (sphere_footprint, pyramid_rect, sphere_occluded) in GLSL.
#include "occlusion_interface.h"

layout(local_size_x = OCCLUSION_CULL_GROUP) in;

layout(std430, binding = OCCLUSION_BUFFER_SPHERES) readonly buffer Spheres { vec4 spheres[]; };
layout(std430, binding = OCCLUSION_BUFFER_VISIBLE) writeonly buffer Visible { uint visible[]; };
layout(binding = OCCLUSION_UNIT_PYRAMID) uniform sampler2D u_pyramid;
layout(location = OCCLUSION_UNIFORM_CULL_VIEW) uniform mat4 u_view;
layout(location = OCCLUSION_UNIFORM_CULL_PROJECTION) uniform mat4 u_projection;
layout(location = OCCLUSION_UNIFORM_CULL_COUNT) uniform int u_count;
layout(location = OCCLUSION_UNIFORM_CULL_SIZE) uniform ivec2 u_size;
layout(location = OCCLUSION_UNIFORM_CULL_LEVELS) uniform int u_levels;

// tan of the two lines from the eye that touch the sphere in one screen axis's plane.
vec2 touching(float x, float d, float r) {
  const float s = sqrt(x * x + d * d - r * r);
  return vec2((x * s - d * r) / (d * s + x * r), (x * s + d * r) / (d * s - x * r));
}

bool occluded(vec4 sphere) {
  const vec3 c = (u_view * vec4(sphere.xyz, 1.0)).xyz;
  const float d = -c.z, r = sphere.w;
  const float z_near = u_projection[3][2] / (u_projection[2][2] - 1.0);
  if (!(d - r > z_near)) return false;  // around or behind the eye: never culled
  const vec2 tx = touching(c.x, d, r) * u_projection[0][0], ty = touching(c.y, d, r) * u_projection[1][1];
  vec2 uv_min = vec2(tx.x, ty.x) * 0.5 + 0.5, uv_max = vec2(tx.y, ty.y) * 0.5 + 0.5;
  const vec4 near_clip = u_projection * vec4(0.0, 0.0, -(d - r), 1.0);
  const float nearest = near_clip.z / near_clip.w * 0.5 + 0.5;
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
  visible[i] = occluded(spheres[i]) ? 0u : 1u;
}
