#include "prepare.hpp"

#include <ictinus/cbh/build.hpp>
#include <ictinus/pb_geometry/build.hpp>
#include <ictinus/scene/parthenon.hpp>
#include <ictinus/shlight/bake.hpp>
#include <ictinus/streaming/package.hpp>
#include <ictinus/videosky/preprocess.hpp>
#include <ictinus/videosky/sky_model.hpp>

#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

namespace ictinus::parthenon {

namespace fs = std::filesystem;

namespace {

// Makes `folder` by calling make(scratch) on a scratch folder beside it, then
// renaming the scratch into place: over an outdated or damaged folder, but not over
// a sound one another run made meanwhile (`sound(folder)` says which).
template <class Sound, class Make>
Result<void> build_once(const fs::path& folder, Sound&& sound, Make&& make) {
  std::error_code ec;
  const fs::path scratch = folder.parent_path() / (folder.filename().string() + ".tmp" + std::to_string(::getpid()));
  fs::remove_all(scratch, ec);
  fs::create_directories(scratch, ec);
  if (ec) return make_error(scratch.string(), "cannot create the cache folder: " + ec.message());
  if (auto made = make(scratch); !made) {
    fs::remove_all(scratch, ec);
    return made.error();
  }
  if (sound(folder)) {  // another run got there first
    fs::remove_all(scratch, ec);
    return {};
  }
  fs::remove_all(folder, ec);
  fs::rename(scratch, folder, ec);
  if (ec) fs::remove_all(scratch, ec);
  return {};
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

double DayClock::frame_at(float hour) {
  return std::clamp(double(hour - kFirstHour) * 60.0 / kFrameMinutes, 0.0, double(kFrames - 1));
}

Result<fs::path> prepare_scene(const fs::path& cache, const SceneSettings& settings, const Reporter& reporter) {
  const fs::path folder = cache / ("parthenon_" + std::to_string(settings.triangles) + "_seed" +
                                   std::to_string(settings.seed) + "_c" + std::to_string(settings.cluster_triangles) +
                                   "_r" + std::to_string(int(std::lround(settings.cluster_radius * 100.0f))) + "_v1");
  const fs::path package = folder / "scene.ipb";
  const auto sound = [](const fs::path& f) {
    return fs::exists(f / "scene.ipb") && streaming::Package::open(f / "scene.ipb").ok();
  };
  if (sound(folder)) return package;
  reporter.info("parthenon_demo: preparing the scene (" + std::to_string(settings.triangles) + " triangles) into " +
                folder.string() + "; this happens once");
  auto made = build_once(folder, sound, [&](const fs::path& scratch) -> Result<void> {
    const auto start = std::chrono::steady_clock::now();
    scene::ParthenonOptions options;
    options.triangles = settings.triangles;
    options.seed = settings.seed;
    auto mesh = scene::generate_parthenon(options, reporter);
    if (!mesh) return mesh.error();
    reporter.info("  generated " + std::to_string(mesh->triangle_count()) + " triangles in " +
                  std::to_string(int(seconds_since(start))) + " s");
    auto ao = shlight::bake_ambient_occlusion(
        *mesh, {.rays_per_vertex = settings.ao_rays, .max_distance = settings.ao_distance}, reporter);
    if (!ao) return ao.error();
    std::vector<vec4> ambient(mesh->vertex_count());
    for (std::size_t v = 0; v < ambient.size(); ++v) ambient[v] = vec4(ao->bent_normals[v], ao->ambient_occlusion[v]);
    mesh->colors.clear();  // the marble is procedural in the shader (parthenon/marble.glsl)
    auto pm = pb_geometry::build_progressive_mesh(*mesh,
                                                  {.cluster_triangles = settings.cluster_triangles,
                                                   .max_cluster_radius = settings.cluster_radius,
                                                   .vertex_ambient = ambient},
                                                  reporter);
    if (!pm) return pm.error();
    mesh = Mesh{};
    auto coarse = cbh::build_coarse_buffer(*pm);
    if (!coarse) return coarse.error();
    auto written = streaming::write_package(scratch / "scene.ipb", *pm, *coarse, {}, reporter);
    if (!written) return written.error();
    reporter.info("  packed " + std::to_string(pm->clusters.size()) + " clusters into " +
                  std::to_string(written->file_bytes / 1000000) + " MB in " +
                  std::to_string(int(seconds_since(start))) + " s in all");
    return {};
  });
  if (!made) return made.error();
  return package;
}

Result<fs::path> prepare_sky(const fs::path& cache, const Reporter& reporter) {
  const fs::path folder = cache / "parthenon_day_v2";
  const fs::path sidecar = folder / "sky.isky";
  const auto sound = [](const fs::path& f) {
    return fs::exists(f / "sky.isky") && videosky::read_sidecar(f / "sky.isky").ok();
  };
  if (sound(folder)) return sidecar;
  reporter.info("parthenon_demo: generating the day's sky into " + folder.string() + "; this happens once");
  auto made = build_once(folder, sound, [&](const fs::path& scratch) -> Result<void> {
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
