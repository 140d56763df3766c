#version 450 core
// Depth only (GlRenderer::draw_casters): a shadow map has no colour attachment, and
// the fragment shader of the colour passes would sample textures for nothing.
void main() {}
