// shadows_sample: sun shadows after the talk's slides "Shadow mapping" ..
// "Amortized computation": a shadow map fitted to the view with texel snapping,
// rotated Poisson PCF of 1, 4 or 16 taps, the 4-tap filter amortized through a
// reprojection cache, and a blur of shadow edges only. The built-in scene is a
// ground plane under a row of columns with a lintel; given a mesh, it stands on
// the ground in front of them.
//
//   shadows_sample [MESH] [--pcf 1|4|16] [--amortized] [--no-edge-blur]
//                  [--sun-elevation DEG] [--sun-azimuth DEG] [--debug-view shadow] [common options]
#include <app.hpp>
#include <cli.hpp>

#include "scene.hpp"

#include <ictinus/core/mesh.hpp>
#include <ictinus/core/mesh_io.hpp>
#include <ictinus/gl/gl.hpp>
#include <ictinus/gl/program.hpp>
#include <ictinus/shadows/gl_shadows.hpp>
#include <ictinus/shadows/light_fit.hpp>

#include <imgui.h>

#include <algorithm>
#include <string>
#include <vector>

using namespace ictinus;
using namespace ictinus::shadows_sample;

int main(int argc, char** argv) {
  samples::App app("shadows_sample",
                   "Sun shadows: rotated Poisson PCF, reprojection-cache amortization, selective edge blur.");
  app.set_debug_views({"shadow"});
  app.set_input_help("mesh standing on the ground (.ply .obj .off .gltf .glb); default: columns only",
                     /*required=*/false);
  int pcf = 16, map_size = 2048;
  bool amortized = false, no_edge_blur = false;
  float elevation = 30.0f, azimuth = 320.0f, radius = 2.5f;
  std::string fit_mode = "view";
  auto* pcf_option = app.cli()
                         .add_option("--pcf", pcf, "PCF taps per pixel and frame")
                         ->check(CLI::IsMember(std::vector<int>{1, 4, 16}))
                         ->capture_default_str();
  app.cli().add_flag("--amortized", amortized,
                     "4 taps a frame (a subset of the 16-tap disk in turn) through the reprojection cache");
  app.cli().add_flag("--no-edge-blur", no_edge_blur, "skip the selective blur of shadow edges");
  app.cli()
      .add_option("--sun-elevation", elevation, "sun above the horizon, degrees")
      ->check(cli::finite_range(0.5, 90.0))
      ->capture_default_str();
  app.cli()
      .add_option("--sun-azimuth", azimuth, "sun's compass angle from -z towards +x, degrees")
      ->capture_default_str()
      ->check(cli::finite_range(-360.0, 360.0));
  app.cli()
      .add_option("--shadow-map-size", map_size, "shadow map texels per side")
      ->check(CLI::Range(16, 16384))
      ->capture_default_str();
  app.cli()
      .add_option("--filter-radius", radius, "Poisson disk radius, shadow-map texels")
      ->check(cli::finite_range(0.01, 1000.0))
      ->capture_default_str();
  app.cli()
      .add_option("--fit", fit_mode, "fit the map to the view frustum (snapped) or to the whole scene")
      ->check(CLI::IsMember(std::vector<std::string>{"view", "scene"}))
      ->capture_default_str();
  if (auto exit = app.parse(argc, argv)) return *exit;
  if (amortized && pcf_option->count() > 0 && pcf != 4)
    return app.fail(make_error("--pcf " + std::to_string(pcf), "--amortized takes 4 taps a frame"));

  Geometry geometry;
  const Shape ground = geometry.add_ground(), cube = geometry.add_cube(), column = geometry.add_cylinder(32);
  Shape statue;
  const bool has_mesh = !app.options().input.empty();
  if (has_mesh) {
    auto mesh = load_mesh(app.options().input, app.mesh_load_options(), Reporter::stderr_reporter());
    if (!mesh) return app.fail(mesh.error());
    statue = geometry.add_mesh(*mesh);
  }
  // Six columns 3 m tall in a row along x, a lintel across their tops, all on a
  // 16 m square of ground; the mesh, fitted into a 1.8 m cube, in front of them.
  std::vector<Object> objects;
  const vec3 marble(0.85f, 0.84f, 0.80f);
  objects.push_back({&ground, place({0, 0, 0}, {8, 1, 8}), vec3(0.55f, 0.52f, 0.45f), 1});
  for (int k = 0; k < 6; ++k)
    objects.push_back({&column, place({-3.0f + 1.2f * float(k), 0, -1.0f}, {0.25f, 3.0f, 0.25f}), marble, 2 + k});
  objects.push_back({&cube, place({-3.4f, 3.0f, -1.35f}, {6.8f, 0.35f, 0.7f}), marble, 8});
  if (has_mesh) {
    const vec3 extent = statue.box.extent();
    const float fit = 1.8f / std::max({extent.x, extent.y, extent.z, 1e-6f});
    const vec3 offset =
        vec3(0.0f, 0.0f, 1.2f) - fit * vec3(statue.box.center().x, statue.box.min.y, statue.box.center().z);
    objects.push_back({&statue, place(offset, vec3(fit)), vec3(0.75f, 0.62f, 0.5f), 9});
  }
  Aabb scene, casters;
  for (const Object& o : objects) {
    const Aabb b = o.world_box();
    scene.expand(b);
    if (o.shape != &ground) casters.expand(b);
  }
  // Frame the columns (and mesh), not the whole ground.
  Aabb framed = casters;
  framed.expand(vec3(-4, 0, -3));
  framed.expand(vec3(4, 0, 3));
  if (auto started = app.start(Sphere::around(framed)); !started) return app.fail(started.error());
  geometry.upload();

  auto renderer = shadows::GlShadows::create(app.options().size, map_size);
  if (!renderer) return app.fail(renderer.error());
  shadows::ShadowSettings settings;
  settings.taps = amortized ? shadows::kAmortizedTaps : pcf;
  settings.amortized = amortized;
  settings.edge_blur = !no_edge_blur;
  settings.filter_radius_texels = radius;
  if (auto ok = renderer->set_settings(settings); !ok) return app.fail(ok.error());
  auto gbuffer = GBuffer::create(app.options().size);
  if (!gbuffer) return app.fail(gbuffer.error());
  const gl::ShaderStage scene_stages[] = {{GL_VERTEX_SHADER, "shadows/gbuffer.vert"},
                                          {GL_FRAGMENT_SHADER, "shadows/gbuffer.frag"}};
  auto scene_program = gl::Program::load(scene_stages);
  if (!scene_program) return app.fail(scene_program.error());
  const gl::ShaderStage composite_stages[] = {{GL_VERTEX_SHADER, "shadows/fullscreen.vert"},
                                              {GL_FRAGMENT_SHADER, "shadows/composite.frag"}};
  auto composite = gl::Program::load(composite_stages);
  if (!composite) return app.fail(composite.error());
  const gl::VertexArray empty_vao = gl::VertexArray::create();
  vec3 to_sun = shadows::sun_direction(elevation, azimuth);
  const bool shadow_view = app.options().debug_view == "shadow";
  const shadows::LightFitOptions fit_options{.resolution = map_size};
  shadows::PassTimes times;

  return app.run(
      [&](const samples::Frame& frame, samples::FrameStats& stats) {
        GLint target = 0;  // the app's render target, bound on entry
        glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &target);
        const Camera& camera = frame.camera;
        // The view slice: from the near plane to the farthest point of the scene. (The
        // inputs were checked: the sun by CLI ranges, the scene box is not empty.)
        auto fit = fit_mode == "view"
                       ? shadows::fit_sun_to_view(camera, camera.z_near, camera.z_far, to_sun, casters, fit_options)
                       : shadows::fit_sun_to_bounds(scene, to_sun, fit_options);
        if (!fit) fit = shadows::fit_sun_to_bounds(scene, to_sun, fit_options);
        std::uint64_t triangles = 0;
        renderer->render_map(*fit, [&](const mat4& light_view_projection) {
          triangles += geometry.draw(renderer->caster_program(), light_view_projection, objects);
        });
        gbuffer->begin();
        triangles += geometry.draw(*scene_program, camera.view_projection(), objects);
        renderer->resolve({gbuffer->depth.id(), gbuffer->normal.id(), camera.view_projection()}, *fit);

        glBindFramebuffer(GL_FRAMEBUFFER, GLuint(target));
        glViewport(0, 0, frame.size.x, frame.size.y);
        glDisable(GL_DEPTH_TEST);
        const GLuint textures[] = {gbuffer->depth.id(), gbuffer->normal.id(), renderer->shadow_texture(),
                                   gbuffer->albedo.id()};
        glBindTextures(SHADOWS_UNIT_DEPTH, 2, textures);
        glBindTextures(SHADOWS_UNIT_SHADOW, 1, &textures[2]);
        glBindTextures(SHADOWS_UNIT_ALBEDO, 1, &textures[3]);
        composite->set(SHADOWS_UNIFORM_COMPOSITE_TO_SUN, to_sun);
        composite->set(SHADOWS_UNIFORM_COMPOSITE_MODE, shadow_view ? 1 : 0);
        composite->use();
        glBindVertexArray(empty_vao.id());
        glDrawArrays(GL_TRIANGLES, 0, 3);

        times = renderer->times();
        auto ms = [](double v) { return v < 0.0 ? nlohmann::json(nullptr) : nlohmann::json(v); };
        stats.triangles = triangles;
        stats.draw_calls = 2 * objects.size() + (settings.edge_blur ? 4 : 2);  // + resolve, [mask, blur,] composite
        stats.fields = {{"shadow_map_ms", ms(times.shadow_map_ms)}, {"shadow_resolve_ms", ms(times.resolve_ms)},
                        {"edge_blur_ms", ms(times.edge_blur_ms)},   {"pcf_taps", settings.taps},
                        {"amortized", settings.amortized},          {"edge_blur", settings.edge_blur},
                        {"shadow_texel_m", fit->texel_world}};
      },
      [&] {  // windowed: the filter and the sun, live
        shadows::ShadowSettings changed = settings;
        ImGui::Checkbox("amortized 4-tap", &changed.amortized);
        if (!changed.amortized) {
          for (int taps : {1, 4, 16}) {
            ImGui::SameLine();
            ImGui::RadioButton(std::to_string(taps).c_str(), &changed.taps, taps);
          }
        }
        ImGui::Checkbox("edge blur", &changed.edge_blur);
        if (changed.amortized != settings.amortized || changed.taps != settings.taps ||
            changed.edge_blur != settings.edge_blur) {
          if (changed.amortized) changed.taps = shadows::kAmortizedTaps;
          if (renderer->set_settings(changed)) settings = changed;
        }
        const bool sun_moved = ImGui::SliderFloat("sun elevation", &elevation, 0.5f, 90.0f) |
                               ImGui::SliderFloat("sun azimuth", &azimuth, 0.0f, 360.0f);
        if (sun_moved) {
          to_sun = shadows::sun_direction(elevation, azimuth);
          renderer->reset_history();  // the cached factors are for the old sun
        }
        ImGui::Text("GPU ms: map %.2f  resolve %.2f  edge blur %.2f", times.shadow_map_ms, times.resolve_ms,
                    times.edge_blur_ms);
      });
}
