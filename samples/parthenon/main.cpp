// parthenon_demo: every module together on the procedural Parthenon, after ATI's
// real-time Parthenon demo (Sander & Mitchell, SIGGRAPH 2006).
//
// One frame:
//   1. the video sky advances to the time of day (its decoder thread runs ahead); its
//      SH (sun removed) lights the ambient, its extracted sun the direct light;
//   2. the sun's shadow map: the whole scene's coarse buffer in one draw (CBH);
//   3. the G-buffer: the CBH cut draws the far clusters; every other cluster draws
//      its streamed progressive buffer, geomorphed, through per-cluster occlusion
//      queries (cheap probe boxes for the hidden ones); albedo, normal, bent normal+AO;
//   4. shadows: PCF with a per-pixel rotated Poisson disk, amortized through the
//      reprojection cache, edges blurred;
//   5. the sky, then the lighting pass: SH ambient at the bent normal x AO, the sun x
//      shadow x cloud shadow, haze toward the sky colour.
// The residency keeps the buffers the LOD bands want within the memory budgets, and
// automatic LOD control adjusts the bands to stay within them.
//
// Statues (a DATA.md scan: the talk's instancing example draws dragons) stand on both
// pediments, and with --instances N more on the rock: one package, instanced, its
// lighting cross-faded in the lighting pass between a museum's (an HDR interior's SH
// and its brightest light) and the pediment's, as in the talk's "Fading in the sculptures".
//
// --brute-force is the baseline: every cluster at LOD 0 in one draw each, no culling,
// no streaming (everything uploaded at start), the same lighting and shadows.
#include "prepare.hpp"

#include <app.hpp>
#include <cache.hpp>

#include <ictinus/core/image_io.hpp>
#include <ictinus/cbh/gl_renderer.hpp>
#include <ictinus/occlusion/gl_culler.hpp>
#include <ictinus/pb_geometry/gl_renderer.hpp>
#include <ictinus/pb_texture/gl_renderer.hpp>
#include <ictinus/scene/parthenon.hpp>
#include <ictinus/shadows/gl_shadows.hpp>
#include <ictinus/shadows/light_fit.hpp>
#include <ictinus/shlight/sh.hpp>
#include <ictinus/shlight/sun.hpp>
#include <ictinus/pipeline/gl_streamer.hpp>
#include <ictinus/streaming/lod_control.hpp>
#include <ictinus/streaming/package.hpp>
#include <ictinus/videosky/gl_player.hpp>

#include "../../shaders/parthenon/parthenon_interface.h"
#include <ictinus/pb_geometry/pb_interface.h>

#include <imgui.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>

using namespace ictinus;
namespace fs = std::filesystem;

namespace {

// The lighting pass's uniform block (shaders/parthenon/composite.frag, std140).
struct CompositeBlock {
  shlight::ShCartesian irradiance;
  shlight::ShCartesian radiance;
  vec4 to_sun;
  vec4 sun_irradiance;
  vec4 switches;                           // exposure, ambient occlusion, shadows, cloud shadows
  vec4 haze;                               // density, start, cloud height, cloud strength
  shlight::ShCartesian museum_irradiance;  // the statues' other lighting condition
  vec4 museum_to_light;
  vec4 museum_light;  // rgb irradiance of the museum's brightest light
  vec4 statues;       // x: the cross-fade, 0 museum .. 1 pediment
  vec4 plain;         // rgb albedo of the land around the rock, w its height (above every eye: none)
};
static_assert(sizeof(CompositeBlock) == 3 * 112 + 8 * 16, "CompositeBlock must match composite.frag");

// A lighting condition's mean irradiance over all normal directions (luminance):
// the SH's over the six axes, plus a quarter of the directional light's.
float mean_irradiance(const shlight::SH9Color& irradiance, const vec3& light) {
  const vec3 axes[] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  vec3 sum(0.0f);
  for (const vec3& a : axes) sum += glm::max(shlight::sh_evaluate(irradiance, a), vec3(0.0f)) / 6.0f;
  sum += 0.25f * light;
  return glm::dot(sum, vec3(0.2126f, 0.7152f, 0.0722f));
}

// The museum's lighting: an HDR interior's SH (its brightest light removed) and that
// light, as shlight::extract_sun finds them; or, without the file, an even grey.
struct Museum {
  shlight::SH9Color irradiance;
  vec3 to_light{0.0f, 1.0f, 0.0f};
  vec3 light{0.0f};
  float mean = 1.0f;

  static Result<Museum> load(const fs::path& exr) {
    Museum m;
    if (!fs::exists(exr)) {
      m.irradiance[0] = vec3(1.0f / shlight::kShY00);  // 1 in every direction: mean 1
      return m;
    }
    auto image = load_image_float(exr);
    if (!image) return image.error();
    auto lit = shlight::extract_sun(*image, {}, exr.string());
    if (!lit) return lit.error();
    m.irradiance = shlight::sh_irradiance_from_radiance(lit->sky_without_sun);
    m.to_light = lit->sun.direction;
    m.light = lit->sun.irradiance;
    m.mean = std::max(mean_irradiance(m.irradiance, m.light), 1e-6f);
    return m;
  }
};

// The baseline's renderer of a package: every cluster at LOD 0, one draw each, no
// culling; with the package's textures where it has them (all of LOD 0's, mip-mapped
// by the hardware: the reference the texture LOD approximates).
struct BruteForce {
  std::optional<pb_geometry::GlRenderer> plain;
  std::optional<pb_texture::TexturedRenderer> textured;

  static Result<void> create(BruteForce& b, const streaming::Package& package) {
    auto pm = package.read_all();
    if (!pm) return pm.error();
    if (package.info().has_textures) {
      auto textures = package.read_textures();
      if (!textures) return textures.error();
      auto renderer = pb_texture::TexturedRenderer::create(*pm, *textures, "parthenon/gbuffer_textured.frag");
      if (!renderer) return renderer.error();
      b.textured.emplace(std::move(*renderer));
      return {};
    }
    auto renderer =
        pb_geometry::GlRenderer::create(*pm, pb_geometry::ParentSource::kCoarseBuffer, "parthenon/gbuffer.frag");
    if (!renderer) return renderer.error();
    b.plain.emplace(std::move(*renderer));
    return {};
  }
  explicit operator bool() const { return plain || textured; }
  const gl::Program& program() const { return plain ? plain->program() : textured->program(); }
  // Into the G-buffer; `lod_colors` is the LOD view (untextured only: the textured one shows its albedo).
  pb_geometry::DrawStats draw(const Camera& camera, const LodBands& bands, bool lod_colors) const {
    if (textured)
      return textured->draw(
          camera,
          {.bands = bands, .force_lod = 0, .frustum_culling = false, .blend = pb_texture::TextureBlend::kHardware});
    pb_geometry::DrawOptions draw{.bands = bands, .force_lod = 0, .frustum_culling = false};
    draw.view = lod_colors ? pb_geometry::ViewMode::kLod : pb_geometry::ViewMode::kLit;
    return plain->draw(camera, draw);
  }
  std::uint64_t video_bytes() const {
    return plain ? plain->vertex_bytes() + plain->index_bytes()
                 : textured->vertex_bytes() + textured->index_bytes() + textured->texture_bytes();
  }
};

// The statues: one package at many places, streamed (the demo) or all of LOD 0
// resident (the baseline), in the G-buffer with the statue material.
struct Statues {
  std::vector<vec3> offsets;
  LodBands bands;
  std::unique_ptr<pipeline::GlStreamer> streamer;
  BruteForce brute;
  std::optional<cbh::CoarseBuffer> coarse;
  std::optional<cbh::GlRenderer> casters;

  static Result<void> create(Statues& s, const streaming::Package& package, std::vector<vec3> offsets, bool brute_force,
                             pipeline::StreamerOptions options) {
    s.offsets = std::move(offsets);
    const streaming::PackageInfo& info = package.info();
    s.bands = {.s = 0.5f, .lod_count = info.lod_count};
    s.bands.k = LodBands::min_k(info.max_cluster_radius, s.bands.s);
    if (brute_force) {
      if (auto made = BruteForce::create(s.brute, package); !made) return made.error();
      s.brute.program().set(PARTHENON_UNIFORM_MATERIAL, PARTHENON_MATERIAL_STATUE);
      auto cb = package.read_cbh();
      if (!cb) return cb.error();
      s.coarse.emplace(std::move(*cb));
      auto cr = cbh::GlRenderer::create(*s.coarse);  // casters only: depth
      if (!cr) return cr.error();
      s.casters.emplace(std::move(*cr));
      return {};
    }
    auto streamer = pipeline::GlStreamer::create(package, options);
    if (!streamer) return streamer.error();
    s.streamer = std::move(*streamer);
    s.streamer->for_each_program(
        [](const gl::Program& p) { p.set(PARTHENON_UNIFORM_MATERIAL, PARTHENON_MATERIAL_STATUE); });
    return {};
  }

  void update(const Camera& camera) {
    if (streamer) streamer->update(camera, bands, offsets);
  }
  bool prefill(const Camera& camera, double seconds) {
    return !streamer || streamer->prefill(camera, bands, offsets, seconds);
  }
  // Shadow casters: each statue's coarse buffer in one draw.
  std::uint64_t draw_casters(const mat4& light_view_projection) const {
    for (const vec3& offset : offsets) {
      const mat4 vp = light_view_projection * glm::translate(mat4(1.0f), offset);
      streamer ? streamer->draw_casters(vp) : void(casters->draw_casters(vp));
    }
    return offsets.size();
  }
  // Into the G-buffer; adds the triangles and draws.
  void draw(const Camera& camera, const vec3& to_sun, bool lod_colors, std::uint64_t& triangles,
            std::uint64_t& draw_calls) const {
    if (brute) {
      for (const vec3& offset : offsets) {
        Camera moved = camera;  // each instance in its own space: the eye moves, the geometry does not
        moved.eye -= offset;
        moved.target -= offset;
        const pb_geometry::DrawStats d = brute.draw(moved, bands, lod_colors);
        triangles += d.triangles;
        draw_calls += d.draw_calls;
      }
      return;
    }
    if (!streamer) return;  // no statues
    const pipeline::StreamerFrameStats d = streamer->draw(camera, bands, offsets, to_sun, lod_colors);
    triangles += d.triangles;
    draw_calls += d.draw_calls;
  }
};

struct GBuffer {
  gl::Texture albedo, normal, bent, depth;
  gl::Handle<gl::detail::FramebufferTraits> framebuffer;

  static Result<GBuffer> create(ivec2 size) {
    GBuffer g;
    g.albedo = gl::Texture::create_2d(GL_RGBA8, size.x, size.y);
    g.normal = gl::Texture::create_2d(GL_RGBA8, size.x, size.y);
    g.bent = gl::Texture::create_2d(GL_RGBA8, size.x, size.y);
    g.depth = gl::Texture::create_2d(GL_DEPTH_COMPONENT32F, size.x, size.y);
    GLuint id = 0;
    glCreateFramebuffers(1, &id);
    g.framebuffer = gl::Handle<gl::detail::FramebufferTraits>(id);
    glNamedFramebufferTexture(id, GL_COLOR_ATTACHMENT0 + PARTHENON_OUT_ALBEDO, g.albedo.id(), 0);
    glNamedFramebufferTexture(id, GL_COLOR_ATTACHMENT0 + PARTHENON_OUT_NORMAL, g.normal.id(), 0);
    glNamedFramebufferTexture(id, GL_COLOR_ATTACHMENT0 + PARTHENON_OUT_BENT, g.bent.id(), 0);
    glNamedFramebufferTexture(id, GL_DEPTH_ATTACHMENT, g.depth.id(), 0);
    const GLenum buffers[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2};
    glNamedFramebufferDrawBuffers(id, 3, buffers);
    if (glCheckNamedFramebufferStatus(id, GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      return make_error("g-buffer", "framebuffer incomplete");
    return g;
  }
  void begin(ivec2 size) const {
    glBindFramebuffer(GL_FRAMEBUFFER, framebuffer.id());
    glViewport(0, 0, size.x, size.y);
    glClearColor(0, 0, 0, 0);
    glClearDepth(1.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
  }
};

Result<float> parse_hour(const std::string& text) {
  int h = 0, m = 0;
  char extra = 0;
  if (std::sscanf(text.c_str(), "%d:%d%c", &h, &m, &extra) != 2 || h < 0 || h > 23 || m < 0 || m > 59)
    return make_error("--time-of-day " + text, "expected HH:MM, e.g. 09:30");
  const float hour = float(h) + float(m) / 60.0f;
  const float last = parthenon::DayClock::hour_at(parthenon::DayClock::kFrames - 1);
  if (hour < parthenon::DayClock::kFirstHour || hour > last)
    return make_error("--time-of-day " + text, "the day's sky runs from 06:00 to 19:00 (solar time)");
  return hour;
}

std::string clock_text(float hour) {
  char text[16];
  const int minutes = int(std::lround(hour * 60.0f));
  std::snprintf(text, sizeof text, "%02d:%02d", minutes / 60, minutes % 60);
  return text;
}

// LOD 0's mean edge length, estimated: the coarse buffer's surface area (simplification
// keeps the surface) over LOD 0's triangle count, as equilateral triangles.
float lod0_edge_length(const streaming::PackageInfo& info, const cbh::CoarseBuffer& coarse) {
  double area = 0.0;
  for (std::size_t i = 0; i + 2 < coarse.indices.size(); i += 3) {
    const vec3 a = coarse.vertices[coarse.indices[i]].position, b = coarse.vertices[coarse.indices[i + 1]].position,
               c = coarse.vertices[coarse.indices[i + 2]].position;
    area += 0.5 * double(glm::length(glm::cross(b - a, c - a)));
  }
  double triangles = 0.0;
  for (const streaming::ClusterInfo& c : info.clusters) triangles += double(c.lods.front().indices) / 3.0;
  return triangles > 0.0 ? float(std::sqrt(4.0 * area / (std::sqrt(3.0) * triangles))) : 0.0f;
}

// The scene's flythrough as the App's default camera path.
samples::CameraPath flythrough() {
  samples::CameraPath path;
  for (const scene::FlythroughKey& k : scene::parthenon_flythrough())
    path.keyframes.push_back({k.time, k.eye, k.target, k.fov_y_deg});
  return path;
}

}  // namespace

int main(int argc, char** argv) {
  samples::App app("parthenon_demo",
                   "The full demo: the procedural Parthenon (15M triangles by default, generated and packed on first "
                   "run, then cached) streamed as progressive buffers with geomorphs, the coarse buffer hierarchy, "
                   "occlusion queries, a video sky over a summer day with SH ambient (bent normals, AO), the sun, "
                   "amortized soft shadows, haze and cloud shadows.");
  app.set_input_help("a progressive-buffer package (.ipb) to show instead of the generated Parthenon", false);
  app.set_debug_views({"lod", "nodes", "albedo", "ao", "shadow", "probes"});
  app.set_default_camera_path(flythrough());
  parthenon::SceneSettings scene_settings;
  std::string time_of_day, cache_option;
  bool brute_force = false, no_shadows = false, no_occlusion = false, no_haze = false, no_clouds = false, no_ao = false,
       no_auto_lod = false, settle = false;
  int instances = 0, shadow_map = 2048, occlusion_min_triangles = 1024;
  std::string statue_option;
  bool no_statues = false;
  float statue_fade = -1.0f;
  double system_mb = 2048, video_mb = 1024, upload_mb = 64;
  float exposure = 6.0f, target_ms = 0.0f, day_speed = 0.0f;
  CLI::App& cli = app.cli();
  cli.add_option("--triangles", scene_settings.triangles, "triangles of the generated Parthenon (50000 .. 200000000)")
      ->default_val(scene_settings.triangles);
  cli.add_option("--seed", scene_settings.seed, "seed of the generated scene's weathering")
      ->default_val(scene_settings.seed);
  cli.add_option("--cluster-triangles", scene_settings.cluster_triangles,
                 "triangles per cluster of the generated scene's progressive buffers")
      ->default_val(scene_settings.cluster_triangles)
      ->check(CLI::Range(256, 65536));
  cli.add_option("--cluster-radius", scene_settings.cluster_radius,
                 "largest cluster radius of the generated scene (m): bounds the smallest safe LOD band")
      ->default_val(scene_settings.cluster_radius)
      ->check(CLI::Range(0.25f, 1000.0f));
  bool no_textures = false;
  cli.add_flag("--no-textures", no_textures,
               "the generated scene without baked textures: the marble procedural in the shader, no texture LOD");
  cli.add_option("--cache", cache_option,
                 "folder for the generated scene and sky (default: " + samples::cache_root().string() + ")");
  cli.add_option("--time-of-day", time_of_day,
                 "solar time HH:MM, 06:00 .. 19:00 (default: the day passes from 07:00 to 18:30 along the path)");
  cli.add_option("--day-speed", day_speed, "windowed: sky minutes per second (0: the slider only)");
  cli.add_flag("--brute-force", brute_force,
               "the baseline: every cluster at full detail, one draw each, no culling, no streaming");
  cli.add_option("--instances", instances,
                 "more statues on the rock beside the temple: one package instanced, residency shared (the talk's "
                 "instancing example: 1600)")
      ->check(CLI::Range(0, 8192));
  cli.add_option("--statue", statue_option,
                 "the statues' mesh (default: the data folder's ChineseDragon-10kv.off, when scripts/setup.sh fetched "
                 "it; else no statues)");
  cli.add_flag("--no-statues", no_statues, "no statues");
  cli.add_option("--statue-fade", statue_fade,
                 "the statues' lighting: 0 as in the museum, 1 as on the pediment (default: fading to and fro)")
      ->check(CLI::Range(0.0f, 1.0f));
  cli.add_option("--system-budget", system_mb, "system memory for streamed buffers, MB")->default_val(system_mb);
  cli.add_option("--video-budget", video_mb, "video memory for streamed buffers, MB")->default_val(video_mb);
  cli.add_option("--upload-budget", upload_mb, "uploads per frame, MB")->default_val(upload_mb);
  cli.add_option("--target-ms", target_ms, "automatic LOD control: a frame-time bound too (0: memory only)");
  float pixel_error = 2.0f;
  cli.add_option("--pixel-error", pixel_error,
                 "automatic LOD control: the bands grow no further than where LOD 0's edges (the package's mean) "
                 "span this many pixels; each coarser LOD's are twice as long, twice as far (0: memory and "
                 "frame time only)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cli.add_flag("--no-auto-lod", no_auto_lod, "fixed LOD bands (the smallest safe k)");
  cli.add_flag("--settle", settle,
               "headless: before each frame, wait (up to 10 s, not counted in the frame time) until every buffer "
               "the view wants is resident, as if the path were flown at an interactive frame rate");
  cli.add_option("--shadow-map", shadow_map, "shadow map texels per side")->default_val(shadow_map);
  cli.add_option("--exposure", exposure, "scale before tone mapping")->default_val(exposure);
  cli.add_flag("--no-shadows", no_shadows, "sun without shadows");
  cli.add_flag("--no-occlusion", no_occlusion, "no occlusion queries");
  cli.add_option("--occlusion-min-triangles", occlusion_min_triangles,
                 "occlusion queries only for clusters that draw at least this many triangles (a smaller one "
                 "costs less to draw than its probe box)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cli.add_flag("--no-haze", no_haze, "no haze");
  cli.add_flag("--no-clouds", no_clouds, "no cloud shadows");
  cli.add_flag("--no-ao", no_ao, "ambient from the plain normal, unoccluded");
  if (auto exit = app.parse(argc, argv)) return *exit;
  scene_settings.textures = !no_textures;
  std::optional<float> fixed_hour;
  if (!time_of_day.empty()) {
    auto hour = parse_hour(time_of_day);
    if (!hour) return app.fail(hour.error());
    fixed_hour = *hour;
  }

  // The data: the given package, or the generated scene (made once); the day's sky.
  const Reporter reporter = Reporter::stderr_reporter(LogLevel::kInfo, /*progress=*/true);
  const fs::path cache = cache_option.empty() ? samples::cache_root() : fs::path(cache_option);
  fs::path package_path = app.options().input;
  if (package_path.empty()) {
    auto prepared = parthenon::prepare_scene(cache, scene_settings, reporter);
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
      statue_option.empty() ? samples::data_root() / "meshes/ChineseDragon-10kv.off" : fs::path(statue_option);
  const bool with_statues =
      !no_statues && app.options().input.empty() && (!statue_option.empty() || fs::exists(statue_mesh));
  if (instances > 0 && !with_statues)
    return app.fail(make_error(
        "--instances " + std::to_string(instances),
        no_statues ? "contradicts --no-statues"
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
    statue_offsets = parthenon::statue_offsets(spots, statue_package->info().bounds.extent(), instances,
                                               scene_settings.seed, reporter);
    for (const vec3& o : statue_offsets) {
      world.expand(statue_package->info().bounds.min + o);
      world.expand(statue_package->info().bounds.max + o);
    }
  }
  auto museum = Museum::load(samples::data_root() / "skies/interior.exr");
  if (!museum) return app.fail(museum.error());
  if (auto started = app.start(Sphere::around(world)); !started) return app.fail(started.error());
  const ivec2 size = app.options().size;

  // The geometry: streamed (the demo) or all of LOD 0 resident (the baseline).
  pipeline::StreamerOptions options;
  options.residency.system_budget = std::uint64_t(system_mb * 1e6);
  options.residency.video_budget = std::uint64_t(video_mb * 1e6);
  options.residency.upload_budget = std::uint64_t(upload_mb * 1e6);
  options.fragment_shader = "parthenon/gbuffer.frag";
  options.textured = true;  // where the package has textures
  options.textured_fragment_shader = "parthenon/gbuffer_textured.frag";
  std::unique_ptr<pipeline::GlStreamer> streamer;
  BruteForce brute;
  // The coarse buffer of the baseline's shadow casters and of the "nodes" view (the
  // CBH cut with each draw in its node's colour, cbh/coarse.frag); the streamer has its own.
  std::optional<cbh::CoarseBuffer> coarse;
  std::optional<cbh::GlRenderer> casters, node_renderer;
  if (brute_force || app.options().debug_view == "nodes") {
    auto cb = package->read_cbh();
    if (!cb) return app.fail(cb.error());
    coarse.emplace(std::move(*cb));
  }
  if (app.options().debug_view == "nodes") {
    auto cr = cbh::GlRenderer::create(*coarse);
    if (!cr) return app.fail(cr.error());
    node_renderer.emplace(std::move(*cr));
  }
  if (brute_force) {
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
    if (auto made = Statues::create(statues, *statue_package, statue_offsets, brute_force, statue_options); !made)
      return app.fail(made.error());
  }
  LodBands bands{.s = 0.5f, .lod_count = info.lod_count};
  bands.k = LodBands::min_k(info.max_cluster_radius, bands.s);
  streaming::LodController control({.system_budget = options.residency.system_budget,
                                    .video_budget = options.residency.video_budget,
                                    .target_ms = target_ms,
                                    .max_cluster_radius = info.max_cluster_radius},
                                   bands);
  // The screen's bound on the bands (--pixel-error) needs LOD 0's edge length.
  const float edge_length = streamer ? lod0_edge_length(info, streamer->coarse_buffer()) : 0.0f;
  const auto screen_k = [&](const Camera& c) {
    return pixel_error > 0.0f ? streaming::screen_max_k(edge_length, c.fov_y, size.y, pixel_error)
                              : streaming::LodControlOptions{}.max_k;
  };
  if (streamer && pixel_error > 0.0f)
    reporter.info("parthenon_demo: LOD 0's edges are about " + std::to_string(int(std::lround(edge_length * 1000.0f))) +
                  " mm; the bands end where each LOD's span " + std::to_string(pixel_error) + " pixels");

  // Occlusion queries per cluster of the scene.
  std::vector<occlusion::ClusterInput> boxes;
  for (std::uint32_t c = 0; c < info.clusters.size(); ++c) {
    const Sphere& s = info.clusters[c].bounds;
    boxes.push_back({c, Aabb{s.center - vec3(s.radius), s.center + vec3(s.radius)}});
  }
  cbh::Cut node_cut;

  auto culler = occlusion::GlCuller::create(boxes);
  if (!culler) return app.fail(culler.error());
  // A movement of more than 1 m in a frame (60 m/s at 60 Hz) is a cut: no query result
  // holds, and nothing on the screen was there before, so nothing can pop.
  constexpr float kCutDistance = 1.0f;
  culler->set_options(
      {.probe_margin = 0.05f, .motion_margin = 1.0f, .cut_distance = kCutDistance, .probe_visible = true});
  std::vector<std::uint8_t> candidates(info.clusters.size(), 0);

  auto opened_sky = videosky::GlSkyPlayer::open(*sky_path);
  if (!opened_sky) return app.fail(opened_sky.error());
  videosky::GlSkyPlayer& sky = **opened_sky;
  auto shadows = shadows::ShadowRenderer::create(size, shadow_map);
  if (!shadows) return app.fail(shadows.error());
  shadows::ShadowSettings shadow_settings;
  shadow_settings.taps = shadows::kAmortizedTaps;
  shadow_settings.amortized = true;
  if (auto ok = shadows->set_settings(shadow_settings); !ok) return app.fail(ok.error());
  auto gbuffer = GBuffer::create(size);
  if (!gbuffer) return app.fail(gbuffer.error());
  const gl::ShaderStage composite_stages[] = {{GL_VERTEX_SHADER, "shadows/fullscreen.vert"},
                                              {GL_FRAGMENT_SHADER, "parthenon/composite.frag"}};
  auto composite = gl::Program::load(composite_stages);
  if (!composite) return app.fail(composite.error());
  const std::array<std::byte, sizeof(CompositeBlock)> zeros{};
  const gl::Buffer block = gl::Buffer::create(zeros, GL_DYNAMIC_STORAGE_BIT);
  const gl::VertexArray empty_vao = gl::VertexArray::create();

  float hour = fixed_hour.value_or(7.0f);
  // The debug view: --debug-view, then the HUD's choice ("nodes" needs its renderer from the start).
  std::string view = app.options().debug_view;
  pipeline::StreamerFrameStats streamed;
  occlusion::FrameReport culled;
  std::uint32_t occlusion_candidates = 0, occlusion_hidden = 0;
  vec3 last_eye(0.0f);  // the last frame's eye: a cut moves it more than kCutDistance
  auto previous = std::chrono::steady_clock::now();
  const auto started = previous;

  return app.run(
      [&](const samples::Frame& frame, samples::FrameStats& stats) {
        GLint target = 0;  // the app's render target, bound on entry
        glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &target);
        const Camera& camera = frame.camera;
        const auto now = std::chrono::steady_clock::now();
        const float frame_ms = std::chrono::duration<float, std::milli>(now - previous).count();
        const float seconds = std::chrono::duration<float>(now - previous).count();
        previous = now;

        // 1. The sky at the time of day.
        if (!fixed_hour) {
          if (frame.count > 1)
            hour = 7.0f + 11.5f * float(frame.index) / float(frame.count - 1);
          else if (day_speed > 0.0f)
            hour = std::fmod(hour - 6.0f + day_speed * seconds / 60.0f, 13.0f) + 6.0f;
        }
        sky.update(parthenon::DayClock::frame_at(hour),
                   std::chrono::milliseconds(frame.count > 0 ? 2000 : 0));  // headless: every frame exact
        const vec3 to_sun = sky.sun_direction();
        const bool sun_up = to_sun.y > 0.01f;

        // Streaming: the residency for this view, automatic LOD control.
        if (streamer) {
          const float max_k = screen_k(camera);
          control.set_max_k(max_k);
          if (!no_auto_lod && frame.index > 0) {
            // After a cut the bands move inside the screen's bound at once, not by the
            // controller's rate a frame: what they show was not on the screen before.
            // (Finer only by the controller: the memory bounds may not hold it.)
            if (glm::distance(camera.eye, last_eye) > kCutDistance && bands.k > max_k)
              control.jump_to_max_k();
            bands = control.update({.system_bytes = streamer->demand().system_bytes,
                                    .video_bytes = streamer->demand().video_bytes,
                                    .frame_ms = frame_ms});
          }
          last_eye = camera.eye;
          streamer->update(camera, bands, offsets);
        }
        statues.update(camera);

        // 2. The shadow map: the whole scene's coarse buffer in one draw, each statue's in one more.
        std::uint64_t triangles = 0, draw_calls = 0;
        const float slice_far = std::min(camera.z_far, 250.0f);
        auto fit = shadows::fit_sun_to_view(camera, camera.z_near, slice_far, sun_up ? to_sun : vec3(0, 1, 0), world,
                                            {.resolution = shadow_map});
        const bool shadowed = !no_shadows && sun_up && fit.ok();
        if (shadowed) {
          shadows->render_map(*fit, [&](const mat4& light_view_projection) {
            streamer ? streamer->draw_casters(light_view_projection)
                     : void(casters->draw_casters(light_view_projection));
            ++draw_calls;
            draw_calls += statues.draw_casters(light_view_projection);
          });
        }

        // 3. The G-buffer.
        gbuffer->begin(size);
        const bool lod_colors = view == "lod";
        if (brute) {
          const pb_geometry::DrawStats d = brute.draw(camera, bands, lod_colors);
          triangles += d.triangles;
          draw_calls += d.draw_calls;
        } else {
          streamed = {};
          culled = {};
          occlusion_candidates = 0;
          streamer->begin_frame();
          const std::span<const std::uint32_t> fine =
              streamer->begin_instance(camera, bands, vec3(0.0f), to_sun, lod_colors, streamed);
          if (!no_occlusion) {
            // The cut's fine clusters go through the occlusion queries; the far ones
            // were drawn from the coarse buffer (not candidates: they come back visible).
            // A cluster too light to pay for its probe box is drawn unculled (and before
            // the probes: an occluder too). A draw inside a query is drawn at once, the
            // others go into the streamer's multi-draws, flushed before the probes.
            for (std::uint32_t c : fine) {
              const int lod = bands.cluster_lod(info.clusters[c].bounds, camera.eye);
              if (info.clusters[c].lods[std::size_t(lod)].indices / 3 >= std::uint32_t(occlusion_min_triangles)) {
                candidates[c] = 1;
                ++occlusion_candidates;
              } else {
                streamer->queue_cluster(c, streamed);
              }
            }
            culled = culler->render(
                camera,
                [&](std::uint32_t c, bool queried) {
                  queried ? streamer->draw_cluster(c, streamed) : streamer->queue_cluster(c, streamed);
                },
                candidates, [&] { streamer->flush(streamed); });
            for (std::uint32_t c : fine) candidates[c] = 0;
          } else {
            for (std::uint32_t c : fine) streamer->queue_cluster(c, streamed);
          }
          streamer->end_instance(streamed);
          streamer->end_frame(streamed);
          triangles += streamed.triangles;
          draw_calls += streamed.draw_calls + culled.probes_drawn;
          // Candidates in the frustum not drawn: their probe said hidden (or its result is late).
          occlusion_hidden = occlusion_candidates - culled.plan.outside - culled.plan.full;
        }

        statues.draw(camera, to_sun, lod_colors, triangles, draw_calls);

        // 4. Shadows, resolved for the camera's pixels.
        if (shadowed) shadows->resolve({gbuffer->depth.id(), gbuffer->normal.id(), camera.view_projection()}, *fit);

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
        float fade = statue_fade;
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
            .switches = vec4(exposure, no_ao ? 0.0f : 1.0f, shadowed ? 1.0f : 0.0f, no_clouds ? 0.0f : 1.0f),
            .haze = vec4(no_haze ? 0.0f : 0.004f, 60.0f, parthenon::DayClock::kCloudHeight, 0.6f),
            .museum_irradiance = shlight::sh_cartesian(museum->irradiance * museum_scale),
            .museum_to_light = vec4(museum->to_light, 0.0f),
            .museum_light = vec4(museum->light * museum_scale, 0.0f),
            .statues = vec4(fade, 0.0f, 0.0f, 0.0f),
            .plain = plain};
        glNamedBufferSubData(block.id(), 0, sizeof lighting, &lighting);
        glBindBufferBase(GL_UNIFORM_BUFFER, PARTHENON_BLOCK_LIGHTING, block.id());
        const GLuint textures[] = {gbuffer->depth.id(), gbuffer->albedo.id(), gbuffer->normal.id(), gbuffer->bent.id(),
                                   shadows->shadow_texture()};
        glBindTextures(PARTHENON_UNIT_DEPTH, 5, textures);
        composite->set(PARTHENON_UNIFORM_INVERSE_VIEW_PROJECTION, inverse_view_projection);
        composite->set(PARTHENON_UNIFORM_EYE, camera.eye);
        composite->set(PARTHENON_UNIFORM_MODE, lod_colors || view == "albedo" ? PARTHENON_MODE_ALBEDO
                                               : view == "ao"                 ? PARTHENON_MODE_AO
                                               : view == "shadow"             ? PARTHENON_MODE_SHADOW
                                                                              : PARTHENON_MODE_LIT);
        composite->use();
        glBindVertexArray(empty_vao.id());
        glEnable(GL_DEPTH_TEST);
        glDepthFunc(GL_ALWAYS);
        glDrawArrays(GL_TRIANGLES, 0, 3);
        glDepthFunc(GL_LESS);
        sky.draw(inverse_view_projection, camera.eye, exposure);
        glDisable(GL_DEPTH_TEST);
        draw_calls += 2;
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
        if (view == "probes" && streamer) {
          // The probes of the clusters the queries hid, seen through what hides them.
          culler->draw_debug_boxes(camera.view_projection(), vec4(0.0f), vec4(1.0f, 0.3f, 0.1f, 1.0f));
        }

        stats.triangles = triangles;
        stats.draw_calls = draw_calls;
        stats.fields["time_of_day"] = clock_text(hour);
        stats.fields["sun_direction"] = {to_sun.x, to_sun.y, to_sun.z};
        const vec3 sky_e = shlight::sh_evaluate(irradiance, vec3(0, 1, 0));
        stats.fields["sun_irradiance"] = {sun_irradiance.x, sun_irradiance.y, sun_irradiance.z};
        stats.fields["sky_irradiance_up"] = {sky_e.x, sky_e.y, sky_e.z};
        stats.fields["brute_force"] = brute_force;
        stats.fields["textured"] = textured;
        stats.fields["statues"] = statues.offsets.size();
        stats.fields["statue_fade"] = fade;
        if (streamer) {
          const streaming::ResidencyStats& r = streamed.residency;
          stats.fields["system_bytes"] = r.system_bytes;
          stats.fields["video_bytes"] = r.video_bytes;
          stats.fields["video_page_bytes"] = streamer->page_bytes();
          stats.fields["system_budget"] = options.residency.system_budget;
          stats.fields["video_budget"] = options.residency.video_budget;
          stats.fields["unavailable"] = r.unavailable;
          stats.fields["uploads"] = r.uploads;
          stats.fields["load_errors"] = streamed.load_errors;
          stats.fields["clusters_via_cbh"] = streamed.clusters_via_cbh;
          stats.fields["clusters_streamed"] = streamed.clusters_streamed;
          stats.fields["occlusion_probes"] = culled.probes_drawn;
          stats.fields["occlusion_candidates"] = occlusion_candidates;
          // Candidates in the frustum not drawn: their probe said hidden (or its result is late).
          stats.fields["occlusion_hidden"] = occlusion_hidden;
          stats.fields["occlusion_results_late"] = culled.results_late;
          stats.fields["occlusion_probe_margin"] = culled.probe_margin;
          stats.fields["occlusion_results_dropped"] = culled.results_dropped;
          stats.fields["lod_k"] = bands.k;
          if (pixel_error > 0.0f) stats.fields["lod_max_k"] = screen_k(camera);
          stats.fields["lod_s"] = bands.s;
        } else {
          stats.fields["video_bytes"] = brute.video_bytes();
        }
      },
      [&] {  // windowed: the time of day and a switch per module
        ImGui::SliderFloat("time of day", &hour, 6.0f, 19.0f, clock_text(hour).c_str());
        if (!fixed_hour) ImGui::SliderFloat("sky minutes / s", &day_speed, 0.0f, 60.0f);
        fixed_hour = hour;  // the slider owns the clock once the window is up
        ImGui::SliderFloat("exposure", &exposure, 0.5f, 30.0f, "%.1f", ImGuiSliderFlags_Logarithmic);
        if (!statues.offsets.empty()) {
          bool fading = statue_fade < 0.0f;
          ImGui::Checkbox("statues fade", &fading);
          if (!fading) {
            statue_fade = std::max(statue_fade, 0.0f);
            ImGui::SameLine();
            ImGui::SliderFloat("museum .. pediment", &statue_fade, 0.0f, 1.0f);
          } else {
            statue_fade = -1.0f;
          }
        }
        bool shadows_on = !no_shadows, occlusion_on = !no_occlusion, haze_on = !no_haze, clouds_on = !no_clouds,
             ao_on = !no_ao, auto_lod = !no_auto_lod;
        ImGui::Checkbox("shadows", &shadows_on);
        ImGui::SameLine();
        ImGui::Checkbox("occlusion", &occlusion_on);
        ImGui::SameLine();
        ImGui::Checkbox("AO", &ao_on);
        ImGui::Checkbox("haze", &haze_on);
        ImGui::SameLine();
        ImGui::Checkbox("clouds", &clouds_on);
        ImGui::SameLine();
        ImGui::Checkbox("auto LOD", &auto_lod);
        no_shadows = !shadows_on, no_occlusion = !occlusion_on, no_haze = !haze_on, no_clouds = !clouds_on;
        no_ao = !ao_on, no_auto_lod = !auto_lod;
        // The view: lit, or a debug view (the LOD colours among them).
        static const char* const kViews[] = {"", "lod", "albedo", "ao", "shadow", "probes", "nodes"};
        static const char* const kViewNames[] = {"lit", "LOD colours", "albedo", "AO", "shadow", "probes", "CBH nodes"};
        const int view_count = node_renderer ? 7 : 6;
        int chosen = 0;
        for (int i = 0; i < view_count; ++i)
          if (view == kViews[i]) chosen = i;
        if (ImGui::Combo("view", &chosen, kViewNames, view_count)) view = kViews[chosen];
        if (streamer) {
          const streaming::ResidencyStats& r = streamed.residency;
          ImGui::Text("system %.0f / %.0f MB, video %.0f / %.0f MB", double(r.system_bytes) / 1e6, system_mb,
                      double(r.video_bytes) / 1e6, video_mb);
          ImGui::Text("clusters: %u streamed, %u from the CBH; %u unavailable", streamed.clusters_streamed,
                      streamed.clusters_via_cbh, r.unavailable);
          ImGui::Text("occlusion: %u probes, %u hidden", culled.probes_drawn, occlusion_hidden);
          ImGui::Text("k %.2f  s %.2f  %s", double(bands.k), double(bands.s),
                      textured ? "textured (texture LOD)" : "procedural marble");
        }
      },
      [&](const samples::Frame& frame) {  // a warm start, and with --settle every frame
        if (!streamer || !(frame.index == 0 || (settle && frame.count > 0))) return;
        if (frame.index == 0 && !no_auto_lod) {  // nothing drawn yet: start at the screen's bound
          control.set_max_k(screen_k(frame.camera));
          control.jump_to_max_k();
          bands = control.bands();
        }
        const double seconds = frame.index == 0 ? 120.0 : 10.0;
        const bool fits = streamer->prefill(frame.camera, bands, offsets, seconds);
        if (!statues.prefill(frame.camera, seconds) || !fits) {
          if (frame.index == 0)
            std::fprintf(stderr, "parthenon_demo: warning: the first view's buffers do not all fit the budgets\n");
        }
      });
}
