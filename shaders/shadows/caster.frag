#version 450 core
// Depth only: the shadow map has no colour attachment.
void main() {}
