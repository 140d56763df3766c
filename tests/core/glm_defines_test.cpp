// An engine that configures GLM its own way (here: Vulkan/D3D depth in [0, 1],
// left-handed) includes the SDK's headers: their inline math must mean what it
// means in the SDK's own build, right-handed with OpenGL's depth in [-1, 1],
// because it calls GLM's explicit RH_NO functions. Compiled with
// GLM_FORCE_DEPTH_ZERO_TO_ONE and GLM_FORCE_LEFT_HANDED (tests/core/CMakeLists.txt);
// the expected values are the textbook OpenGL matrices, written out here.
#include <glm/glm.hpp>  // the engine's GLM first, under the engine's defines

#include <ictinus/core/camera.hpp>
#include <ictinus/shadows/light_fit.hpp>

#include <gtest/gtest.h>

#include <cmath>

#if !defined(GLM_FORCE_DEPTH_ZERO_TO_ONE) || !defined(GLM_FORCE_LEFT_HANDED)
#error "this test is meant to be compiled with the engine's GLM defines"
#endif

using namespace ictinus;

TEST(GlmDefines, CameraProjectionIsOpenGlsWhateverTheEnginesDefines) {
  Camera camera;
  camera.fov_y = 1.0f;
  camera.aspect = 2.0f;
  camera.z_near = 0.5f;
  camera.z_far = 50.0f;
  const mat4 p = camera.projection();
  const float f = 1.0f / std::tan(0.5f), n = camera.z_near, fa = camera.z_far;
  EXPECT_FLOAT_EQ(p[0][0], f / 2.0f);
  EXPECT_FLOAT_EQ(p[1][1], f);
  EXPECT_FLOAT_EQ(p[2][2], -(fa + n) / (fa - n));  // depth to [-1, 1]; [0, 1] gives -fa / (fa - n)
  EXPECT_FLOAT_EQ(p[2][3], -1.0f);                 // right-handed: the eye looks down -z
  EXPECT_FLOAT_EQ(p[3][2], -2.0f * fa * n / (fa - n));
  // The near and far planes land on OpenGL's clip depths.
  const vec4 near_point = p * vec4(0.0f, 0.0f, -n, 1.0f), far_point = p * vec4(0.0f, 0.0f, -fa, 1.0f);
  EXPECT_NEAR(near_point.z / near_point.w, -1.0f, 1e-5f);
  EXPECT_NEAR(far_point.z / far_point.w, 1.0f, 1e-5f);
}

TEST(GlmDefines, CameraViewIsRightHanded) {
  Camera camera;
  camera.eye = vec3(1.0f, 2.0f, 3.0f);
  camera.target = vec3(1.0f, 2.0f, -7.0f);  // 10 units ahead
  const vec4 ahead = camera.view() * vec4(camera.target, 1.0f);
  EXPECT_NEAR(ahead.z, -10.0f, 1e-5f);  // left-handed would give +10
  const vec4 right = camera.view() * vec4(camera.eye + vec3(1.0f, 0.0f, 0.0f), 1.0f);
  EXPECT_NEAR(right.x, 1.0f, 1e-5f);
}

TEST(GlmDefines, ShadowFitDepthIsOpenGls) {
  const Aabb scene{vec3(-1.0f), vec3(1.0f)};
  auto fit = shadows::fit_sun_to_bounds(scene, glm::normalize(vec3(0.3f, 1.0f, 0.2f)));
  ASSERT_TRUE(fit) << fit.error().message;
  // Every corner of the scene maps into the light's clip volume, depth in [-1, 1],
  // and the corners span most of that depth range (a [0, 1] map would squeeze
  // them into its upper half).
  float lo = 1e9f, hi = -1e9f;
  for (int i = 0; i < 8; ++i) {
    const vec3 corner((i & 1) ? 1.0f : -1.0f, (i & 2) ? 1.0f : -1.0f, (i & 4) ? 1.0f : -1.0f);
    const vec4 clip = fit->view_projection * vec4(corner, 1.0f);
    lo = std::min(lo, clip.z / clip.w);
    hi = std::max(hi, clip.z / clip.w);
  }
  EXPECT_GE(lo, -1.0f - 1e-4f);
  EXPECT_LE(hi, 1.0f + 1e-4f);
  EXPECT_LT(lo, -0.5f);
}
