#version 450 core
// videosky sample: world-space geometry with a per-vertex albedo.
#include "videosky/videosky_interface.h"

layout(location = VIDEOSKY_ATTRIB_POSITION) in vec3 a_position;
layout(location = VIDEOSKY_ATTRIB_NORMAL) in vec3 a_normal;
layout(location = VIDEOSKY_ATTRIB_ALBEDO) in vec3 a_albedo;
layout(location = VIDEOSKY_UNIFORM_SCENE_VIEW_PROJECTION) uniform mat4 u_view_projection;

layout(location = 0) out vec3 v_normal;
layout(location = 1) out vec3 v_albedo;

void main() {
  v_normal = a_normal;
  v_albedo = a_albedo;
  gl_Position = u_view_projection * vec4(a_position, 1.0);
}
