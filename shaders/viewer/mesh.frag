#version 450 core
// variant: BACKFACES_VIEW
#include "viewer_interface.h"
#include "common/lighting.glsl"
#include "common/debug_colors.glsl"

layout(location = 0) in vec3 v_normal;
layout(location = 1) in vec2 v_uv;
layout(location = 2) in vec4 v_color;
#ifdef BACKFACES_VIEW
layout(location = 4) flat in int g_back_facing;  // from backfaces.geom
layout(location = VIEWER_UNIFORM_BACKFACE_PASS) uniform int u_backface_pass;
#endif

layout(location = VIEWER_UNIFORM_LIGHT_DIRECTION) uniform vec3 u_to_light;  // unit, world space
layout(location = VIEWER_UNIFORM_BASE_COLOR) uniform vec4 u_base_color;      // linear
layout(location = VIEWER_UNIFORM_HAS_TEXTURE) uniform int u_has_texture;
layout(location = VIEWER_UNIFORM_VIEW_MODE) uniform int u_view_mode;
layout(binding = VIEWER_TEXTURE_BASE_COLOR, location = VIEWER_UNIFORM_BASE_COLOR_TEXTURE) uniform sampler2D u_base_color_texture;  // sRGB texels, decoded by the format

layout(location = 0) out vec4 out_color;

void main() {
#ifdef BACKFACES_VIEW
  if (g_back_facing != u_backface_pass) discard;
  if (g_back_facing != 0) {
    out_color = vec4(kBackfaceMagenta, 1.0);
    return;
  }
#endif
  if (u_view_mode == VIEWER_MODE_NORMALS) {
    out_color = vec4(normal_color(v_normal), 1.0);
    return;
  }
  vec4 albedo = u_base_color * v_color;
  if (u_has_texture != 0) albedo *= texture(u_base_color_texture, v_uv);
  out_color = vec4(linear_to_srgb(lambert(albedo.rgb, v_normal, u_to_light)), 1.0);
}
