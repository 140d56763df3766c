// ictinus/shlight/lighting.hpp: what the lighting preprocess produces and the
// renderers consume, as plain data: the sun found in a sky (sun.hpp's
// extract_sun) and per-vertex ambient occlusion with bent normals (bake.hpp's
// bake_ambient_occlusion). Runtime header (core and sh.hpp only).
#pragma once

#include <ictinus/core/image.hpp>
#include <ictinus/core/math.hpp>
#include <ictinus/shlight/sh.hpp>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace ictinus::shlight {

struct Sun {
  vec3 direction{0.0f, 1.0f, 0.0f};  // unit, from the scene toward the sun (SDK axes, envmap.hpp)
  vec3 irradiance{0.0f};             // RGB irradiance on a surface facing the sun (image units x sr)
  vec3 color{1.0f};                  // irradiance / intensity: unit luminance
  float intensity = 0.0f;            // luminance of `irradiance`
  float peak_to_background = 0.0f;   // of the filtered luminance
  bool distinct = false;             // peak_to_background >= SunOptions::distinct_ratio
  float radius_deg = 0.0f;           // angular radius of the region
  int texels = 0;                    // in the region
};

struct SunExtraction {
  Sun sun;
  SH9Color sky;              // radiance SH of the whole map
  SH9Color sky_without_sun;  // radiance SH with the sun's region filled by the sky behind it
  ImageF without_sun;        // the map with the region filled (same size, 3 channels)
};

struct AoBake {
  std::vector<float> ambient_occlusion;  // one per vertex, in [0, 1], 1 = unoccluded
  std::vector<vec3> bent_normals;        // one unit vector per vertex (the normal when every ray is blocked)
  std::uint64_t rays = 0;                // rays cast
  double seconds = 0.0;                  // wall time of the ray casting (BVH build excluded)

  // Per vertex (bent normal, AO): the ambient stream pb_geometry::BuildOptions::vertex_ambient takes.
  std::vector<vec4> ambient_stream() const {
    std::vector<vec4> stream(bent_normals.size());
    for (std::size_t v = 0; v < stream.size(); ++v) stream[v] = vec4(bent_normals[v], ambient_occlusion[v]);
    return stream;
  }
};

}  // namespace ictinus::shlight
