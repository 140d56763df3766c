// samples/parthenon/prepare.hpp: the demo's data, made on first run and cached.
//
//   scene:  scene::generate_parthenon (the procedural temple on its rock, its marble
//           and limestone as vertex colours) -> pipeline::pack_mesh (bent normals +
//           AO per vertex, clusters, 5 LODs with the ambient stream, with textures
//           several charts per cluster and the albedo baked from the vertex colours,
//           the CBH with its atlas) -> scene.ipb;
//   statue: a scan (the talk's instancing example draws dragons), turned and
//           scaled into the pediments' statue places -> pipeline::pack_mesh (AO,
//           2048-triangle clusters) -> statue.ipb, instanced on the pediments and the rock;
//   sky:    videosky::render_sky_frame over a summer day in Athens (06:00 to 19:00,
//           one frame per quarter hour) -> videosky::encode_sky (sky.isky + video).
//
// Each is built in a scratch folder and renamed into place when complete, so an
// interrupted or concurrent run never leaves (or sees) half of one.
#pragma once

#include <ictinus/core/log.hpp>
#include <ictinus/core/math.hpp>
#include <ictinus/core/mesh_io.hpp>
#include <ictinus/core/result.hpp>
#include <ictinus/scene/parthenon.hpp>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

namespace ictinus::parthenon {

struct SceneSettings {
  std::size_t triangles = 15'000'000;  // the talk's model size
  std::uint32_t seed = 1;
  int ao_rays = 32;              // per vertex
  float ao_distance = 12.0f;     // metres: the rays' reach (AO stays local)
  int cluster_triangles = 8192;  // the progressive buffers' cluster size
  float cluster_radius = 5.0f;   // metres: no sprawling terrain cluster pushes every LOD band out
  // Baked per-cluster textures (texture LOD); false: the marble is procedural in the
  // shader (parthenon/marble.glsl) and the package has no textures.
  bool textures = true;
  double texels_per_triangle = 1.0;  // LOD 0 texels asked for (the gutters between charts come on top)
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
// The cached statue package for the mesh at `mesh` (any load_mesh format) under
// `cache`, made first when missing: its longer horizontal side turned to x, scaled
// uniformly to fit a box of `fit` (x, y up, z), its floor's centre at the origin.
Result<std::filesystem::path> prepare_statue(const std::filesystem::path& cache, const std::filesystem::path& mesh,
                                             const vec3& fit, const Reporter& reporter);

// Where the statues of size `statue` (x, y, z) stand (translations of the statue
// package, whose floor's centre is its origin): the pediments' places (a statue
// deeper than its place stands back against the tympanum and overhangs the cornice),
// then `extra` more 1.3 statues apart over the rock's plateau, nearest the temple's
// west front first, clear of the temple, on the ground of `seed`'s rock. Fewer than
// asked when the plateau is full (a warning says so).
std::vector<vec3> statue_offsets(std::span<const scene::StatueSpot> spots, const vec3& statue, int extra,
                                 std::uint32_t seed, const Reporter& reporter);

// The cached day sky (its sidecar) under `cache`, made first when missing.
Result<std::filesystem::path> prepare_sky(const std::filesystem::path& cache, const Reporter& reporter);

}  // namespace ictinus::parthenon
