// Bindings and locations shared by ictinus::videosky_gl (C++) and shaders/videosky
// (GLSL): one list, so the two sides cannot drift. Plain #defines: valid in both.
// The uniform block's layout is VideoskyBlock in videosky.glsl, mirrored by
// GlSkyBlock in modules/videosky/gl/gl_player.cpp (static_assert on its size).
#ifndef ICTINUS_VIDEOSKY_INTERFACE_H
#define ICTINUS_VIDEOSKY_INTERFACE_H

#define VIDEOSKY_TEXTURE_FRAMES 0  // sampler2DArray, RGB8: the decoded frames (q)
#define VIDEOSKY_TEXTURE_FLOW 1    // sampler2DArray, RG16F: grid x grid flow, one layer per frame pair
#define VIDEOSKY_BLOCK 0           // uniform block binding of VideoskyBlock
#define VIDEOSKY_UNIFORM_INV_VIEW_PROJECTION 0
#define VIDEOSKY_UNIFORM_EYE 1
#define VIDEOSKY_UNIFORM_OUTPUT_SIZE 2  // paraboloid output: the target's size

// scene.vert / scene.frag: the sample's scene lit by the sky's SH and sun.
#define VIDEOSKY_ATTRIB_POSITION 0
#define VIDEOSKY_ATTRIB_NORMAL 1
#define VIDEOSKY_ATTRIB_ALBEDO 2
#define VIDEOSKY_BLOCK_IRRADIANCE 1  // ShCartesian of the irradiance SH
#define VIDEOSKY_UNIFORM_SCENE_VIEW_PROJECTION 0
#define VIDEOSKY_UNIFORM_SUN_DIRECTION 1
#define VIDEOSKY_UNIFORM_SUN_IRRADIANCE 2
#define VIDEOSKY_UNIFORM_EXPOSURE 3

// debug views (VideoskyBlock.attenuation.z)
#define VIDEOSKY_VIEW_HDR 0
#define VIDEOSKY_VIEW_FLOW 1
#define VIDEOSKY_VIEW_REDUCED 2

#endif
