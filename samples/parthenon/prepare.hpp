// samples/parthenon/prepare.hpp: the demo's data, made on first run and cached.
//
//   scene:  scene::generate_parthenon (the procedural temple on its rock) ->
//           shlight::bake_ambient_occlusion (bent normals + AO per vertex, Embree) ->
//           pb_geometry::build_progressive_mesh (clusters, 5 LODs, the ambient stream) ->
//           cbh::build_coarse_buffer -> streaming::write_package (scene.ipb);
//   sky:    videosky::render_sky_frame over a summer day in Athens (06:00 to 19:00,
//           one frame per quarter hour) -> videosky::encode_sky (sky.isky + video).
//
// Each is built in a scratch folder and renamed into place when complete, so an
// interrupted or concurrent run never leaves (or sees) half of one.
#pragma once

#include <ictinus/core/log.hpp>
#include <ictinus/core/result.hpp>

#include <cstddef>
#include <cstdint>
#include <filesystem>

namespace ictinus::parthenon {

struct SceneSettings {
  std::size_t triangles = 15'000'000;  // the talk's model size
  std::uint32_t seed = 1;
  int ao_rays = 32;              // per vertex
  float ao_distance = 12.0f;     // metres: the rays' reach (AO stays local)
  int cluster_triangles = 8192;  // the progressive buffers' cluster size
  float cluster_radius = 5.0f;   // metres: no sprawling terrain cluster pushes every LOD band out
};

struct DayClock {
  static constexpr float kFirstHour = 6.0f;       // solar time of the first sky frame
  static constexpr float kFrameMinutes = 15.0f;   // between frames
  static constexpr int kFrames = 53;              // 06:00 .. 19:00
  static constexpr float kCloudCover = 0.3f;      // fair-weather clouds: the sun mostly clear
  static constexpr float kCloudHeight = 2000.0f;  // metres: the cloud plane (its shadows too)
  // Sky time (in frames) at a solar hour, clamped to the day.
  static double frame_at(float hour);
  static float hour_at(double frame) { return kFirstHour + float(frame) * kFrameMinutes / 60.0f; }
};

// The cached package for `settings` under `cache`, made first when missing.
Result<std::filesystem::path> prepare_scene(const std::filesystem::path& cache, const SceneSettings& settings,
                                            const Reporter& reporter);
// The cached day sky (its sidecar) under `cache`, made first when missing.
Result<std::filesystem::path> prepare_sky(const std::filesystem::path& cache, const Reporter& reporter);

}  // namespace ictinus::parthenon
