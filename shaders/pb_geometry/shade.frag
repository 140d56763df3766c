#version 450 core
// variant: BACKFACES_VIEW
#include "pb_interface.h"
#include "lod.glsl"
#include "common/lighting.glsl"
#include "common/debug_colors.glsl"

layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 v_normal;
layout(location = 2) in vec2 v_uv;
layout(location = 3) in float v_continuous_lod;
#ifdef BACKFACES_VIEW
layout(location = 4) flat in int g_back_facing;  // from backfaces.geom
layout(location = PB_UNIFORM_BACKFACE_PASS) uniform int u_backface_pass;
#endif

layout(location = PB_UNIFORM_LOD_COUNT) uniform int u_lod_count;
layout(location = PB_UNIFORM_LIGHT_DIRECTION) uniform vec3 u_to_light;
layout(location = PB_UNIFORM_VIEW_MODE) uniform int u_view_mode;

layout(location = 0) out vec4 out_color;

void main() {
#ifdef BACKFACES_VIEW
  if (g_back_facing != u_backface_pass) discard;
  if (g_back_facing != 0) {
    out_color = vec4(kBackfaceMagenta, 1.0);
    return;
  }
#endif
  vec3 albedo = u_view_mode == PB_MODE_LOD ? pb_lod_color(v_continuous_lod, u_lod_count) : vec3(0.8);
  out_color = vec4(linear_to_srgb(lambert(albedo, v_normal, u_to_light)), 1.0);
}
