#version 450 core
#ifdef PB_VISIBILITY
#extension GL_ARB_shader_draw_parameters : require
#endif
// The coarse buffer: every cluster's coarsest LOD, which never morphs, so the
// position is the vertex itself (pb_geometry's geomorph shader at t = 0). The
// outputs are geomorph.vert's, so any fragment shader of the progressive buffers
// draws the coarse buffer too.
#include "cbh_interface.h"

layout(location = CBH_ATTRIB_POSITION_U) in vec4 in_position_u;
layout(location = CBH_ATTRIB_NORMAL_V) in vec4 in_normal_v;
layout(location = CBH_ATTRIB_NODE) in uint in_node;
layout(location = CBH_ATTRIB_AMBIENT) in vec4 in_ambient;  // (0, 0, 0, 1) when disabled

layout(location = CBH_UNIFORM_VIEW_PROJECTION) uniform mat4 u_view_projection;
layout(location = CBH_UNIFORM_LOD_COUNT) uniform int u_lod_count;

layout(location = 0) out vec3 v_position;
layout(location = 1) out vec3 v_normal;
layout(location = 2) out vec2 v_uv;
layout(location = 3) out float v_continuous_lod;
layout(location = 4) flat out uint v_node;
layout(location = 5) out vec4 v_ambient;  // PB_OUT_AMBIENT
#ifdef PB_VISIBILITY
// A visibility buffer's geometry pass (pipeline/visibility.frag): each range a record.
layout(location = CBH_UNIFORM_FIRST_RECORD) uniform uint u_first_record;
layout(location = CBH_OUT_RECORD) flat out uint v_record;
#endif

void main() {
  v_position = in_position_u.xyz;
  v_normal = in_normal_v.xyz;
  v_uv = vec2(in_position_u.w, in_normal_v.w);
  v_continuous_lod = float(u_lod_count - 1);
  v_node = in_node;
  v_ambient = in_ambient;
  gl_Position = u_view_projection * vec4(in_position_u.xyz, 1.0);
#ifdef PB_VISIBILITY
  v_record = u_first_record + uint(gl_DrawIDARB);
#endif
}
