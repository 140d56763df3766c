#version 450 core
// videosky: the video sky, flow-warped between two frames and restored to HDR by
// the SH (the talk's "Video Playback"). Default: seen through the camera, exposed
// and tone-mapped for an RGBA8 target. PARABOLOID_OUTPUT: the HDR paraboloid map
// itself (texel (x, y) at uv = ((x, y) + 0.5) / size), for the CPU comparison.
// variant: PARABOLOID_OUTPUT
#include "videosky/videosky.glsl"

layout(location = 0) in vec2 v_ndc;
layout(location = VIDEOSKY_UNIFORM_INV_VIEW_PROJECTION) uniform mat4 u_inv_view_projection;
layout(location = VIDEOSKY_UNIFORM_EYE) uniform vec3 u_eye;
layout(location = VIDEOSKY_UNIFORM_OUTPUT_SIZE) uniform vec2 u_output_size;

layout(location = 0) out vec4 out_color;

void main() {
#ifdef PARABOLOID_OUTPUT
  out_color = vec4(videosky_view(gl_FragCoord.xy / u_output_size), 1.0);
#else
  vec4 far = u_inv_view_projection * vec4(v_ndc, 1.0, 1.0);
  vec3 d = normalize(far.xyz / far.w - u_eye);
  // Below the horizon: the horizon, darkened (the scene's ground normally covers it).
  float below = d.y < 0.0 ? 0.35 : 1.0;
  d = normalize(vec3(d.x, max(d.y, 0.0), d.z));
  vec3 c = videosky_view(videosky_paraboloid_uv(d));
  int view = int(u_attenuation.z + 0.5);
  if (view == VIDEOSKY_VIEW_HDR) {
    c *= u_interp.w * below;          // exposure
    c = c / (1.0 + c);                // Reinhard
    c = pow(c, vec3(1.0 / 2.2));      // display gamma
  }
  out_color = vec4(c, 1.0);
#endif
}
