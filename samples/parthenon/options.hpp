// samples/parthenon/options.hpp: the demo's command line (beyond the App's
// common options) and the small parsers it needs.
#pragma once

#include "prepare.hpp"

#include <cache.hpp>
#include <camera_path.hpp>
#include <checks.hpp>
#include <cli.hpp>

#include <ictinus/core/result.hpp>
#include <ictinus/scene/parthenon.hpp>

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <string>

namespace ictinus::parthenon {

struct DemoOptions {
  SceneSettings scene_settings;
  std::string time_of_day, cache_option, statue_option;
  bool brute_force = false, no_shadows = false, no_occlusion = false, no_haze = false, no_clouds = false, no_ao = false,
       no_auto_lod = false, settle = false, visibility_buffer = false, no_statues = false, no_textures = false,
       pass_timer = false;
  int instances = 0, shadow_map = 2048;
  float statue_fade = -1.0f;  // < 0: fading to and fro
  double system_mb = 2048, video_mb = 1024, upload_mb = 64;
  float exposure = 6.0f, target_ms = 0.0f, day_speed = 0.0f, pixel_error = 2.0f;
};

// The demo's options on `cli`, with their defaults from `o`.
inline void add_demo_options(CLI::App& cli, DemoOptions& o) {
  using cli::finite_range;
  cli.add_option("--triangles", o.scene_settings.triangles, "triangles of the generated Parthenon (50000 .. 200000000)")
      ->default_val(o.scene_settings.triangles);
  cli.add_option("--seed", o.scene_settings.seed, "seed of the generated scene's weathering")
      ->default_val(o.scene_settings.seed);
  cli.add_option("--cluster-triangles", o.scene_settings.cluster_triangles,
                 "triangles per cluster of the generated scene's progressive buffers")
      ->default_val(o.scene_settings.cluster_triangles)
      ->check(CLI::Range(256, 65536));
  cli.add_option("--cluster-radius", o.scene_settings.cluster_radius,
                 "largest cluster radius of the generated scene (m): bounds the smallest safe LOD band")
      ->default_val(o.scene_settings.cluster_radius)
      ->check(finite_range(0.25, 1000.0));
  cli.add_flag("--no-textures", o.no_textures,
               "the generated scene without baked textures: the marble procedural in the shader, no texture LOD");
  cli.add_option("--cache", o.cache_option,
                 "folder for the generated scene and sky (default: " + samples::cache_root().string() + ")");
  cli.add_option("--time-of-day", o.time_of_day,
                 "solar time HH:MM, 06:00 .. 19:00 (default: the day passes from 07:00 to 18:30 along the path)");
  cli.add_option("--day-speed", o.day_speed, "windowed: sky minutes per second (0: the slider only)")
      ->check(finite_range(0.0, 1e4));
  cli.add_flag("--brute-force", o.brute_force,
               "the baseline: every cluster at full detail, one draw each, no culling, no streaming");
  cli.add_option("--instances", o.instances,
                 "more statues on the rock beside the temple: one package instanced, residency shared (the talk's "
                 "instancing example: 1600)")
      ->check(CLI::Range(0, 8192));
  cli.add_option("--statue", o.statue_option,
                 "the statues' mesh (default: the data folder's ChineseDragon-10kv.off, when scripts/setup.sh fetched "
                 "it; else no statues)");
  cli.add_flag("--no-statues", o.no_statues, "no statues");
  cli.add_option("--statue-fade", o.statue_fade,
                 "the statues' lighting: 0 as in the museum, 1 as on the pediment (default: fading to and fro)")
      ->check(finite_range(0.0, 1.0));
  cli.add_option("--system-budget", o.system_mb, "system memory for streamed buffers, MB")
      ->check(finite_range(1.0, 1e6))
      ->default_val(o.system_mb);
  cli.add_option("--video-budget", o.video_mb, "video memory for streamed buffers, MB")
      ->check(finite_range(1.0, 1e6))
      ->default_val(o.video_mb);
  cli.add_option("--upload-budget", o.upload_mb, "uploads per frame, MB")
      ->check(finite_range(0.001, 1e6))
      ->default_val(o.upload_mb);
  cli.add_option("--target-ms", o.target_ms, "automatic LOD control: a frame-time bound too (0: memory only)")
      ->check(finite_range(0.0, 1e4))
      ->default_val(o.target_ms);
  cli.add_option("--pixel-error", o.pixel_error,
                 "automatic LOD control: the bands grow no further than where LOD 0's edges (the package's mean) "
                 "span this many pixels; each coarser LOD's are twice as long, twice as far (0: memory and "
                 "frame time only)")
      ->capture_default_str()
      ->check(finite_range(0.0, 1e4));
  cli.add_flag("--no-auto-lod", o.no_auto_lod, "fixed LOD bands (the smallest safe k)");
  cli.add_flag("--settle", o.settle,
               "headless: before each frame, wait (up to 10 s, not counted in the frame time) until every buffer "
               "the view wants is resident, as if the path were flown at an interactive frame rate");
  cli.add_flag("--pass-timer", o.pass_timer,
               "GPU milliseconds per pass in the stats (pass_ms); waits for the GPU at each frame's end, so frame "
               "times with it are not comparable to those without");
  cli.add_option("--shadow-map", o.shadow_map, "shadow map texels per side")
      ->default_val(o.shadow_map)
      ->check(CLI::Range(16, 16384));
  cli.add_option("--exposure", o.exposure, "scale before tone mapping")
      ->check(finite_range(1e-6, 1e6))
      ->default_val(o.exposure);
  cli.add_flag("--no-shadows", o.no_shadows, "sun without shadows");
  cli.add_flag("--no-occlusion", o.no_occlusion, "no occlusion culling");
  cli.add_flag("--visibility-buffer", o.visibility_buffer,
               "the streamed geometry through a visibility buffer (a triangle id per pixel, then the G-buffer shaded "
               "from the ids) instead of shading it as it is drawn; slower on llvmpipe (docs/parthenon.md)");
  cli.add_flag("--no-haze", o.no_haze, "no haze");
  cli.add_flag("--no-clouds", o.no_clouds, "no cloud shadows");
  cli.add_flag("--no-ao", o.no_ao, "ambient from the plain normal, unoccluded");
}

inline Result<float> parse_hour(const std::string& text) {
  int h = 0, m = 0;
  char extra = 0;
  if (std::sscanf(text.c_str(), "%d:%d%c", &h, &m, &extra) != 2 || h < 0 || h > 23 || m < 0 || m > 59)
    return make_error("--time-of-day " + text, "expected HH:MM, e.g. 09:30");
  const float hour = float(h) + float(m) / 60.0f;
  const float last = DayClock::hour_at(DayClock::kFrames - 1);
  if (hour < DayClock::kFirstHour || hour > last)
    return make_error("--time-of-day " + text, "the day's sky runs from 06:00 to 19:00 (solar time)");
  return hour;
}

inline std::string clock_text(float hour) {
  char text[16];
  const int minutes = int(std::lround(hour * 60.0f));
  std::snprintf(text, sizeof text, "%02d:%02d", minutes / 60, minutes % 60);
  return text;
}

// The scene's flythrough as the App's default camera path.
inline samples::CameraPath flythrough() {
  samples::CameraPath path;
  for (const scene::FlythroughKey& k : scene::parthenon_flythrough())
    path.keyframes.push_back({k.time, k.eye, k.target, k.fov_y_deg});
  return path;
}

}  // namespace ictinus::parthenon
