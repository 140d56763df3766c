#version 450 core
// The coarse buffer's own fragment shader: pb_geometry's shading (lit, or the LOD
// colour of the coarsest LOD) plus the node-colour debug view.
#include "cbh_interface.h"
#include "common/lighting.glsl"
#include "pb_geometry/lod.glsl"

layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 v_normal;
layout(location = 2) in vec2 v_uv;
layout(location = 3) in float v_continuous_lod;
layout(location = 4) flat in uint v_node;

layout(location = CBH_UNIFORM_LOD_COUNT) uniform int u_lod_count;
layout(location = CBH_UNIFORM_LIGHT_DIRECTION) uniform vec3 u_to_light;
layout(location = CBH_UNIFORM_VIEW_MODE) uniform int u_view_mode;

layout(location = 0) out vec4 out_color;

// A well-spread colour per node id (integer hash to a hue), never dark.
vec3 node_color(uint id) {
  uint h = id * 2654435761u;
  h ^= h >> 15;
  float hue = float(h & 0xffffu) / 65535.0;
  vec3 rgb = clamp(abs(mod(hue * 6.0 + vec3(0.0, 4.0, 2.0), 6.0) - 3.0) - 1.0, 0.0, 1.0);
  return mix(vec3(0.35), rgb, 0.8);
}

void main() {
  vec3 albedo = u_view_mode == CBH_MODE_NODES ? node_color(v_node)
                : u_view_mode == CBH_MODE_LOD ? pb_lod_color(v_continuous_lod, u_lod_count)
                                              : vec3(0.8);
  out_color = vec4(linear_to_srgb(lambert(albedo, v_normal, u_to_light)), 1.0);
}
