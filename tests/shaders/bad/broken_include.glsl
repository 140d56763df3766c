// An include with a type error on line 3: the check must name this file and line.
vec3 tint() {
  return 1.0 + vec2(0.0);
}
