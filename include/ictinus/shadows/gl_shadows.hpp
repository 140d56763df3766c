// ictinus/shadows/gl_shadows.hpp: sun shadows in OpenGL 4.5, after the 2006
// talk's slides "Shadow mapping" .. "Amortized computation". Stages, per frame:
//
//   1. render_map(): the caller's casters into a depth-only shadow map from the
//      sun (LightFit from light_fit.hpp), through a draw callback, so any caster
//      path plugs in (the talk draws the CBH's coarse buffer in one call); or
//      update_map(), which draws only when the casters or the fit changed;
//   2. resolve(): a full-screen pass over the caller's depth and normal targets:
//      rotated Poisson PCF of 1, 4 or 16 taps (pcf.hpp), or amortized: 4 taps a
//      frame, combined with the other three subsets of the 16-tap disk through a
//      reprojection cache (reprojection.hpp; history ping-pong of view depth, known
//      subsets, the factor in alpha, and the four subsets' last results);
//   3. the selective edge blur: a mask pass sets the stencil at penumbra pixels,
//      then a stencil-tested bilateral blur runs at those pixels only.
//
// Each stage is timed on the GPU (gl::GpuTimer, results a few frames late, never
// waited for). Output: shadow_texture(), an R16F factor per pixel, 1 lit, 0 shadowed.
//
//   auto shadows = shadows::GlShadows::create({1280, 720}, 2048);
//   each frame:
//     auto fit = shadows::fit_sun_to_view(camera, near, far, to_sun, casters_box);
//     shadows->render_map(*fit, [&](const mat4& light_vp) { draw_casters(light_vp); });
//     ... draw the scene's depth + normals into your targets ...
//     shadows->resolve({depth_tex, normal_tex, camera.view_projection()}, *fit);
//     ... light with shadows->shadow_texture() ...
#pragma once

#include <ictinus/core/math.hpp>
#include <ictinus/core/result.hpp>
#include <ictinus/gl/objects.hpp>
#include <ictinus/gl/program.hpp>
#include <ictinus/gl/timer.hpp>
#include <ictinus/shadows/light_fit.hpp>
#include <ictinus/shadows/pcf.hpp>

#include <array>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <vector>

namespace ictinus::shadows {

// Draws the caller's casters with this light view-projection, into whatever
// framebuffer is bound (the shadow map's). The caller binds its own program and
// vertex arrays; caster_program() is a depth-only one that fits
// shaders/shadows/shadows_interface.h (position at location 0, model at 1).
using CasterCallback = std::function<void(const mat4& light_view_projection)>;

struct ShadowSettings {
  int taps = 16;           // 1, 4 or 16 when not amortized
  bool amortized = false;  // 4 taps a frame (a cycling subset of the 16-tap disk) through the reprojection cache
  bool edge_blur = true;
  float filter_radius_texels = 2.5f;  // the Poisson disk's radius in shadow-map texels
  DepthBias bias;
  float depth_tolerance = 0.01f;       // relative view-depth mismatch that rejects history (disocclusion)
  float edge_threshold = 0.02f;        // shadow-factor step that marks a penumbra pixel
  float blur_depth_tolerance = 0.02f;  // relative view-depth step the edge blur does not cross
};

// What resolve() reads: the camera's targets, the size given to create(), read
// with texelFetch (so their filtering does not matter; a depth texture's compare
// mode must be off).
struct ResolveInput {
  GLuint depth_texture = 0;   // window depth 0..1 (GL_DEPTH_COMPONENT*), 1 = no geometry
  GLuint normal_texture = 0;  // world unit normal as n * 0.5 + 0.5 in rgb (RGBA8 is enough)
  // A perspective camera's: its clip w is the view depth the cache compares.
  mat4 view_projection{1.0f};
};

// GPU milliseconds of each stage of the last frame measured (negative: none yet).
struct PassTimes {
  double shadow_map_ms = -1.0;
  double resolve_ms = -1.0;
  double edge_blur_ms = -1.0;
};

// A square depth texture with a comparison sampler (GL_LEQUAL, bilinear: each
// texture() is a 2x2 PCF), clamped to a border at the far plane (outside is lit).
class GlShadowMap {
 public:
  // Errors: a resolution outside 16..16384, an incomplete framebuffer.
  static Result<GlShadowMap> create(int resolution);
  int resolution() const { return resolution_; }
  GLuint texture() const { return depth_.id(); }
  // Clears the map, binds it with its viewport and calls `draw` with the fit's
  // view-projection. Leaves the map's framebuffer bound and depth test on.
  void render(const LightFit& fit, const CasterCallback& draw) const;

 private:
  gl::Texture depth_;
  gl::Handle<gl::detail::FramebufferTraits> framebuffer_;
  int resolution_ = 0;
};

class GlShadows {
 public:
  // Targets for a `size` screen (fixed: create another renderer to resize), a `map_resolution` shadow map, the programs
  // (from `shader_dirs`, default gl::default_shader_dirs()) and the noise texture.
  // Needs a current context. Errors: a size that is not positive, a bad map
  // resolution, a shader that does not compile.
  static Result<GlShadows> create(ivec2 size, int map_resolution,
                                  std::span<const std::filesystem::path> shader_dirs = {});

  // Errors: taps other than 1, 4 or 16; a non-positive radius or tolerance.
  Result<void> set_settings(const ShadowSettings& settings);
  const ShadowSettings& settings() const { return settings_; }

  // Stage 1. The fit's resolution must be the map's (else nothing is drawn).
  void render_map(const LightFit& fit, const CasterCallback& draw);
  // Stage 1, cached: draws only when the map does not hold these casters for this
  // fit already: when `casters_version` (the caller's count of changes to its
  // casters: a LOD or a residency that changed under the map) differs from the last
  // draw's, or the fit no longer serves (map_still_serves: another sphere, or the sun
  // turned by more than a texel's angle). A fit to the whole scene (fit_sun_to_bounds)
  // is then drawn once per sun direction. Returns whether it drew. Resolve with
  // map_fit(), the fit the map holds.
  bool update_map(const LightFit& fit, std::uint64_t casters_version, const CasterCallback& draw);
  // The fit of the map's last draw (render_map or update_map).
  const LightFit& map_fit() const { return map_fit_; }
  // Stages 2 and 3, with the fit given to render_map(). Binds its own framebuffers;
  // rebind yours afterwards. With settings().amortized the previous resolve's
  // view-projection and history are reused (reset_history() forgets them).
  void resolve(const ResolveInput& input, const LightFit& fit);
  // Drops the cache: call when the sun or the casters change at once (a cut, a
  // teleport of the sun); otherwise their old shadow is gone after four frames.
  void reset_history() { have_history_ = false; }

  GLuint shadow_texture() const { return final_.id(); }  // R16F: the factor after the edge blur
  // RGBA16F, the resolve's history of this frame: (view depth, subsets averaged (1..4;
  // 1 when not amortized), 0, factor before the blur); view depth 0 where there is no
  // geometry. View depths must stay below 65504 (half float).
  GLuint history_texture() const { return history_[current_].id(); }
  // RGBA16F, amortized: the last result of each tap subset at each pixel's surface
  // point (reprojection.hpp), kUnknownSubset where not known.
  GLuint subsets_texture() const { return subsets_[current_].id(); }
  const GlShadowMap& shadow_map() const { return map_; }
  const gl::Program& caster_program() const { return caster_; }
  ivec2 size() const { return size_; }
  std::uint32_t frames_resolved() const { return frame_; }

  // Collects the timers' results that have arrived (never waits).
  PassTimes times();

 private:
  GlShadows() = default;

  GlShadowMap map_;
  ivec2 size_{0};
  ShadowSettings settings_;
  gl::Program caster_, resolve_, resolve_amortized_, mask_, blur_;
  gl::Texture noise_;
  std::array<gl::Texture, 2> history_, subsets_;
  gl::Texture final_;
  gl::Handle<gl::detail::RenderbufferTraits> stencil_;
  std::array<gl::Handle<gl::detail::FramebufferTraits>, 2> resolve_fbo_;
  gl::Handle<gl::detail::FramebufferTraits> blur_fbo_;
  gl::VertexArray empty_vao_;
  gl::GpuTimer map_timer_, resolve_timer_, blur_timer_;
  PassTimes times_;
  std::vector<gl::GpuTimer::Sample> samples_;
  int current_ = 0;
  bool have_history_ = false;
  mat4 previous_view_projection_{1.0f};
  LightFit map_fit_;
  std::uint64_t map_casters_version_ = 0;
  bool map_drawn_ = false;
  std::uint32_t frame_ = 0;
};

}  // namespace ictinus::shadows
