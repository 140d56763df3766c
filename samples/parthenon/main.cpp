// parthenon_demo: every module together on the procedural Parthenon, after ATI's
// real-time Parthenon demo (Sander & Mitchell, SIGGRAPH 2006).
//
// One frame:
//   1. the video sky advances to the time of day (its decoder thread runs ahead); its
//      SH (sun removed) lights the ambient, its extracted sun the direct light;
//   2. the sun's shadow map: the whole scene's coarse buffer in one draw (CBH), fitted
//      to the scene and drawn again only when the sun turns by more than a texel;
//   3. the G-buffer: the CBH cut draws the far clusters; every other cluster draws
//      its streamed progressive buffer, geomorphed, through two-pass occlusion
//      culling (last frame's visible first, then what a depth pyramid of them does
//      not hide); albedo, normal, bent normal+AO;
//   4. shadows: PCF with a rotated Poisson disk, amortized through the reprojection
//      cache, edges blurred;
//   5. the sky, then the lighting pass: SH ambient at the bent normal x AO, the sun x
//      shadow x cloud shadow, haze toward the sky colour.
// The residency keeps the buffers the LOD bands want within the memory budgets, and
// automatic LOD control adjusts the bands to stay within them.
//
// Statues (a scan scripts/setup.sh fetches: the talk's instancing example draws dragons) stand on both
// pediments, and with --instances N more on the rock: one package, instanced, its
// lighting cross-faded in the lighting pass between a museum's (an HDR interior's SH
// and its brightest light) and the pediment's, as in the talk's "Fading in the sculptures".
//
// --brute-force is the baseline: every cluster at LOD 0 in one draw each, no culling,
// no streaming (everything uploaded at start), the same lighting and shadows.
#include "hud.hpp"
#include "lighting.hpp"
#include "options.hpp"
#include "prepare.hpp"
#include "renderers.hpp"

#include <app.hpp>
#include <cache.hpp>

#include <ictinus/gl/timer.hpp>
#include <ictinus/occlusion/gl_two_pass.hpp>
#include <ictinus/pipeline/gl_streamer.hpp>
#include <ictinus/scene/parthenon.hpp>
#include <ictinus/shadows/gl_shadows.hpp>
#include <ictinus/shadows/light_fit.hpp>
#include <ictinus/shlight/sh.hpp>
#include <ictinus/streaming/lod_control.hpp>
#include <ictinus/streaming/package.hpp>
#include <ictinus/videosky/gl_player.hpp>

#include "../../shaders/parthenon/parthenon_interface.h"

#include <imgui.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>

using namespace ictinus;
using namespace ictinus::parthenon;
namespace fs = std::filesystem;

int main(int argc, char** argv) {
  samples::App app(
      "parthenon_demo",
      "The full demo: the procedural Parthenon (15M triangles by default, generated and packed on first "
      "run, then cached) streamed as progressive buffers with geomorphs, the coarse buffer hierarchy, "
      "two-pass occlusion culling, a video sky over a summer day with SH ambient (bent normals, AO), the sun, "
      "amortized soft shadows, haze and cloud shadows.");
  app.set_input_help("a progressive-buffer package (.ipb) to show instead of the generated Parthenon", false);
  app.set_debug_views({"lod", "nodes", "albedo", "ao", "shadow", "hidden"});
  app.set_default_camera_path(flythrough());
  parthenon::DemoOptions o;
  parthenon::add_demo_options(app.cli(), o);
  if (auto exit = app.parse(argc, argv)) return *exit;
  o.scene_settings.textures = !o.no_textures;
  std::optional<float> fixed_hour;
  if (!o.time_of_day.empty()) {
    auto hour = parse_hour(o.time_of_day);
    if (!hour) return app.fail(hour.error());
    fixed_hour = *hour;
  }

  // The data: the given package, or the generated scene (made once); the day's sky.
  const Reporter reporter = Reporter::stderr_reporter(LogLevel::kInfo, /*progress=*/true);
  const fs::path cache = o.cache_option.empty() ? samples::cache_root() : fs::path(o.cache_option);
  fs::path package_path = app.options().input;
  if (package_path.empty()) {
    auto prepared = parthenon::prepare_scene(cache, o.scene_settings, reporter);
    if (!prepared) return app.fail(prepared.error());
    package_path = *prepared;
  }
  auto package = streaming::Package::open(package_path);
  if (!package) return app.fail(package.error());
  auto sky_path = parthenon::prepare_sky(cache, reporter);
  if (!sky_path) return app.fail(sky_path.error());
  const streaming::PackageInfo& info = package->info();

  const vec3 offsets[] = {vec3(0.0f)};  // the scene's one instance (the streamer's API takes many)
  Aabb world = info.bounds;
  // The generated rock stands in a dry plain at its foot; a package has none.
  const vec4 plain = app.options().input.empty() ? vec4(0.22f, 0.20f, 0.15f, info.bounds.min.y)
                                                 : vec4(0.0f, 0.0f, 0.0f, std::numeric_limits<float>::max());

  // The statues: the given mesh, else the data folder's dragon (with the generated scene only).
  const fs::path statue_mesh =
      o.statue_option.empty() ? samples::data_root() / "meshes/ChineseDragon-10kv.off" : fs::path(o.statue_option);
  const bool with_statues =
      !o.no_statues && app.options().input.empty() && (!o.statue_option.empty() || fs::exists(statue_mesh));
  if (o.instances > 0 && !with_statues)
    return app.fail(make_error(
        "--instances " + std::to_string(o.instances),
        o.no_statues ? "contradicts --no-statues"
        : !app.options().input.empty()
            ? "the statues stand on the generated scene, not on a package"
            : "needs the statue mesh " + statue_mesh.string() + ": run scripts/setup.sh or give --statue FILE"));
  std::optional<streaming::Package> statue_package;
  std::vector<vec3> statue_offsets;
  if (with_statues) {
    const std::vector<scene::StatueSpot> spots = scene::pediment_statue_spots(3);
    // As tall as the places allow: deeper than their floor, over the cornice's edge.
    const vec3 fit = spots.front().size * vec3(1.0f, 1.0f, 2.0f);
    auto prepared = parthenon::prepare_statue(cache, statue_mesh, fit, reporter);
    if (!prepared) return app.fail(prepared.error());
    auto opened = streaming::Package::open(*prepared);
    if (!opened) return app.fail(opened.error());
    statue_package.emplace(std::move(*opened));
    statue_offsets = parthenon::statue_offsets(spots, statue_package->info().bounds.extent(), o.instances,
                                               o.scene_settings.seed, reporter);
    for (const vec3& offset : statue_offsets) {
      world.expand(statue_package->info().bounds.min + offset);
      world.expand(statue_package->info().bounds.max + offset);
    }
  }
  auto museum = Museum::load(samples::data_root() / "skies/interior.exr");
  if (!museum) return app.fail(museum.error());
  if (auto started = app.start(Sphere::around(world)); !started) return app.fail(started.error());
  const ivec2 size = app.options().size;

  // The geometry: streamed (the demo) or all of LOD 0 resident (the baseline).
  pipeline::StreamerOptions options;
  options.residency.system_budget = std::uint64_t(o.system_mb * 1e6);
  options.residency.video_budget = std::uint64_t(o.video_mb * 1e6);
  options.residency.upload_budget = std::uint64_t(o.upload_mb * 1e6);
  options.fragment_shader = "parthenon/gbuffer.frag";
  options.textured = true;  // where the package has textures
  options.textured_fragment_shader = "parthenon/gbuffer_textured.frag";
  if (o.visibility_buffer) {
    options.visibility_tag = 1;  // the statues': 2
    options.resolve_shader = "parthenon/gbuffer_resolve.frag";
  }
  std::unique_ptr<pipeline::GlStreamer> streamer;
  BruteForce brute;
  // The coarse buffer of the baseline's shadow casters and of the
  // CBH cut with each draw in its node's colour, cbh/coarse.frag); the streamer has its own.
  std::optional<cbh::CoarseBuffer> coarse;
  std::optional<cbh::GlRenderer> casters, node_renderer;
  const bool coarse_views = app.options().debug_view == "nodes" || app.options().debug_view == "hidden";
  if (o.brute_force || coarse_views) {
    auto cb = pipeline::read_cbh(*package);
    if (!cb) return app.fail(cb.error());
    coarse.emplace(std::move(*cb));
  }
  if (coarse_views) {
    auto cr = cbh::GlRenderer::create(*coarse);
    if (!cr) return app.fail(cr.error());
    node_renderer.emplace(std::move(*cr));
  }
  if (o.brute_force) {
    reporter.info("parthenon_demo: --brute-force: uploading every cluster's buffers");
    if (auto made = BruteForce::create(brute, *package); !made) return app.fail(made.error());
    auto cr = cbh::GlRenderer::create(*coarse);  // casters only: depth
    if (!cr) return app.fail(cr.error());
    casters.emplace(std::move(*cr));
  } else {
    auto created = pipeline::GlStreamer::create(*package, options);
    if (!created) return app.fail(created.error());
    streamer = std::move(*created);
  }
  // Baked textures drawn at their texture LOD (else the procedural marble).
  const bool textured = streamer ? streamer->textured() : bool(brute.textured);
  // The statues' own residency, an eighth of the scene's budgets.
  Statues statues;
  if (statue_package) {
    pipeline::StreamerOptions statue_options = options;
    statue_options.residency.system_budget /= 8;
    statue_options.residency.video_budget /= 8;
    statue_options.residency.upload_budget /= 8;
    if (statue_options.visibility_tag != 0) statue_options.visibility_tag = 2;
    if (auto made = Statues::create(statues, *statue_package, statue_offsets, o.brute_force, statue_options); !made)
      return app.fail(made.error());
  }
  LodBands bands{.s = 0.5f, .lod_count = info.lod_count};
  bands.k = LodBands::min_k(info.max_cluster_radius, bands.s);
  streaming::LodController control({.system_budget = options.residency.system_budget,
                                    .video_budget = options.residency.video_budget,
                                    .target_ms = o.target_ms,
                                    .max_cluster_radius = info.max_cluster_radius},
                                   bands);
  // The screen's bound on the bands (--pixel-error) needs LOD 0's edge length.
  const float edge_length = streamer ? pipeline::lod0_edge_length(info, streamer->coarse_buffer()) : 0.0f;
  const auto screen_k = [&](const Camera& c) {
    return o.pixel_error > 0.0f ? LodBands::screen_k(edge_length, c.fov_y, size.y, o.pixel_error)
                                : streaming::LodControlOptions{}.max_k;
  };
  if (streamer && o.pixel_error > 0.0f)
    reporter.info("parthenon_demo: LOD 0's edges are about " + std::to_string(int(std::lround(edge_length * 1000.0f))) +
                  " mm; the bands end where each LOD's span " + std::to_string(o.pixel_error) + " pixels");

  cbh::Cut node_cut;

  auto opened_sky = videosky::GlPlayer::open(*sky_path);
  if (!opened_sky) return app.fail(opened_sky.error());
  videosky::GlPlayer& sky = **opened_sky;
  auto shadows = shadows::GlShadows::create(size, o.shadow_map);
  if (!shadows) return app.fail(shadows.error());
  shadows::ShadowSettings shadow_settings;
  shadow_settings.taps = shadows::kAmortizedTaps;
  shadow_settings.amortized = true;
  if (auto ok = shadows->set_settings(shadow_settings); !ok) return app.fail(ok.error());
  auto gbuffer = GBuffer::create(size);
  if (!gbuffer) return app.fail(gbuffer.error());
  // Two-pass occlusion culling of the fine clusters' parts (GlStreamer::drawn_parts):
  // part k of cluster c is culled as c * parts_per_cluster + k.
  std::uint32_t parts_per_cluster = 1;
  for (const auto& c : info.clusters)
    parts_per_cluster = std::max(parts_per_cluster, (c.lods[0].indices / 3 + pipeline::GlStreamer::kPartTriangles - 1) /
                                                        pipeline::GlStreamer::kPartTriangles);
  auto culler = occlusion::GlTwoPassCuller::create(size, info.clusters.size() * parts_per_cluster);
  if (!culler) return app.fail(culler.error());
  std::vector<std::uint32_t> parts;  // this frame's candidates
  std::vector<std::uint8_t> part_flags;
  std::vector<float> depth_readback(std::size_t(size.x) * std::size_t(size.y));
  auto lighting_pass = LightingPass::create();
  if (!lighting_pass) return app.fail(lighting_pass.error());

  float hour = fixed_hour.value_or(7.0f);
  // The debug view: --debug-view, then the HUD's choice (
  std::string view = app.options().debug_view;
  pipeline::StreamerFrameStats streamed;
  occlusion::TwoPassCounts culled;
  // A movement of more than 1 m in a frame (60 m/s at 60 Hz) is a cut: nothing on the
  // screen was there before, so the LOD bands may jump.
  constexpr float kCutDistance = 1.0f;
  vec3 last_eye(0.0f);  // the last frame's eye
  auto previous = std::chrono::steady_clock::now();
  const auto started = previous;
  // What the HUD and the --stats fields show of this frame (by reference: always current).
  const Hud shown{
      hour,   fixed_hour, o,       !statues.offsets.empty(), view, node_renderer.has_value(), streamer.get(), streamed,
      culled, bands,      textured};

  parthenon::LoadFailures failures;
  gl::PassTimer pass_timer;  // --pass-timer
  const auto pass_done = [&](const char* pass) {
    if (o.pass_timer) pass_timer.mark(pass);
  };
  const int rc = app.run(
      [&](const samples::Frame& frame, samples::FrameStats& stats) {
        GLint target = 0;  // the app's render target, bound on entry
        glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &target);
        if (o.pass_timer) pass_timer.begin();
        const Camera& camera = frame.camera;
        const auto now = std::chrono::steady_clock::now();
        const float frame_ms = std::chrono::duration<float, std::milli>(now - previous).count();
        const float seconds = std::chrono::duration<float>(now - previous).count();
        previous = now;

        // 1. The sky at the time of day.
        if (!fixed_hour) {
          if (frame.count > 1)
            hour = 7.0f + 11.5f * float(frame.index) / float(frame.count - 1);
          else if (o.day_speed > 0.0f)
            hour = std::fmod(hour - 6.0f + o.day_speed * seconds / 60.0f, 13.0f) + 6.0f;
        }
        sky.update(parthenon::DayClock::frame_at(hour),
                   std::chrono::milliseconds(frame.count > 0 ? 2000 : 0));  // headless: every frame exact
        const vec3 to_sun = sky.sun_direction();
        const bool sun_up = to_sun.y > 0.01f;

        // Streaming: the residency for this view, automatic LOD control.
        if (streamer) {
          const float max_k = screen_k(camera);
          control.set_max_k(max_k);
          if (!o.no_auto_lod && frame.index > 0) {
            // After a cut the bands move inside the screen's bound at once, not by the
            // controller's rate a frame: what they show was not on the screen before.
            // (Finer only by the controller: the memory bounds may not hold it.)
            if (glm::distance(camera.eye, last_eye) > kCutDistance && bands.k > max_k) control.jump_to_max_k();
            bands = control.update({.system_bytes = streamer->demand().system_bytes,
                                    .video_bytes = streamer->demand().video_bytes,
                                    .frame_ms = frame_ms});
          }
          last_eye = camera.eye;
          streamer->update(camera, bands, offsets);
        }
        statues.update(camera);
        pass_done("streaming");

        // 2. The shadow map: the whole scene's coarse buffer in one draw, each statue's in one more,
        // fitted to the whole scene (at this scene's size as fine as a fit to the view slice) and
        // so drawn once per sun direction: the casters are coarse buffers, resident for good. The
        // baseline draws it every frame.
        std::uint64_t triangles = 0, draw_calls = 0;
        int resolve_passes = 0;  // --visibility-buffer
        auto fit = shadows::fit_sun_to_bounds(world, sun_up ? to_sun : vec3(0, 1, 0), {.resolution = o.shadow_map});
        const bool shadowed = !o.no_shadows && sun_up && fit.ok();
        if (shadowed) {
          const auto draw_casters = [&](const mat4& light_view_projection) {
            streamer ? streamer->draw_casters(light_view_projection)
                     : void(casters->draw_casters(light_view_projection));
            ++draw_calls;
            draw_calls += statues.draw_casters(light_view_projection);
          };
          constexpr std::uint64_t kCastersVersion = 0;  // they never change
          o.brute_force ? shadows->render_map(*fit, draw_casters)
                        : void(shadows->update_map(*fit, kCastersVersion, draw_casters));
        }
        pass_done("shadow_map");

        // 3. The G-buffer.
        const bool visibility_buffer = !brute && o.visibility_buffer;
        gbuffer->begin(size, visibility_buffer);
        const bool lod_colors = view == "lod";
        if (brute) {
          const pb_geometry::DrawStats d = brute.draw(camera, bands, lod_colors);
          triangles += d.triangles;
          draw_calls += d.draw_calls;
        } else {
          streamed = {};
          streamer->begin_frame();
          const std::span<const std::uint32_t> fine =
              streamer->begin_instance(camera, bands, vec3(0.0f), to_sun, lod_colors, streamed);
          if (!o.no_occlusion) {
            // Two passes over the parts of the cut's fine clusters (the far ones were drawn
            // from the coarse buffer, occluders too): first those visible last frame, then,
            // each part's box tested against the depth pyramid of that, those visible now.
            parts.clear();
            for (std::uint32_t c : fine) {
              const auto count = static_cast<std::uint32_t>(streamer->drawn_parts(c).size());
              for (std::uint32_t k = 0; k < count; ++k) parts.push_back(c * parts_per_cluster + k);
            }
            const auto queue = [&](std::span<const std::uint32_t> ids) {  // in candidate order: by cluster
              for (std::size_t i = 0; i < ids.size();) {
                const std::uint32_t c = ids[i] / parts_per_cluster;
                part_flags.assign(streamer->drawn_parts(c).size(), 0);
                for (; i < ids.size() && ids[i] / parts_per_cluster == c; ++i)
                  part_flags[ids[i] % parts_per_cluster] = 1;
                streamer->queue_cluster(c, streamed, part_flags);
              }
            };
            queue(culler->first_pass(parts));
            streamer->flush(streamed);
            const auto bounds = [&](std::uint32_t id) {
              return streamer->drawn_parts(id / parts_per_cluster)[id % parts_per_cluster];
            };
            queue(culler->second_pass(gbuffer->depth.id(), camera.view_projection(), bounds));
            culled = culler->counts();
          } else {
            for (std::uint32_t c : fine) streamer->queue_cluster(c, streamed);
            culled = {.candidates = std::uint32_t(fine.size()), .first = std::uint32_t(fine.size())};
          }
          streamer->end_instance(streamed);
          streamer->end_frame(streamed);
          triangles += streamed.triangles;
          draw_calls += streamed.draw_calls;
        }

        statues.draw(camera, to_sun, lod_colors, triangles, draw_calls);
        failures.report(streamer.get(), statues.streamer.get());
        pass_done("gbuffer");
        if (visibility_buffer) {
          resolve_passes = gbuffer->resolve(size, camera, {streamer.get(), statues.streamer.get()});
          pass_done("resolve");
        }

        // 4. Shadows, resolved for the camera's pixels.
        if (shadowed)
          shadows->resolve({gbuffer->depth.id(), gbuffer->normal.id(), camera.view_projection()}, shadows->map_fit());
        pass_done("shadow_resolve");

        // 5. The lighting pass, then the sky where it shows: the lighting pass writes the
        // G-buffer's depth, so the sky at the far plane is not shaded under the scene.
        glBindFramebuffer(GL_FRAMEBUFFER, GLuint(target));
        glViewport(0, 0, size.x, size.y);
        glClearColor(0, 0, 0, 1);
        glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        const mat4 inverse_view_projection = glm::inverse(camera.view_projection());
        sky.bind();  // the cloud shadows read the sky
        const shlight::SH9Color radiance = sky.sh();
        const shlight::SH9Color irradiance = shlight::sh_irradiance_from_radiance(radiance);
        const vec3 sun_irradiance = sky.sun_irradiance();
        // The statues' cross-fade: to and fro twice along the path, every 20 s windowed.
        float fade = o.statue_fade;
        if (fade < 0.0f) {
          const float phase = frame.count > 1 ? 2.0f * float(frame.index) / float(frame.count - 1)
                                              : std::chrono::duration<float>(now - started).count() / 20.0f;
          fade = 0.5f - 0.5f * std::cos(2.0f * float(M_PI) * phase);
        }
        // The museum as bright as the pediment's light on average: the fade changes
        // the light's direction and colour, not the exposure.
        const float museum_scale = mean_irradiance(irradiance, sun_up ? sun_irradiance : vec3(0.0f)) / museum->mean;
        CompositeBlock lighting{
            .irradiance = shlight::sh_cartesian(irradiance),
            .radiance = shlight::sh_cartesian(radiance),
            .to_sun = vec4(to_sun, 0.0f),
            .sun_irradiance = vec4(sun_up ? sun_irradiance : vec3(0.0f), 0.0f),
            .switches = vec4(o.exposure, o.no_ao ? 0.0f : 1.0f, shadowed ? 1.0f : 0.0f, o.no_clouds ? 0.0f : 1.0f),
            .haze = vec4(o.no_haze ? 0.0f : 0.004f, 60.0f, parthenon::DayClock::kCloudHeight, 0.6f),
            .museum_irradiance = shlight::sh_cartesian(museum->irradiance * museum_scale),
            .museum_to_light = vec4(museum->to_light, 0.0f),
            .museum_light = vec4(museum->light * museum_scale, 0.0f),
            .statues = vec4(fade, 0.0f, 0.0f, 0.0f),
            .plain = plain};
        lighting_pass->draw(lighting,
                            {gbuffer->depth.id(), gbuffer->albedo.id(), gbuffer->normal.id(), gbuffer->bent.id(),
                             shadows->shadow_texture()},
                            inverse_view_projection, camera.eye,
                            lod_colors || view == "albedo" ? PARTHENON_MODE_ALBEDO
                            : view == "ao"                 ? PARTHENON_MODE_AO
                            : view == "shadow"             ? PARTHENON_MODE_SHADOW
                                                           : PARTHENON_MODE_LIT);
        sky.draw(inverse_view_projection, camera.eye, o.exposure);
        glDisable(GL_DEPTH_TEST);
        draw_calls += 2;
        pass_done("lighting");
        if (node_renderer && view == "nodes") {
          // Far clusters in their CBH node's colour; the nearer ones, which the demo
          // draws from their progressive buffers, as their coarsest LOD in grey.
          samples::clear_frame();
          glEnable(GL_DEPTH_TEST);
          cbh::select_cut(coarse->tree, camera.frustum(), bands, camera.eye, node_cut);
          node_renderer->draw(camera.view_projection(), node_cut.ranges,
                              {.to_light = samples::shoulder_light(camera), .node_colors = true});
          std::vector<cbh::DrawRange> fine;
          for (std::uint32_t c : node_cut.fine_clusters)
            fine.push_back({coarse->cluster_first_index[c], coarse->cluster_index_count[c], std::int32_t(c)});
          node_renderer->draw(camera.view_projection(), fine, {.to_light = samples::shoulder_light(camera)});
          stats.fields["cbh_draws"] = node_cut.ranges.size();
        }
        if (node_renderer && view == "hidden" && streamer) {
          // The clusters the occlusion culling hid whole (every part), as their coarsest LOD
          // seen through what hides them, each in a colour of its own.
          std::vector<std::uint8_t> shown_cluster(info.clusters.size(), 0), candidate(info.clusters.size(), 0);
          for (std::uint32_t id : culler->visibility().candidates()) {
            candidate[id / parts_per_cluster] = 1;
            shown_cluster[id / parts_per_cluster] |= culler->visibility().visible(id);
          }
          std::vector<cbh::DrawRange> hidden;
          for (std::uint32_t c = 0; c < info.clusters.size(); ++c)
            if (candidate[c] && !shown_cluster[c])
              hidden.push_back({coarse->cluster_first_index[c], coarse->cluster_index_count[c], std::int32_t(c)});
          glClear(GL_DEPTH_BUFFER_BIT);  // over the scene, in depth among themselves
          node_renderer->draw(camera.view_projection(), hidden,
                              {.to_light = samples::shoulder_light(camera), .node_colors = true});
        }

        if (o.pass_timer) {
          pass_done("debug_views");
          nlohmann::json passes = nlohmann::json::object();
          for (const auto& [pass, ms] : pass_timer.end()) passes[pass] = ms;
          stats.fields["pass_ms"] = std::move(passes);
        }
        stats.triangles = triangles;
        stats.draw_calls = draw_calls;
        if (visibility_buffer) stats.fields["resolve_passes"] = resolve_passes;
        stats.fields["time_of_day"] = clock_text(hour);
        stats.fields["sun_direction"] = {to_sun.x, to_sun.y, to_sun.z};
        const vec3 sky_e = shlight::sh_evaluate(irradiance, vec3(0, 1, 0));
        stats.fields["sun_irradiance"] = {sun_irradiance.x, sun_irradiance.y, sun_irradiance.z};
        stats.fields["sky_irradiance_up"] = {sky_e.x, sky_e.y, sky_e.z};
        stats.fields["brute_force"] = o.brute_force;
        stats.fields["textured"] = textured;
        stats.fields["statues"] = statues.offsets.size();
        stats.fields["statue_fade"] = fade;
        if (streamer) {
          streaming_fields(stats.fields, shown, options,
                           o.pixel_error > 0.0f ? std::optional<float>(screen_k(camera)) : std::nullopt);
        } else {
          stats.fields["video_bytes"] = brute.video_bytes();
        }
      },
      [&] {  // windowed: the time of day and a switch per module
        draw_hud(shown);
      },
      [&](const samples::Frame& frame) {  // a warm start, and with --settle every frame
        if (!streamer || !(frame.index == 0 || (o.settle && frame.count > 0))) return;
        if (frame.index == 0 && !o.no_auto_lod) {  // nothing drawn yet: start at the screen's bound
          control.set_max_k(screen_k(frame.camera));
          control.jump_to_max_k();
          bands = control.bands();
        }
        const double seconds = frame.index == 0 ? 120.0 : 10.0;
        const bool fits = streamer->prefill(frame.camera, bands, offsets, seconds);
        if ((!statues.prefill(frame.camera, seconds) || !fits) && frame.index == 0 &&
            failures.report(streamer.get(), statues.streamer.get()) == 0)
          std::fprintf(stderr, "parthenon_demo: warning: the first view's buffers do not all fit the budgets\n");
      },
      [&](const samples::Frame&, samples::FrameStats& stats) {  // after the frame's timers
        if (!app.writes_stats()) return;
        // Pixels where geometry was drawn (not the sky, not the plain around the rock).
        glGetTextureImage(gbuffer->depth.id(), 0, GL_DEPTH_COMPONENT, GL_FLOAT, GLsizei(depth_readback.size() * 4),
                          depth_readback.data());
        stats.fields["covered_pixels"] =
            std::count_if(depth_readback.begin(), depth_readback.end(), [](float d) { return d < 1.0f; });
      });
  return samples::streamed_exit_code("parthenon_demo", rc, failures.report(streamer.get(), statues.streamer.get()));
}
