// ictinus/core/math.hpp: the SDK's vector math is GLM, as the engine configured
// it: no GLM define is forced here, so an engine's own glm::vec4 (v.r, swizzles)
// stays as it was whatever the include order. The SDK's inline code calls GLM's
// explicit conventions (lookAtRH, perspectiveRH_NO, orthoRH_NO: right-handed,
// depth range [-1, 1] as in OpenGL), so GLM_FORCE_DEPTH_ZERO_TO_ONE or
// GLM_FORCE_LEFT_HANDED in the engine changes none of its results. Adds the few
// constants everyone needs. Runtime header: GLM only.
#pragma once

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <cmath>

namespace ictinus {

using glm::ivec2;
using glm::mat3;
using glm::mat4;
using glm::uvec3;
using glm::vec2;
using glm::vec3;
using glm::vec4;

inline constexpr float kPi = 3.14159265358979323846f;

inline bool is_finite(const vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

}  // namespace ictinus
