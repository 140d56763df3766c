#include "prepare.hpp"

#include <cache.hpp>

#include <ictinus/core/mesh.hpp>
#include <ictinus/core/mesh_io.hpp>
#include <ictinus/pipeline/pack_scene.hpp>
#include <ictinus/scene/parthenon.hpp>
#include <ictinus/streaming/package.hpp>
#include <ictinus/videosky/preprocess.hpp>
#include <ictinus/videosky/sidecar.hpp>
#include <ictinus/videosky/sky_model.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace ictinus::parthenon {

namespace fs = std::filesystem;

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

double DayClock::frame_at(float hour) {
  return std::clamp(double(hour - kFirstHour) * 60.0 / kFrameMinutes, 0.0, double(kFrames - 1));
}

Result<fs::path> prepare_scene(const fs::path& cache, const SceneSettings& settings, const Reporter& reporter) {
  const fs::path folder =
      cache /
      ("parthenon_" + std::to_string(settings.triangles) + "_seed" + std::to_string(settings.seed) + "_c" +
       std::to_string(settings.cluster_triangles) + "_r" +
       std::to_string(int(std::lround(settings.cluster_radius * 100.0f))) +
       (settings.textures ? "_t" + std::to_string(int(std::lround(settings.texels_per_triangle * 100.0))) + "_v3"
                          : "_v1"));
  const fs::path package = folder / "scene.ipb";
  const auto sound = [](const fs::path& f) {
    return fs::exists(f / "scene.ipb") && streaming::Package::open(f / "scene.ipb").ok();
  };
  if (sound(folder)) return package;
  reporter.info("parthenon_demo: preparing the scene (" + std::to_string(settings.triangles) + " triangles) into " +
                folder.string() + "; this happens once");
  auto made = samples::build_once(folder, sound, [&](const fs::path& scratch) -> Result<void> {
    const auto start = std::chrono::steady_clock::now();
    scene::ParthenonOptions options;
    options.triangles = settings.triangles;
    options.seed = settings.seed;
    auto mesh = scene::generate_parthenon(options, reporter);
    if (!mesh) return mesh.error();
    reporter.info("  generated " + std::to_string(mesh->triangle_count()) + " triangles in " +
                  std::to_string(int(seconds_since(start))) + " s");
    pipeline::PackOptions pack;
    pack.build = {.cluster_triangles = settings.cluster_triangles, .max_cluster_radius = settings.cluster_radius};
    pack.bent_normals = {.rays_per_vertex = settings.ao_rays, .max_distance = settings.ao_distance};
    if (settings.textures) {
      pack.textures = true;
      pack.texture_package = false;  // the package's own texture chunks are what the demo streams
      pack.material = pb_texture::MaterialSource::kVertexColors;
      pack.charts.several_charts_per_cluster = true;  // the temple's many small closed parts keep their clusters
      pack.charts.texture.texel_budget = std::int64_t(settings.texels_per_triangle * double(mesh->triangle_count()));
    } else {
      mesh->colors.clear();  // the marble is procedural in the shader (parthenon/marble.glsl)
    }
    auto packed = pipeline::pack_mesh(std::move(*mesh), scratch / "scene.ipb", pack, reporter, "parthenon");
    if (!packed) return packed.error();
    reporter.info("  packed " + std::to_string(packed->clusters) + " clusters into " +
                  std::to_string(packed->package.file_bytes / 1000000) + " MB in " +
                  std::to_string(int(seconds_since(start))) + " s in all");
    return {};
  });
  if (!made) return made.error();
  return package;
}

Result<fs::path> prepare_statue(const fs::path& cache, const fs::path& mesh_path, const vec3& fit,
                                const Reporter& reporter) {
  if (!fs::exists(mesh_path)) return make_error(mesh_path.string(), "no such file");
  const auto cm = [](float m) { return std::to_string(int(std::lround(m * 100.0f))); };
  const fs::path folder =
      cache / ("statue_" + mesh_path.stem().string() + "_" + cm(fit.x) + "x" + cm(fit.y) + "x" + cm(fit.z) + "_v1");
  const fs::path package = folder / "statue.ipb";
  const auto sound = [](const fs::path& f) {
    return fs::exists(f / "statue.ipb") && streaming::Package::open(f / "statue.ipb").ok();
  };
  if (sound(folder)) return package;
  reporter.info("parthenon_demo: preparing the statue " + mesh_path.string() + " into " + folder.string());
  auto made = samples::build_once(folder, sound, [&](const fs::path& scratch) -> Result<void> {
    auto mesh = load_mesh(mesh_path, {}, reporter);
    if (!mesh) return mesh.error();
    // Longer side along x (a quarter turn about y), then scaled and set on the origin.
    const vec3 e = mesh->bounds().extent();
    if (e.z > e.x) {
      for (vec3& p : mesh->positions) p = vec3(p.z, p.y, -p.x);
      for (vec3& n : mesh->normals) n = vec3(n.z, n.y, -n.x);
    }
    const Aabb box = mesh->bounds();
    const vec3 extent = box.extent();
    const float scale = std::min({fit.x / extent.x, fit.y / extent.y, fit.z / extent.z});
    const vec3 floor_centre(box.center().x, box.min.y, box.center().z);
    for (vec3& p : mesh->positions) p = (p - floor_centre) * scale;
    mesh->colors.clear();  // marble, as the temple (parthenon/marble.glsl)
    pipeline::PackOptions pack;
    pack.build.cluster_triangles = 2048;
    pack.bent_normals.rays_per_vertex = 64;
    auto packed = pipeline::pack_mesh(std::move(*mesh), scratch / "statue.ipb", pack, reporter, mesh_path.string());
    if (!packed) return packed.error();
    return {};
  });
  if (!made) return made.error();
  return package;
}

std::vector<vec3> statue_offsets(std::span<const scene::StatueSpot> spots, const vec3& statue, int extra,
                                 std::uint32_t seed, const Reporter& reporter) {
  std::vector<vec3> offsets;
  for (const scene::StatueSpot& spot : spots) {
    const float outward = std::max(0.0f, 0.5f * (statue.z - spot.size.z)) * (spot.base.z < 0.0f ? -1.0f : 1.0f);
    offsets.push_back(spot.base + vec3(0.0f, 0.0f, outward));
  }
  if (extra <= 0) return offsets;
  const float spacing = 1.3f * std::max(statue.x, statue.z);
  // The plateau: inside 85 % of the rock's outline (scene's rock_height: an ellipse of
  // 72 x 118 m), outside the temple and its apron.
  std::vector<vec2> places;
  for (float z = -118.0f; z <= 118.0f; z += spacing)
    for (float x = -72.0f; x <= 72.0f; x += spacing) {
      const bool on_rock = (x / 72.0f) * (x / 72.0f) + (z / 118.0f) * (z / 118.0f) < 0.85f * 0.85f;
      const bool temple = std::fabs(x) < 0.5f * scene::ParthenonDimensions::kStylobateWidth + 4.0f &&
                          std::fabs(z) < 0.5f * scene::ParthenonDimensions::kStylobateLength + 4.0f;
      if (on_rock && !temple) places.push_back({x, z});
    }
  const vec2 west(0.0f, -0.5f * scene::ParthenonDimensions::kStylobateLength);
  std::stable_sort(places.begin(), places.end(),
                   [&](const vec2& a, const vec2& b) { return glm::length(a - west) < glm::length(b - west); });
  if (std::size_t(extra) > places.size())
    reporter.warn("parthenon_demo: " + std::to_string(extra) + " statue instances asked, the plateau holds " +
                  std::to_string(places.size()));
  for (std::size_t i = 0; i < std::min(places.size(), std::size_t(extra)); ++i)
    offsets.push_back(
        vec3(places[i].x, scene::parthenon_ground_height(places[i].x, places[i].y, seed) - 0.05f, places[i].y));
  return offsets;
}

Result<fs::path> prepare_sky(const fs::path& cache, const Reporter& reporter) {
  const fs::path folder = cache / "parthenon_day_v2";
  const fs::path sidecar = folder / "sky.isky";
  const auto sound = [](const fs::path& f) {
    return fs::exists(f / "sky.isky") && videosky::read_sidecar(f / "sky.isky").ok();
  };
  if (sound(folder)) return sidecar;
  reporter.info("parthenon_demo: generating the day's sky into " + folder.string() + "; this happens once");
  auto made = samples::build_once(folder, sound, [&](const fs::path& scratch) -> Result<void> {
    videosky::DayOptions day;
    day.frames = DayClock::kFrames;
    day.start_solar_h = DayClock::kFirstHour;
    day.interval_min = DayClock::kFrameMinutes;
    day.width = 256;
    day.supersample = 2;
    day.clouds.coverage = DayClock::kCloudCover;
    day.clouds.height_m = DayClock::kCloudHeight;
    std::vector<ImageF> frames;
    for (int i = 0; i < day.frames; ++i) {
      frames.push_back(videosky::render_sky_frame(day, 60.0f * float(i) * day.interval_min));
      if (reporter.progress) reporter.progress("sky frames", double(i + 1) / day.frames);
    }
    videosky::EncodeOptions options;
    options.size = 256;
    auto encoded = videosky::encode_sky(frames, scratch / "sky.isky", options, {}, reporter);
    if (!encoded) return encoded.error();
    return {};
  });
  if (!made) return made.error();
  return sidecar;
}

}  // namespace ictinus::parthenon
