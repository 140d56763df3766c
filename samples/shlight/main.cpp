// shlight_sample: a mesh on a wide ground under the blender-data HDR skies, lit the
// way the talk lights the Parthenon: SH ambient at baked bent normals times baked
// AO, the sun extracted from each sky as a directional light with bump detail and
// cloud shadows on far ground, haze toward the SH sky colour, and consecutive skies
// cross-faded in the shader (two lighting conditions, one pass).
//
//   shlight_sample [MESH] [--sky FILE [--sky-b FILE]] [--fade W] [--rays N]
//                  [--debug-view ao|bent|irradiance] [common options]
//
// Without --sky the frames cycle through every sky of the data folder
// (ICTINUS_DATA_DIR, default .cache/data) in order, fading from one to the next.
#include <app.hpp>
#include <cache.hpp>
#include <cli.hpp>

#include <ictinus/core/image_io.hpp>
#include <ictinus/core/mesh.hpp>
#include <ictinus/core/mesh_io.hpp>
#include <ictinus/core/mesh_ops.hpp>
#include <ictinus/shlight/bake.hpp>
#include <ictinus/shlight/gl_renderer.hpp>
#include <ictinus/shlight/sun.hpp>

#include <imgui.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

using namespace ictinus;
using namespace ictinus::shlight;
namespace fs = std::filesystem;

namespace {

constexpr const char* kSkyNames[] = {"sunrise", "courtyard", "forest", "city", "sunset", "night", "interior", "studio"};
constexpr float kGroundRadius = 60.0f;  // the mesh is scaled to height 1

fs::path data_dir() { return samples::data_root(); }

// A disk of radius kGroundRadius at y = 0, rings denser toward the centre (radius
// ~ ring^3: the mesh's contact shadow needs fine vertices, the far ground does not).
void add_ground(Mesh& m) {
  const int rings = 96, segments = 128;  // near the mesh, ring spacing ~ segment spacing
  const auto base = std::uint32_t(m.positions.size());
  m.positions.push_back({0, 0, 0});
  for (int r = 1; r <= rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const float radius = kGroundRadius * float(r * r * r) / float(rings * rings * rings);
      const float a = 2.0f * kPi * float(s) / float(segments);
      m.positions.push_back({radius * std::cos(a), 0.0f, -radius * std::sin(a)});
    }
  auto at = [&](int r, int s) { return r == 0 ? base : base + 1 + std::uint32_t((r - 1) * segments + s % segments); };
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      if (r == 0) {
        m.indices.insert(m.indices.end(), {at(0, 0), at(1, s), at(1, s + 1)});
        continue;
      }
      m.indices.insert(m.indices.end(),
                       {at(r, s), at(r + 1, s), at(r + 1, s + 1), at(r, s), at(r + 1, s + 1), at(r, s + 1)});
    }
  m.normals.resize(m.positions.size(), vec3(0, 1, 0));
}

// The built-in sculpture when no mesh is given and the bunny is missing: three stacked spheres.
Mesh snowman() {
  Mesh m;
  const float radii[] = {0.35f, 0.25f, 0.17f}, heights[] = {0.33f, 0.85f, 1.2f};
  for (int k = 0; k < 3; ++k) {
    const auto base = std::uint32_t(m.positions.size());
    const int slices = 48, stacks = 24;
    for (int t = 0; t <= stacks; ++t)
      for (int s = 0; s <= slices; ++s) {
        const float theta = kPi * float(t) / stacks, phi = 2.0f * kPi * float(s) / slices;
        const vec3 n(std::sin(theta) * std::cos(phi), std::cos(theta), -std::sin(theta) * std::sin(phi));
        m.positions.push_back(vec3(0, heights[k], 0) + radii[k] * n);
        m.normals.push_back(n);
      }
    for (int t = 0; t < stacks; ++t)
      for (int s = 0; s < slices; ++s) {
        const std::uint32_t a = base + t * (slices + 1) + s, c = a + slices + 1;
        m.indices.insert(m.indices.end(), {a, c, a + 1, a + 1, c, c + 1});
      }
  }
  return m;
}

// The mesh scaled to height 1, standing on y = 0 at the origin, with the ground added.
Mesh stage(Mesh mesh) {
  if (mesh.normals.empty()) compute_vertex_normals(mesh);
  const Aabb box = mesh.bounds();
  const float scale = 1.0f / std::max(box.extent().y, 1e-6f);
  const vec3 foot(box.center().x, box.min.y, box.center().z);
  for (vec3& p : mesh.positions) p = (p - foot) * scale;
  add_ground(mesh);
  return mesh;
}

struct Sky {
  std::string name;
  ImageF image;
  LightingCondition lighting;
  Sun sun;
};

Result<Sky> load_sky(const fs::path& path) {
  auto image = load_image_float(path);
  if (!image) return image.error();
  auto extracted = extract_sun(*image, {}, path.string());
  if (!extracted) return extracted.error();
  return Sky{path.stem().string(), std::move(*image), LightingCondition::from(*extracted), extracted->sun};
}

}  // namespace

int main(int argc, char** argv) {
  samples::App app("shlight_sample",
                   "SH lighting from HDR skies: bent-normal ambient x AO, extracted sun with bump detail and cloud "
                   "shadows, SH haze, and a cross-fade between two lighting conditions.");
  app.set_input_help("mesh (.ply .obj .off .gltf .glb); default: the data folder's bunny00.off, else built-in spheres",
                     /*required=*/false);
  app.set_debug_views({"ao", "bent", "irradiance"});
  std::string sky_path, sky_b_path;
  float fixed_fade = -1.0f;
  AoBakeOptions bake_options;
  bake_options.rays_per_vertex = 128;
  ShadeOptions shading;
  shading.haze_density = 0.02f;
  shading.haze_start = 3.0f;
  shading.horizon_haze = 0.12f;
  shading.cloud_height = 8.0f;
  shading.cloud_start = 4.0f;
  shading.detail_strength = 0.015f;
  shading.exposure = 0.6f;
  float seconds_per_sky = 4.0f;
  CLI::App& cli = app.cli();
  cli.add_option("--sky", sky_path, "one latlong HDR sky (.exr .hdr) instead of cycling the data folder's skies");
  cli.add_option("--sky-b", sky_b_path, "with --sky: a second lighting condition to fade to (the talk's sculptures)")
      ->needs("--sky");
  cli.add_option("--fade", fixed_fade,
                 "hold the fade between the first two skies at this weight (0: --sky, 1: --sky-b)")
      ->check(cli::finite_range(0.0, 1.0));
  cli.add_option("--rays", bake_options.rays_per_vertex, "AO rays per vertex")
      ->check(CLI::Range(1, 65536))
      ->capture_default_str();
  cli.add_option("--exposure", shading.exposure, "multiplies the HDR radiance before the tone map")
      ->check(cli::finite_range(1e-6, 1e6))
      ->capture_default_str();
  cli.add_option("--haze", shading.haze_density, "haze density per unit of mesh height")
      ->check(cli::finite_range(0.0, 1e6))
      ->capture_default_str();
  cli.add_option("--seconds-per-sky", seconds_per_sky, "windowed: time on each sky, the fade included")
      ->check(cli::finite_range(0.001, 1e6))
      ->capture_default_str();
  if (auto exit = app.parse(argc, argv)) return *exit;

  // Skies: the one asked for, or every one of the data folder's.
  std::vector<Sky> skies;
  if (!sky_path.empty()) {
    for (const std::string& path : {sky_path, sky_b_path}) {
      if (path.empty()) continue;
      auto sky = load_sky(path);
      if (!sky) return app.fail(sky.error());
      skies.push_back(std::move(*sky));
    }
  } else {
    for (const char* name : kSkyNames) {
      const fs::path path = data_dir() / "skies" / (std::string(name) + ".exr");
      if (!fs::exists(path)) continue;
      auto sky = load_sky(path);
      if (!sky) return app.fail(sky.error());
      skies.push_back(std::move(*sky));
    }
    if (skies.empty())
      return app.fail(make_error((data_dir() / "skies").string(), "no skies: run scripts/setup.sh or give --sky FILE"));
  }

  // The mesh, then the bake over mesh + ground (each shadows the other).
  fs::path mesh_path = app.options().input;
  if (mesh_path.empty() && fs::exists(data_dir() / "meshes/bunny00.off")) mesh_path = data_dir() / "meshes/bunny00.off";
  Mesh mesh;
  if (mesh_path.empty()) {
    mesh = snowman();
  } else {
    auto loaded = load_mesh(mesh_path, app.mesh_load_options(), Reporter::stderr_reporter());
    if (!loaded) return app.fail(loaded.error());
    mesh = std::move(*loaded);
  }
  mesh = stage(std::move(mesh));
  auto bake = bake_ambient_occlusion(mesh, bake_options, Reporter::stderr_reporter(LogLevel::kWarning, true));
  if (!bake)
    return app.fail(make_error(mesh_path.empty() ? "built-in mesh" : mesh_path.string(), bake.error().message));
  double ao_mean = 0.0;
  for (float ao : bake->ambient_occlusion) ao_mean += ao / double(bake->ambient_occlusion.size());

  if (auto started = app.start(Sphere{vec3(0.0f, 0.5f, 0.0f), 0.9f}); !started) return app.fail(started.error());
  auto renderer = shlight::GlRenderer::create();
  if (!renderer) return app.fail(renderer.error());
  auto id = renderer->upload(mesh, *bake);
  if (!id) return app.fail(id.error());
  const std::string& view = app.options().debug_view;
  shading.view = view == "ao"           ? ShadeView::kAmbientOcclusion
                 : view == "bent"       ? ShadeView::kBentNormal
                 : view == "irradiance" ? ShadeView::kIrradiance
                                        : ShadeView::kLit;

  int current = -1, next = -1;
  return app.run(
      [&](const samples::Frame& frame, samples::FrameStats& stats) {
        // Position along the skies: evenly over the frames, or by time when windowed and unbounded.
        const float count = float(skies.size());
        float position = 0.0f;
        if (frame.count > 1)
          position = (count - 1.0f) * float(frame.index) / float(frame.count - 1);
        else if (frame.count == 0)
          position = std::fmod(ImGui::GetTime() / seconds_per_sky, double(count));
        if (fixed_fade >= 0.0f) position = 0.5f + 0.5f * fixed_fade;  // skies 0 and 1, at that weight
        const int a = std::min(int(position), int(skies.size()) - 1), b = std::min(a + 1, int(skies.size()) - 1);
        // Hold each sky for the first half of its slot, fade over the second half.
        shading.fade = a == b ? 0.0f : std::clamp(2.0f * (position - float(a)) - 1.0f, 0.0f, 1.0f);
        if (a != current || b != next) {
          (void)renderer->set_skies(skies[a].image, skies[b].image);  // validated when loaded
          current = a;
          next = b;
        }
        shading.a = skies[a].lighting;
        shading.b = skies[b].lighting;
        Camera camera = frame.camera;
        camera.z_far = std::max(camera.z_far, 3.0f * kGroundRadius);
        samples::clear_frame();
        renderer->draw_sky(camera, shading);
        renderer->draw(*id, camera, mat4(1.0f), shading);
        stats.triangles = renderer->triangles(*id);
        stats.draw_calls = 2;
        const Sun& sun = skies[a].sun;
        stats.fields["sky_a"] = skies[a].name;
        stats.fields["sky_b"] = skies[b].name;
        stats.fields["fade"] = shading.fade;
        stats.fields["sun_direction"] = {sun.direction.x, sun.direction.y, sun.direction.z};
        stats.fields["sun_irradiance"] = {sun.irradiance.x, sun.irradiance.y, sun.irradiance.z};
        stats.fields["sun_distinct"] = sun.distinct;
        stats.fields["ao_mean"] = ao_mean;
        stats.fields["ao_rays"] = bake->rays;
        stats.fields["ao_seconds"] = bake->seconds;
      },
      [&] {
        ImGui::Text("sky %s -> %s, fade %.2f", skies[current].name.c_str(), skies[next].name.c_str(), shading.fade);
        ImGui::SliderFloat("exposure", &shading.exposure, 0.05f, 8.0f, "%.2f", ImGuiSliderFlags_Logarithmic);
        ImGui::SliderFloat("haze", &shading.haze_density, 0.0f, 0.2f);
        ImGui::SliderFloat("clouds", &shading.cloud_strength, 0.0f, 1.0f);
        ImGui::SliderFloat("bump", &shading.detail_strength, 0.0f, 1.0f);
        ImGui::Text("AO: %llu rays in %.2f s", static_cast<unsigned long long>(bake->rays), bake->seconds);
      });
}
