// GlShadows on a real headless context (llvmpipe here), with the sample's
// scene code: shadows land where the analytic answer puts them, no acne on a lit
// plane at grazing sun, amortized 4-tap is the 16-tap result for a still camera
// and stays closer to it than plain 4-tap for a moving one, a disocclusion never
// reuses another surface's history, and the edge blur touches penumbra pixels only.
#include <ictinus/gl/context.hpp>
#include <ictinus/shadows/gl_shadows.hpp>
#include <ictinus/shadows/reprojection.hpp>

#include "../../samples/shadows/scene.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

using namespace ictinus;
using namespace ictinus::shadows;
using namespace ictinus::shadows_sample;

namespace {

constexpr ivec2 kSize{192, 192};

std::vector<float> read_red(GLuint texture, ivec2 size) {
  std::vector<float> v(std::size_t(size.x) * size.y);
  glGetTextureImage(texture, 0, GL_RED, GL_FLOAT, GLsizei(v.size() * sizeof(float)), v.data());
  return v;
}
std::vector<vec4> read_rgba(GLuint texture, ivec2 size) {
  std::vector<vec4> v(std::size_t(size.x) * size.y);
  glGetTextureImage(texture, 0, GL_RGBA, GL_FLOAT, GLsizei(v.size() * sizeof(vec4)), v.data());
  return v;
}
// The resolve's factor before the edge blur: the history's alpha.
std::vector<float> read_unblurred(GLuint history, ivec2 size) {
  const auto rgba = read_rgba(history, size);
  std::vector<float> v(rgba.size());
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = rgba[i].w;
  return v;
}
std::vector<float> read_depth(GLuint texture, ivec2 size) {
  std::vector<float> v(std::size_t(size.x) * size.y);
  glGetTextureImage(texture, 0, GL_DEPTH_COMPONENT, GL_FLOAT, GLsizei(v.size() * sizeof(float)), v.data());
  return v;
}

Camera camera_at(const vec3& eye, const vec3& target, const vec3& up = {0, 1, 0}) {
  Camera c;
  c.eye = eye;
  c.target = target;
  c.up = up;
  c.fov_y = glm::radians(50.0f);
  c.aspect = float(kSize.x) / float(kSize.y);
  c.z_near = 0.1f;
  c.z_far = 60.0f;
  return c;
}

class ShadowsGl : public ::testing::Test {
 protected:
  void SetUp() override {
    auto created = gl::Context::create({}, {});
    ASSERT_TRUE(created.ok()) << created.error().message;
    context_ = std::move(*created);
    auto gbuffer = GBuffer::create(kSize);
    ASSERT_TRUE(gbuffer.ok()) << gbuffer.error().message;
    gbuffer_.emplace(std::move(*gbuffer));
    const gl::ShaderStage stages[] = {{GL_VERTEX_SHADER, "shadows/gbuffer.vert"},
                                      {GL_FRAGMENT_SHADER, "shadows/gbuffer.frag"}};
    auto program = gl::Program::load(stages);
    ASSERT_TRUE(program.ok()) << program.error().message;
    scene_program_ = std::move(*program);
    ground_ = geometry_.add_ground();
    cube_ = geometry_.add_cube();
    column_ = geometry_.add_cylinder(32);
    geometry_.upload();
  }

  void make_renderer(int map_resolution, const ShadowSettings& settings) {
    auto r = GlShadows::create(kSize, map_resolution);
    ASSERT_TRUE(r.ok()) << r.error().message;
    renderer_.emplace(std::move(*r));
    auto ok = renderer_->set_settings(settings);
    ASSERT_TRUE(ok.ok()) << ok.error().message;
  }

  // One frame: map, G-buffer, resolve. The light is fitted to the scene's box.
  void frame(const Camera& camera, const vec3& to_sun) {
    Aabb box;
    for (const Object& o : objects_) box.expand(o.world_box());
    auto fit = fit_sun_to_bounds(box, to_sun, {.resolution = renderer_->shadow_map().resolution()});
    ASSERT_TRUE(fit.ok()) << fit.error().message;
    renderer_->render_map(
        *fit, [&](const mat4& light_vp) { geometry_.draw(renderer_->caster_program(), light_vp, objects_); });
    gbuffer_->begin();
    geometry_.draw(scene_program_, camera.view_projection(), objects_);
    renderer_->resolve({gbuffer_->depth.id(), gbuffer_->normal.id(), camera.view_projection()}, *fit);
  }

  std::unique_ptr<gl::Context> context_;
  std::optional<GBuffer> gbuffer_;
  gl::Program scene_program_;
  Geometry geometry_;
  Shape ground_, cube_, column_;
  std::vector<Object> objects_;
  std::optional<GlShadows> renderer_;
};

// A slab floating over the ground, the sun 45 degrees up towards +x: on the
// ground, a point is in shadow exactly when the ray towards the sun crosses the
// slab. Checked against that analytic answer away from the penumbra.
TEST_F(ShadowsGl, ShadowFallsWhereTheRayToTheSunIsBlocked) {
  objects_ = {{&ground_, place({0, 0, 0}, {4, 1, 4}), vec3(0.7f), 1},
              {&cube_, place({-0.5f, 1.0f, -0.5f}, {1.0f, 0.2f, 1.0f}), vec3(0.8f), 2}};
  make_renderer(1024, {.taps = 16, .edge_blur = false});
  const vec3 to_sun = glm::normalize(vec3(1, 1, 0));
  const Camera camera = camera_at({0, 7, 0.01f}, {0, 0, 0}, {0, 0, -1});
  frame(camera, to_sun);
  const auto shadow = read_unblurred(renderer_->history_texture(), kSize);
  const auto depth = read_depth(gbuffer_->depth.id(), kSize);
  const mat4 inv = glm::inverse(camera.view_projection());
  int inside = 0, outside = 0, wrong = 0;
  for (int y = 0; y < kSize.y; ++y)
    for (int x = 0; x < kSize.x; ++x) {
      const std::size_t i = std::size_t(y) * kSize.x + x;
      if (depth[i] >= 1.0f) continue;
      const vec3 p = world_from_depth(inv, (vec2(x, y) + 0.5f) / vec2(kSize), depth[i]);
      if (std::abs(p.y) > 1e-2f || std::abs(p.x) > 3.5f || std::abs(p.z) > 3.5f) continue;  // ground only
      // The ray p + t * (1, 1, 0) is inside the slab's height 1..1.2 for t in [1 - p.y, 1.2 - p.y]:
      // there its x runs over [p.x + 1, p.x + 1.2]; shadowed when that meets [-0.5, 0.5] and |z| < 0.5.
      const float margin = 0.08f;  // the filter's reach (2.5 texels of ~8 mm) and the slab's penumbra
      const bool in = p.x + 1.2f > -0.5f + margin && p.x + 1.0f < 0.5f - margin && std::abs(p.z) < 0.5f - margin;
      const bool out = p.x + 1.2f < -0.5f - margin || p.x + 1.0f > 0.5f + margin || std::abs(p.z) > 0.5f + margin;
      if (in) {
        ++inside;
        wrong += shadow[i] > 0.01f;
      } else if (out) {
        ++outside;
        wrong += shadow[i] < 0.99f;
      }
    }
  EXPECT_GT(inside, 200) << "the analytic shadow should cover part of the view";
  EXPECT_GT(outside, 2000);
  EXPECT_EQ(wrong, 0) << "of " << inside << " shadowed and " << outside << " lit ground pixels";
}

// No shimmer, in GL: the shadow maps of two cameras a fraction of a texel apart are
// the same picture shifted by whole texels (every caster silhouette rasterized onto
// the same texels), depths equal up to the near plane's offset. Without snapping the
// silhouettes land on different texels. (Snapping is exact up to float rounding,
// about 1e-5 texel: an edge that close to a texel centre can still flip. The ground
// reaches past the map, so the only edges are the columns'.)
TEST_F(ShadowsGl, SubTexelCameraMotionShiftsTheMapByWholeTexels) {
  objects_ = {{&ground_, place({0, 0, 0}, {40, 1, 40}), vec3(0.7f), 1}};
  for (int k = 0; k < 5; ++k)
    objects_.push_back(
        {&column_, place({-2.0f + float(k), 0, -0.5f * float(k % 2)}, {0.2f, 2.0f, 0.2f}), vec3(0.9f), 2 + k});
  constexpr int kMap = 256;
  make_renderer(kMap, {});
  Aabb casters;
  for (const Object& o : objects_) casters.expand(o.world_box());
  const vec3 to_sun = sun_direction(50.0f, 20.0f);
  auto map_of = [&](const Camera& camera, bool snap, LightFit& fit_out) {
    auto fit = fit_sun_to_view(camera, 0.5f, 12.0f, to_sun, casters, {.resolution = kMap, .snap = snap});
    EXPECT_TRUE(fit.ok());
    fit_out = *fit;
    renderer_->render_map(*fit, [&](const mat4& vp) { geometry_.draw(renderer_->caster_program(), vp, objects_); });
    return read_depth(renderer_->shadow_map().texture(), {kMap, kMap});
  };
  const Camera base = camera_at({0.3f, 3.0f, 5.0f}, {0, 0, 0});
  for (const bool snap : {true, false}) {
    LightFit fa, fb;
    const auto a = map_of(base, snap, fa);
    int mismatched = 0, compared = 0;
    for (int step = 1; step <= 3; ++step) {
      Camera moved = base;
      const vec3 move = vec3(0.31f, -0.12f, 0.23f) * (fa.texel_world * 0.45f * float(step));
      moved.eye += move;
      moved.target += move;
      const auto b = map_of(moved, snap, fb);
      const vec3 o = shadow_map_coordinates(fb, vec3(0)) - shadow_map_coordinates(fa, vec3(0));
      const ivec2 shift(std::lround(o.x), std::lround(o.y));
      // Depth in world units along the light, up to each map's own near plane.
      std::vector<float> offsets;
      for (int y = 8; y < kMap - 8; ++y)
        for (int x = 8; x < kMap - 8; ++x) {
          const float da = a[std::size_t(y) * kMap + x];
          const float db = b[std::size_t(y + shift.y) * kMap + x + shift.x];
          offsets.push_back(db * fb.depth_range - da * fa.depth_range);
        }
      std::vector<float> sorted = offsets;
      std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
      const float median = sorted[sorted.size() / 2];
      for (float d : offsets) mismatched += std::abs(d - median) > 0.02f;
      compared += int(offsets.size());
    }
    if (snap)
      EXPECT_EQ(mismatched, 0) << "of " << compared << " texels";
    else
      EXPECT_GT(mismatched, 50) << "without snapping, silhouettes should move across texels";
    std::printf("snap %d: %d of %d texels moved\n", int(snap), mismatched, compared);
  }
}

// A lit plane at grazing sun: everywhere the analytic answer is "lit" (it is the
// only object), so any pixel below 1 is acne. With the bias off it must appear
// (the detector is not blind).
TEST_F(ShadowsGl, NoAcneOnALitPlaneAtGrazingSun) {
  objects_ = {{&ground_, place({0, 0, 0}, {6, 1, 6}), vec3(0.7f), 1}};
  const Camera camera = camera_at({0.5f, 3.0f, 6.0f}, {0, 0, -1});
  for (int taps : {1, 4, 16})
    for (float elevation : {2.0f, 5.0f, 10.0f, 25.0f})
      for (float azimuth : {0.0f, 35.0f, 120.0f}) {
        make_renderer(1024, {.taps = taps, .edge_blur = false});
        frame(camera, sun_direction(elevation, azimuth));
        const auto shadow = read_unblurred(renderer_->history_texture(), kSize);
        int shadowed = 0;
        for (float s : shadow) shadowed += s < 0.999f;
        EXPECT_EQ(shadowed, 0) << taps << " taps, sun at " << elevation << " deg, azimuth " << azimuth;
      }
  ShadowSettings no_bias{.taps = 16, .edge_blur = false};
  no_bias.bias = {0.0f, 0.0f, 12.0f};
  make_renderer(1024, no_bias);
  frame(camera, sun_direction(10.0f, 35.0f));
  int acne = 0;
  for (float s : read_unblurred(renderer_->history_texture(), kSize)) acne += s < 0.9f;
  EXPECT_GT(acne, 100) << "with no bias at all, acne should appear";
}

// The scene of the amortization tests: columns under a lintel on the ground, lit
// from behind, with a coarse map so that penumbrae are many pixels wide and the
// kernels differ.
void columns_under_a_lintel(std::vector<Object>& objects, const Shape& ground, const Shape& column, const Shape& cube) {
  objects = {{&ground, place({0, 0, 0}, {5, 1, 5}), vec3(0.7f), 1}};
  for (int k = 0; k < 5; ++k)
    objects.push_back({&column, place({-2.4f + 1.2f * float(k), 0, -0.5f}, {0.25f, 2.5f, 0.25f}), vec3(0.9f), 2 + k});
  objects.push_back({&cube, place({-1.5f, 2.5f, -0.9f}, {3.0f, 0.3f, 0.8f}), vec3(0.8f), 10});
}

struct Difference {
  double plain = 0, amortized = 0;  // mean absolute difference to 16-tap over the covered pixels
  int penumbra = 0;
};

// Static camera: from its fourth frame on, amortized 4-tap (a subset a frame, the
// other three from the cache) is the 16-tap result, up to the cache's half floats.
TEST_F(ShadowsGl, AmortizedFourTapsAreTheSixteenTapResultFromTheFourthFrame) {
  columns_under_a_lintel(objects_, ground_, column_, cube_);
  const Camera camera = camera_at({1.0f, 4.0f, 5.5f}, {0, 0.5f, 0});
  const vec3 to_sun = sun_direction(40.0f, 200.0f);
  auto run = [&](const ShadowSettings& s, int frames) {
    make_renderer(256, s);
    for (int f = 0; f < frames; ++f) frame(camera, to_sun);
    return read_unblurred(renderer_->history_texture(), kSize);
  };
  const auto reference = run({.taps = 16, .edge_blur = false}, 1);
  const auto plain = run({.taps = 4, .edge_blur = false}, 1);
  const auto three = run({.amortized = true, .edge_blur = false}, 3);
  const auto amortized = run({.amortized = true, .edge_blur = false}, 4);
  const auto depth = read_depth(gbuffer_->depth.id(), kSize);
  double mad_plain = 0, mad_three = 0, mad_amortized = 0;
  int pixels = 0, penumbra = 0;
  for (std::size_t i = 0; i < reference.size(); ++i) {
    if (depth[i] >= 1.0f) continue;
    ++pixels;
    penumbra += reference[i] > 0.05f && reference[i] < 0.95f;
    mad_plain += std::abs(plain[i] - reference[i]);
    mad_three += std::abs(three[i] - reference[i]);
    mad_amortized += std::abs(amortized[i] - reference[i]);
  }
  mad_plain /= pixels;
  mad_three /= pixels;
  mad_amortized /= pixels;
  std::printf(
      "mean absolute difference to 16-tap: plain 4-tap %.5f, amortized after 3 frames %.5f, after 4 %.6f "
      "(%d pixels, %d penumbra)\n",
      mad_plain, mad_three, mad_amortized, pixels, penumbra);
  RecordProperty("mad_plain_4", std::to_string(mad_plain));
  RecordProperty("mad_amortized_4", std::to_string(mad_amortized));
  EXPECT_GT(penumbra, 500) << "the scene should have wide penumbrae";
  EXPECT_GT(mad_three, 10.0 * mad_amortized) << "three frames hold only three of the four subsets";
  EXPECT_LE(mad_amortized, 5e-4) << "half-float rounding only";
}

// A moving camera: turning around the scene by 3 degrees a frame (shadows_sample's
// headless turntable over 120 frames), and sliding sideways by about a fifth of a
// pixel a frame (under the half pixel that a nearest-pixel history rounds away, which
// smeared the shadows along the motion). After 24 frames, amortized 4-tap is closer
// to the 16-tap result at the last camera than plain 4-tap is.
TEST_F(ShadowsGl, AmortizedFourTapsStayCloserToSixteenTapsWhileTheCameraMoves) {
  columns_under_a_lintel(objects_, ground_, column_, cube_);
  const vec3 to_sun = sun_direction(40.0f, 200.0f);
  const std::function<Camera(int)> turn = [](int f) {
    const float a = glm::radians(3.0f * float(f));
    return camera_at({6.0f * std::sin(a) + 1.0f * std::cos(a), 4.0f, 6.0f * std::cos(a)}, {0, 0.5f, 0});
  };
  const std::function<Camera(int)> slide = [](int f) {
    const vec3 eye(1.0f + 0.0012f * float(f), 4.0f, 5.5f);
    return camera_at(eye, eye + vec3(-1.0f, -3.5f, -5.5f));
  };
  constexpr int kFrames = 24;
  for (const auto* path : {&turn, &slide}) {
    const Camera last = (*path)(kFrames - 1);
    auto still = [&](const ShadowSettings& s) {
      make_renderer(256, s);
      frame(last, to_sun);
      return read_unblurred(renderer_->history_texture(), kSize);
    };
    const auto reference = still({.taps = 16, .edge_blur = false});
    const auto plain = still({.taps = 4, .edge_blur = false});
    make_renderer(256, {.amortized = true, .edge_blur = false});
    for (int f = 0; f < kFrames; ++f) frame((*path)(f), to_sun);
    const auto amortized = read_unblurred(renderer_->history_texture(), kSize);
    const auto depth = read_depth(gbuffer_->depth.id(), kSize);
    Difference d;
    int pixels = 0;
    for (std::size_t i = 0; i < reference.size(); ++i) {
      if (depth[i] >= 1.0f) continue;
      ++pixels;
      d.penumbra += reference[i] > 0.05f && reference[i] < 0.95f;
      d.plain += std::abs(plain[i] - reference[i]);
      d.amortized += std::abs(amortized[i] - reference[i]);
    }
    d.plain /= pixels;
    d.amortized /= pixels;
    const char* name = path == &turn ? "turning" : "sliding";
    std::printf("%s camera, mean absolute difference to 16-tap: plain 4-tap %.5f, amortized 4-tap %.5f (%d penumbra)\n",
                name, d.plain, d.amortized, d.penumbra);
    EXPECT_GT(d.penumbra, 500) << name;
    EXPECT_LT(d.amortized, d.plain) << name;
  }
}

// update_map draws the casters only when its map does not hold them: once for a
// still sun, again when the sun turns by more than a texel's angle or the casters
// change; the map it keeps is the one a fresh draw makes, and resolve() with
// map_fit() shadows the scene as a redraw every frame does.
TEST_F(ShadowsGl, TheCachedMapIsDrawnOncePerSunDirection) {
  objects_ = {{&ground_, place({0, 0, 0}, {8, 1, 8}), vec3(0.7f), 1},
              {&cube_, place({-0.6f, 0.0f, -0.6f}, {1.2f, 1.5f, 1.2f}), vec3(0.8f), 2}};
  make_renderer(512, {.taps = 16, .edge_blur = false});
  Aabb box;
  for (const Object& o : objects_) box.expand(o.world_box());
  int draws = 0;
  const auto draw = [&](const mat4& vp) {
    ++draws;
    geometry_.draw(renderer_->caster_program(), vp, objects_);
  };
  const vec3 sun = sun_direction(45.0f, 30.0f);
  auto fit_for = [&](const vec3& to_sun) { return *fit_sun_to_bounds(box, to_sun, {.resolution = 512}); };
  const LightFit first = fit_for(sun);
  const float angle = texel_angle(first);
  const vec3 axis = glm::normalize(glm::cross(sun, vec3(0, 1, 0)));
  auto turned = [&](float by) { return vec3(glm::rotate(mat4(1.0f), by * angle, axis) * vec4(sun, 0.0f)); };
  EXPECT_TRUE(renderer_->update_map(first, 0, draw));
  EXPECT_FALSE(renderer_->update_map(first, 0, draw));
  EXPECT_FALSE(renderer_->update_map(fit_for(turned(0.5f)), 0, draw)) << "half a texel's angle: the map serves";
  EXPECT_EQ(renderer_->map_fit().to_sun, first.to_sun) << "the fit the map holds is the one it was drawn with";
  EXPECT_EQ(draws, 1);
  const auto cached = read_depth(renderer_->shadow_map().texture(), {512, 512});
  EXPECT_TRUE(renderer_->update_map(first, 1, draw)) << "the casters changed";
  EXPECT_EQ(read_depth(renderer_->shadow_map().texture(), {512, 512}), cached) << "a fresh draw makes the same map";
  EXPECT_TRUE(renderer_->update_map(fit_for(turned(2.0f)), 1, draw)) << "two texels' angle: drawn again";
  EXPECT_EQ(renderer_->map_fit().to_sun, fit_for(turned(2.0f)).to_sun);
  EXPECT_EQ(draws, 3);

  // Shadows from the kept map against a map drawn for the sun of each frame.
  const Camera camera = camera_at({3.0f, 3.0f, 4.0f}, {0, 0.5f, 0});
  auto resolved = [&](const LightFit& wanted, bool cache) {
    cache ? void(renderer_->update_map(wanted, 1, draw)) : renderer_->render_map(wanted, draw);
    gbuffer_->begin();
    geometry_.draw(scene_program_, camera.view_projection(), objects_);
    renderer_->resolve({gbuffer_->depth.id(), gbuffer_->normal.id(), camera.view_projection()}, renderer_->map_fit());
    return read_unblurred(renderer_->history_texture(), kSize);
  };
  renderer_->render_map(first, draw);
  const auto kept = resolved(fit_for(turned(0.9f)), true);
  const auto fresh = resolved(fit_for(turned(0.9f)), false);
  double difference = 0;
  for (std::size_t i = 0; i < kept.size(); ++i) difference += std::abs(kept[i] - fresh[i]);
  EXPECT_LT(difference / double(kept.size()), 1e-3) << "a map kept for a sun 0.9 texel's angle away";
}

// A camera sliding sideways past a floating box: ground behind it comes into view
// each frame. Ground truth from the object ids and depths read back: a pixel whose
// reprojected position last frame shows a different object (in its whole 3x3
// neighbourhood) is disoccluded, and must start a new history (count 1).
TEST_F(ShadowsGl, DisoccludedPixelsNeverCarryAnotherSurfacesHistory) {
  objects_ = {{&ground_, place({0, 0, 0}, {8, 1, 8}), vec3(0.7f), 1},
              {&cube_, place({-0.6f, 1.0f, -0.6f}, {1.2f, 1.2f, 1.2f}), vec3(0.8f), 2}};
  make_renderer(512, {.amortized = true, .edge_blur = false});
  const vec3 to_sun = sun_direction(50.0f, 60.0f);
  auto camera_frame = [&](int f) {
    const vec3 eye(-2.0f + 0.25f * float(f), 2.5f, 5.0f);
    return camera_at(eye, eye + vec3(0, -0.45f, -1));
  };
  std::vector<vec4> previous_normal;
  std::vector<float> previous_depth;
  Camera previous_camera = camera_frame(0);
  int disoccluded = 0, reused = 0, violations = 0;
  for (int f = 0; f < 8; ++f) {
    const Camera camera = camera_frame(f);
    frame(camera, to_sun);
    const auto history = read_rgba(renderer_->history_texture(), kSize);
    const auto normal = read_rgba(gbuffer_->normal.id(), kSize);
    const auto depth = read_depth(gbuffer_->depth.id(), kSize);
    if (f > 0) {
      const mat4 inv = glm::inverse(camera.view_projection());
      for (int y = 0; y < kSize.y; ++y)
        for (int x = 0; x < kSize.x; ++x) {
          const std::size_t i = std::size_t(y) * kSize.x + x;
          if (depth[i] >= 1.0f) continue;
          const int id = int(std::lround(normal[i].w * 255.0f));
          const vec3 p = world_from_depth(inv, (vec2(x, y) + 0.5f) / vec2(kSize), depth[i]);
          const vec4 clip = previous_camera.view_projection() * vec4(p, 1.0f);
          const ivec2 q(glm::floor((vec2(clip) / clip.w * 0.5f + 0.5f) * vec2(kSize)));
          bool same_surface_near = false;
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              const ivec2 n = q + ivec2(dx, dy);
              if (n.x < 0 || n.y < 0 || n.x >= kSize.x || n.y >= kSize.y) continue;
              const std::size_t j = std::size_t(n.y) * kSize.x + n.x;
              same_surface_near |= previous_depth[j] < 1.0f && int(std::lround(previous_normal[j].w * 255.0f)) == id;
            }
          const float count = history[i].y;
          if (!same_surface_near) {
            ++disoccluded;
            violations += count > 1.0f;
          } else {
            reused += count > 1.0f;
          }
        }
    }
    previous_normal = normal;
    previous_depth = depth;
    previous_camera = camera;
  }
  EXPECT_GT(disoccluded, 300) << "the camera path should uncover ground behind the box";
  EXPECT_GT(reused, 100000) << "pixels that stay on their surface should keep their history";
  EXPECT_EQ(violations, 0) << "disoccluded pixels carrying history";
}

// The resolve's GLSL reprojection (shaders/shadows/reprojection.glsl) against the
// CPU reference (reprojection.hpp) it mirrors: from the depths, normals and the
// previous history and subsets read back, the CPU predicts every pixel's stored view
// depth and how many subsets it knows; the shader must agree wherever the decision
// is not on a rounding edge.
TEST_F(ShadowsGl, ResolveShaderReprojectsLikeTheCpuReference) {
  objects_ = {{&ground_, place({0, 0, 0}, {8, 1, 8}), vec3(0.7f), 1},
              {&cube_, place({-0.6f, 0.0f, -0.6f}, {1.2f, 1.5f, 1.2f}), vec3(0.8f), 2},
              {&column_, place({1.5f, 0, 0.5f}, {0.3f, 2.0f, 0.3f}), vec3(0.9f), 3}};
  const ShadowSettings settings{.amortized = true, .edge_blur = false};
  make_renderer(512, settings);
  const vec3 to_sun = sun_direction(45.0f, 30.0f);
  auto camera_frame = [&](int f) {
    const float a = 0.12f * float(f);
    return camera_at(vec3(5.0f * std::sin(a), 2.5f + 0.1f * float(f), 5.0f * std::cos(a)), {0.2f * float(f), 0.3f, 0});
  };
  std::vector<vec4> previous_history, previous_subsets;
  Camera previous = camera_frame(0);
  int checked = 0, reused = 0, disagree = 0;
  for (int f = 0; f < 6; ++f) {
    const Camera camera = camera_frame(f);
    frame(camera, to_sun);
    const auto history = read_rgba(renderer_->history_texture(), kSize);
    const auto subsets = read_rgba(renderer_->subsets_texture(), kSize);
    const auto normals = read_rgba(gbuffer_->normal.id(), kSize);
    const auto depth = read_depth(gbuffer_->depth.id(), kSize);
    if (f > 0) {
      const mat4 inv = glm::inverse(camera.view_projection());
      const PreviousCamera previous_view = previous_camera(previous.view_projection());
      for (int y = 0; y < kSize.y; ++y)
        for (int x = 0; x < kSize.x; ++x) {
          const std::size_t i = std::size_t(y) * kSize.x + x;
          if (depth[i] >= 1.0f) {
            disagree += history[i].x != 0.0f;  // background: no history for anyone
            continue;
          }
          const vec3 p = world_from_depth(inv, (vec2(x, y) + 0.5f) / vec2(kSize), depth[i]);
          const vec3 n = glm::normalize(vec3(normals[i]) * 2.0f - 1.0f);
          const float view_depth = (camera.view_projection() * vec4(p, 1.0f)).w;
          const Reprojected r = reproject(previous.view_projection(), p);
          int expected_known = 1;
          bool borderline = false;
          if (r.on_screen) {
            const HistoryFootprint footprint = history_footprint(r.uv, kSize);
            SubsetGather gathered;
            for (int j = 0; j < 2; ++j)
              for (int k = 0; k < 2; ++k) {
                const ivec2 q = footprint_pixel(footprint, k, j, kSize);
                const std::size_t qi = std::size_t(q.y) * kSize.x + q.x;
                const float expected = plane_view_depth(previous_view, (vec2(q) + 0.5f) / vec2(kSize), p, n);
                const float slack =
                    std::abs(std::abs(previous_history[qi].x - expected) - settings.depth_tolerance * expected);
                borderline |= slack < 1e-3f * expected;
                if (history_matches(previous_history[qi].x, expected, settings.depth_tolerance))
                  gathered.add(previous_subsets[qi], footprint_weight(footprint, k, j));
              }
            for (int c = 0; c < 4; ++c) borderline |= std::abs(gathered.weight[c] - kMinFootprintWeight) < 1e-3f;
            expected_known = combine_subsets(gathered.result(), f % kAmortizedSubsets, 0.5f).known;
          } else {
            const vec2 edge = glm::min(glm::abs(r.uv), glm::abs(1.0f - r.uv));
            borderline |= glm::any(glm::lessThan(edge, vec2(1e-3f)));
          }
          disagree += std::abs(history[i].x - view_depth) > 1e-3f * view_depth;  // stored as half float
          if (borderline) continue;
          ++checked;
          reused += expected_known > 1;
          disagree += history[i].y != float(expected_known);
        }
    }
    previous_history = history;
    previous_subsets = subsets;
    previous = camera;
  }
  EXPECT_GT(checked, 80000);
  EXPECT_GT(reused, checked / 2) << "most pixels should reuse their history";
  EXPECT_LT(reused, checked) << "the camera path should also disocclude some pixels";
  EXPECT_EQ(disagree, 0);
}

// The edge blur changes only penumbra pixels (the mask, recomputed here on the CPU
// from the unblurred factor with the shader's rule) and leaves the rest bit for bit.
TEST_F(ShadowsGl, EdgeBlurTouchesOnlyPenumbraPixels) {
  objects_ = {{&ground_, place({0, 0, 0}, {5, 1, 5}), vec3(0.7f), 1},
              {&column_, place({0, 0, 0}, {0.3f, 2.0f, 0.3f}), vec3(0.9f), 2}};
  make_renderer(512, {.taps = 4, .edge_blur = true});
  frame(camera_at({1.0f, 3.5f, 4.5f}, {0, 0.3f, 0}), sun_direction(35.0f, 150.0f));
  const auto raw = read_unblurred(renderer_->history_texture(), kSize);
  const auto blurred = read_red(renderer_->shadow_texture(), kSize);
  const float threshold = renderer_->settings().edge_threshold;
  int masked = 0, changed = 0, changed_outside = 0;
  for (int y = 0; y < kSize.y; ++y)
    for (int x = 0; x < kSize.x; ++x) {
      const std::size_t i = std::size_t(y) * kSize.x + x;
      float lo = raw[i], hi = raw[i];
      for (const ivec2 o : {ivec2(2, 0), ivec2(-2, 0), ivec2(0, 2), ivec2(0, -2)}) {
        const ivec2 n = glm::clamp(ivec2(x, y) + o, ivec2(0), kSize - 1);
        lo = std::min(lo, raw[std::size_t(n.y) * kSize.x + n.x]);
        hi = std::max(hi, raw[std::size_t(n.y) * kSize.x + n.x]);
      }
      const bool mask = hi - lo > threshold;
      masked += mask;
      const bool differs = blurred[i] != raw[i];
      changed += differs;
      changed_outside += differs && !mask;
    }
  EXPECT_GT(masked, 200) << "the column's shadow edge should be masked";
  EXPECT_LT(masked, kSize.x * kSize.y / 4) << "selective: most pixels are not penumbra";
  EXPECT_GT(changed, 100) << "the blur should change penumbra pixels";
  EXPECT_EQ(changed_outside, 0);
}

TEST_F(ShadowsGl, BadSettingsAreOneClearError) {
  auto r = GlShadows::create(kSize, 8);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("resolution 8"), std::string::npos);
  auto ok = GlShadows::create({0, 10}, 512);
  EXPECT_FALSE(ok.ok());
  make_renderer(64, {});
  auto bad = renderer_->set_settings({.taps = 3});
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message, "pcf taps 3: expected 1, 4 or 16");
}

}  // namespace
