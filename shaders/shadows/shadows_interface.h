// Locations shared by the shadows module, its sample and tests (C++) and
// shaders/shadows (GLSL): one list, so the two sides cannot drift. Plain
// #defines: valid in both.
#ifndef ICTINUS_SHADOWS_INTERFACE_H
#define ICTINUS_SHADOWS_INTERFACE_H

// caster.vert / gbuffer.vert: positions (and normals) of the caller's meshes.
#define SHADOWS_ATTRIB_POSITION 0
#define SHADOWS_ATTRIB_NORMAL 1
#define SHADOWS_UNIFORM_VIEW_PROJECTION 0  // light's (caster) or camera's (gbuffer)
#define SHADOWS_UNIFORM_MODEL 1
#define SHADOWS_UNIFORM_ALBEDO 2     // gbuffer.frag: linear albedo
#define SHADOWS_UNIFORM_OBJECT_ID 3  // gbuffer.frag: 0..255, written to the normal target's alpha

// resolve.frag: the shadow factor from the map, blended with the history.
#define SHADOWS_UNIFORM_INVERSE_VIEW_PROJECTION 0
#define SHADOWS_UNIFORM_PREVIOUS_VIEW_PROJECTION 1
#define SHADOWS_UNIFORM_LIGHT_VIEW_PROJECTION 2
#define SHADOWS_UNIFORM_LIGHT_ROTATION 3  // mat3: world -> light space directions
#define SHADOWS_UNIFORM_TAP_COUNT 4
#define SHADOWS_UNIFORM_TAP_FIRST 5       // first tap of this frame's subset
#define SHADOWS_UNIFORM_FILTER_RADIUS 6   // texels
#define SHADOWS_UNIFORM_MAP_SIZE 7        // texels per side
#define SHADOWS_UNIFORM_BIAS 8            // (constant_texels, slope_texels, max_slope)
#define SHADOWS_UNIFORM_TEXEL_TO_WINDOW 9 // texel_world / depth_range
#define SHADOWS_UNIFORM_TO_SUN 10
#define SHADOWS_UNIFORM_SUBSET 12         // amortized: this frame's subset of the 16-tap disk, 0..3
#define SHADOWS_UNIFORM_DEPTH_TOLERANCE 13
#define SHADOWS_UNIFORM_VIEW_PROJECTION_ROW3 14  // row 3 of the current view-projection: view depth = dot(row3, p)
#define SHADOWS_UNIFORM_NOISE_CELL 15     // world side of a rotation-noise cell, in light space (x, y)
#define SHADOWS_UNIFORM_TAPS 16           // vec2[16]: locations 16..31
#define SHADOWS_MAX_TAPS 16
#define SHADOWS_UNIFORM_PREVIOUS_INVERSE_VIEW_PROJECTION 32  // reprojection.hpp's PreviousCamera
#define SHADOWS_UNIFORM_PREVIOUS_EYE 33
#define SHADOWS_UNIFORM_PREVIOUS_ROW3 34

// Texture units.
#define SHADOWS_UNIT_DEPTH 0       // camera window depth
#define SHADOWS_UNIT_NORMAL 1      // world normal * 0.5 + 0.5 (rgb)
#define SHADOWS_UNIT_SHADOW_MAP 2  // sampler2DShadow
#define SHADOWS_UNIT_NOISE 3       // (cos, sin) per noise cell, tiled over light space
#define SHADOWS_UNIT_HISTORY 4     // resolve: the previous frame's (view depth, known subsets, 0, shadow); edge passes: this frame's
#define SHADOWS_UNIT_SHADOW 5      // composite.frag: the final factor
#define SHADOWS_UNIT_ALBEDO 6      // composite.frag
#define SHADOWS_UNIT_SUBSETS 7     // resolve: the previous frame's four subset results (< 0: unknown)

// edge_mask.frag / edge_blur.frag
#define SHADOWS_UNIFORM_EDGE_THRESHOLD 0
#define SHADOWS_UNIFORM_BLUR_DEPTH_TOLERANCE 1

// composite.frag (the sample's lighting)
#define SHADOWS_UNIFORM_COMPOSITE_TO_SUN 0
#define SHADOWS_UNIFORM_COMPOSITE_MODE 1  // 0: lit scene, 1: shadow factor as grey

// Outputs of resolve.frag.
#define SHADOWS_OUTPUT_HISTORY 0  // (view depth, known subsets, 0, shadow): the shadow in alpha, as the talk keeps it
#define SHADOWS_OUTPUT_FINAL 1    // the factor again, which the edge blur then overwrites at penumbra pixels
#define SHADOWS_OUTPUT_SUBSETS 2  // the four subset results of this frame (amortized)

#endif
