#version 450 core
// The streamed renderer's own shading from a visibility buffer (GlStreamer::resolve
// with StreamerOptions::resolve_shader): lit as streaming/textured.frag where the
// pixel's buffer is textured, else in pb_geometry/shade.frag's grey; or the LOD colours.
#include "pipeline/visibility.glsl"
#include "common/lighting.glsl"

layout(location = PB_UNIFORM_LIGHT_DIRECTION) uniform vec3 u_to_light;
layout(location = PB_UNIFORM_VIEW_MODE) uniform int u_view_mode;
layout(location = PBT_UNIFORM_NORMAL_MAP) uniform int u_use_normal_map;

layout(location = 0) out vec4 out_color;

void main() {
  VisSurface s;
  if (!vis_surface(s)) discard;
  vec3 n = s.normal;
  if (s.textured && u_use_normal_map != 0) n = s.normal_map.xyz * 2.0 - 1.0;
  vec3 albedo = s.textured ? s.albedo.xyz : vec3(0.8);
  if (u_view_mode == PB_MODE_LOD) albedo = pb_lod_color(s.continuous_lod, u_vis_lod_count);
  out_color = vec4(linear_to_srgb(lambert(albedo, n, u_to_light)), 1.0);
}
