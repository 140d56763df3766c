// One tier's public header, then the engine's own GLM: the header must compile
// alone and leave GLM as the engine configured it (v.r still names v.x).
#include TIER_HEADER

#include <glm/glm.hpp>

int main() {
  glm::vec4 v(1.0f, 2.0f, 3.0f, 4.0f);
  return v.r == 1.0f && v.a == 4.0f ? 0 : 1;
}
