#version 450 core
// videosky sample: Lambertian surfaces lit by the video sky, as the talk does: the
// frame's SH irradiance (ambient) plus the extracted sun as a directional light,
// exposed and tone-mapped like the sky (sky.frag).
#include "shlight/sh.glsl"
#include "videosky/videosky_interface.h"

layout(location = 0) in vec3 v_normal;
layout(location = 1) in vec3 v_albedo;
layout(std140, binding = VIDEOSKY_BLOCK_IRRADIANCE) uniform IrradianceBlock { ShCartesian u_irradiance; };
layout(location = VIDEOSKY_UNIFORM_SUN_DIRECTION) uniform vec3 u_sun_direction;
layout(location = VIDEOSKY_UNIFORM_SUN_IRRADIANCE) uniform vec3 u_sun_irradiance;
layout(location = VIDEOSKY_UNIFORM_EXPOSURE) uniform float u_exposure;

layout(location = 0) out vec4 out_color;

void main() {
  vec3 n = normalize(v_normal);
  vec3 e = max(sh_evaluate(u_irradiance, n), vec3(0.0)) + u_sun_irradiance * max(dot(n, u_sun_direction), 0.0);
  vec3 c = v_albedo * e / 3.14159265 * u_exposure;
  c = c / (1.0 + c);
  out_color = vec4(pow(c, vec3(1.0 / 2.2)), 1.0);
}
