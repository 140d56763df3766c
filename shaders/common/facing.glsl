// World-space facing of a triangle, for the backfaces debug views.
//
// gl_FrontFacing is decided after vertices are snapped to the raster's subpixel
// grid, so a triangle seen nearly edge-on at a silhouette can flip and show as a
// "back face" on a perfectly closed mesh. Deciding facing from the unsnapped
// world-space corners, and drawing back faces in a second pass, pushed back by a
// slope-scaled polygon offset, that only wins where it is strictly nearer than
// every front face (not where the two meet at a silhouette and their depths
// round the wrong way), leaves magenta exactly where the surface has a crack or
// a hole.
#ifndef ICTINUS_FACING_GLSL
#define ICTINUS_FACING_GLSL

// 1 when the triangle (a, b, c), counter-clockwise = front, faces away from `eye`.
int world_back_facing(vec3 a, vec3 b, vec3 c, vec3 eye) {
  return dot(cross(b - a, c - a), eye - a) < 0.0 ? 1 : 0;
}

#endif
