#version 450 core
// A visibility buffer's geometry pass, after pb_geometry/geomorph.vert or
// cbh/coarse.vert with PB_VISIBILITY: the pixel's draw record and triangle, nothing
// else (pipeline/visibility_interface.h); pipeline/visibility.glsl resolves them.
#include "pb_geometry/pb_interface.h"

layout(location = PB_OUT_RECORD) flat in uint v_record;
layout(location = 0) out uvec2 out_id;

void main() { out_id = uvec2(v_record, uint(gl_PrimitiveID)); }
