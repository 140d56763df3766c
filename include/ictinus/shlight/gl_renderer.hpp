// ictinus/shlight/gl_renderer.hpp: the talk's lighting in OpenGL 4.5
// (ictinus::shlight_gl, shaders/shlight/shade.* and sky.*):
//   ambient  = SH irradiance at the per-vertex bent normal x per-vertex AO
//              ("Ambient Lighting from Sky"; Cartesian evaluation, sh.glsl);
//   sun      = the extracted sun as a directional light on a normal perturbed by a
//              tiling bump detail texture ("Direct Lighting from the Sun"), dimmed by
//              cloud shadows: the sky texture looked up where the sun ray through
//              the point crosses a cloud layer, for far geometry ("Haze & Lighting
//              for Far Geometry");
//   haze     = far geometry blends toward the sky colour of the SH (the radiance SH
//              at the horizon in the view direction) by distance; the sky blends
//              toward it by closeness to the horizon;
//   fade     = two lighting conditions (SH + sun each) in one pass, mixed by one
//              weight ("Fading in the sculptures": drawn once, lit twice).
// Output: linear radiance x exposure, tone-mapped 1 - exp(-x), sRGB-encoded.
//
//   auto r = GlRenderer::create();                // current context
//   auto id = r->upload(mesh, bake);                   // positions, normals, AO, bent normals
//   r->set_skies(sky_a, sky_b);                         // latlong HDR (background, clouds)
//   each frame: r->draw_sky(camera, shading); r->draw(id, camera, model, shading);
#pragma once

#include <ictinus/shlight/shlight_blocks.h>
#include <ictinus/core/camera.hpp>
#include <ictinus/core/image.hpp>
#include <ictinus/core/mesh.hpp>
#include <ictinus/core/result.hpp>
#include <ictinus/gl/objects.hpp>
#include <ictinus/gl/program.hpp>
#include <ictinus/shlight/envmap.hpp>
#include <ictinus/shlight/lighting.hpp>
#include <ictinus/shlight/sh.hpp>

#include <filesystem>
#include <span>
#include <vector>

namespace ictinus::shlight {

// One lighting condition: the sky without its sun, and the sun.
struct LightingCondition {
  SH9Color sky;                          // radiance SH (sun removed)
  vec3 sun_direction{0.0f, 1.0f, 0.0f};  // unit, toward the sun
  vec3 sun_irradiance{0.0f};             // RGB, on a surface facing the sun

  static LightingCondition from(const SunExtraction& e) {
    return {e.sky_without_sun, e.sun.direction, e.sun.irradiance};
  }
};

enum class ShadeView { kLit, kAmbientOcclusion, kBentNormal, kIrradiance };

struct ShadeOptions {
  LightingCondition a, b;        // the two conditions
  float fade = 0.0f;             // 0: a only, 1: b only
  vec3 albedo{0.75f};            // linear
  float exposure = 1.0f;         // multiplies linear radiance before the tone map
  float haze_density = 0.0f;     // per world unit beyond haze_start (0: no haze)
  float haze_start = 0.0f;       // world units from the eye
  float horizon_haze = 0.0f;     // the sky blends toward the haze colour within this many radians of the horizon
  float cloud_height = 0.0f;     // world units above y = 0 (0: no cloud shadows)
  float cloud_strength = 0.7f;   // 0..1: how much a full cloud dims the sun
  float cloud_start = 0.0f;      // cloud shadows fade in from this distance to twice it ("far geometry")
  float detail_scale = 0.25f;    // world units per tile of the bump detail texture
  float detail_strength = 0.0f;  // bump height in tile units (0: no detail)
  ShadeView view = ShadeView::kLit;
};

// The std140 uniform block shade.frag and sky.frag read (lighting.glsl).
// The lighting block's layout is shlight_blocks.h's LightingBlock (shared with GLSL).
LightingBlock make_lighting_block(const ShadeOptions& options);

class GlRenderer {
 public:
  // Compiles the programs (from `shader_dirs`, default gl::default_shader_dirs()),
  // makes the bump detail texture. Needs a current context.
  static Result<GlRenderer> create(std::span<const std::filesystem::path> shader_dirs = {});

  // Uploads a mesh with its bake (same vertex count). Returns its id for draw().
  // Errors: sizes that do not match, an invalid mesh.
  Result<int> upload(const Mesh& mesh, const AoBake& bake, std::string_view subject = "mesh");

  // The latlong HDR skies of the two conditions (background and cloud shadows).
  // Errors: not 2:1 RGB(A), as validate_environment.
  Result<void> set_skies(const ImageF& sky_a, const ImageF& sky_b);

  // The background: the skies, mixed by fade, hazed toward the horizon. Draw first.
  void draw_sky(const Camera& camera, const ShadeOptions& options) const;
  // Draws mesh `id` with `model` (rigid with uniform scale).
  void draw(int id, const Camera& camera, const mat4& model, const ShadeOptions& options) const;
  std::size_t triangles(int id) const { return meshes_[id].index_count / 3; }

 private:
  struct GpuMesh {
    gl::VertexArray vao;
    gl::Buffer vertices, indices;
    GLsizei index_count = 0;
  };
  void bind_lighting(const ShadeOptions& options) const;

  gl::Program shade_, sky_;
  gl::Texture detail_, sky_a_, sky_b_;
  gl::Buffer lighting_;
  gl::VertexArray empty_;
  std::vector<GpuMesh> meshes_;
};

}  // namespace ictinus::shlight
