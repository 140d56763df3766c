// streaming_sample: progressive buffers out of core. The package stays on disk;
// a loader thread brings in the buffers the residency priorities ask for, within
// system- and video-memory budgets, while the render thread only uploads and
// draws. A slow disk (--io-throttle, --io-latency) shows what prefetching buys:
// with it no cluster waits for its buffer; without it (--no-prefetch) clusters
// fall back to coarser buffers ("unavailable" in the stats). --auto-lod adjusts
// k and s to stay within the budgets (and --target-ms). --textured streams the
// package's per-cluster textures with the geometry and blends each buffer's
// texture towards the next coarser LOD's by the geomorph weight (pb_texture).
#include <app.hpp>
#include <checks.hpp>
#include <cli.hpp>
#include <packages.hpp>
#include <screen_k.hpp>

#include <ictinus/pipeline/gl_streamer.hpp>
#include <ictinus/pipeline/pack_scene.hpp>
#include <ictinus/pipeline/package_io.hpp>
#include <ictinus/streaming/lod_control.hpp>
#include <ictinus/streaming/package.hpp>

#include <imgui.h>

#include <chrono>
#include <cmath>
#include <thread>

using namespace ictinus;

int main(int argc, char** argv) {
  samples::App app("streaming_sample",
                   "Out-of-core progressive buffers: a loader thread, priorities with LRU, memory budgets, "
                   "prefetching, automatic LOD control.");
  app.set_input_help("progressive-buffer package (.ipb) or a mesh (packed into the temporary folder first)");
  app.set_debug_views({"lod"});
  app.set_default_camera_path(STREAMING_APPROACH_PATH);
  double system_mb = 256, video_mb = 128, upload_mb = 16, throttle_mb = 0, latency_ms = 0;
  bool no_prefetch = false, auto_lod = false, textured = false;
  float target_ms = 0.0f, k = 0.0f, pixel_error = 2.0f;
  int instances = 1, cluster_triangles = 2048;
  double pace_ms = 0.0;
  CLI::App& cli = app.cli();
  using cli::finite_range;
  cli.add_option("--system-budget", system_mb, "system memory for decoded buffers, MB")
      ->check(finite_range(0.001, 1e6))
      ->default_val(system_mb);
  cli.add_option("--video-budget", video_mb, "video memory for progressive buffers, MB")
      ->check(finite_range(0.001, 1e6))
      ->default_val(video_mb);
  cli.add_option("--upload-budget", upload_mb, "uploads per frame, MB")
      ->check(finite_range(0.001, 1e6))
      ->default_val(upload_mb);
  cli.add_flag("--no-prefetch", no_prefetch, "load a buffer only once it is the active one (the talk's comparison)");
  cli.add_flag(
      "--prefetch", [&](std::int64_t) { no_prefetch = false; }, "load buffers within e_system ahead (default)");
  cli.add_option("--io-throttle", throttle_mb, "a slow disk: MB/s the loader may read (0: unthrottled)")
      ->check(finite_range(0.0, 1e6))
      ->default_val(throttle_mb);
  cli.add_option("--io-latency", latency_ms, "a slow disk: ms per request")
      ->check(finite_range(0.0, 1e4))
      ->default_val(latency_ms);
  cli.add_option("--instances", instances, "copies of the package on a square grid, residency shared")
      ->check(CLI::Range(1, 10000));
  cli.add_flag("--auto-lod", auto_lod, "adjust k and s every frame to stay within the budgets");
  cli.add_option("--target-ms", target_ms, "with --auto-lod: a frame-time bound too (0: none)")
      ->check(finite_range(0.0, 1e4))
      ->default_val(target_ms);
  cli.add_option("--lod-k", k,
                 "LOD distance scale k: where LOD 0 ends. Larger: finer LODs kept farther (more triangles and memory, "
                 "fewer visible transitions). 0: --pixel-error's k, or the smallest safe k 2r/(1-s) if larger; a "
                 "smaller k is raised to the safe one")
      ->check(finite_range(0.0, 1e9))
      ->default_val(k);
  cli.add_option("--pixel-error", pixel_error,
                 "the default k: where LOD 0 ends, its edges (the package's mean) span this many pixels; each "
                 "coarser LOD's are twice as long, twice as far. Smaller: finer, more triangles")
      ->check(finite_range(0.01, 1e4))
      ->default_val(pixel_error);
  cli.add_option("--pace-ms", pace_ms,
                 "headless: take at least this long per frame, so the disk is measured against a real frame rate "
                 "(16.7: 60 Hz)")
      ->check(finite_range(0.0, 1e4))
      ->default_val(pace_ms);
  cli.add_option("--cluster-triangles", cluster_triangles, "when packing a mesh")
      ->check(CLI::Range(16, 1 << 20))
      ->default_val(cluster_triangles);
  cli.add_flag("--textured", textured,
               "stream the package's per-cluster textures too (ictinus-pack --textures), blended by the geomorph "
               "weight; a mesh is packed with baked textures");
  if (auto exit = app.parse(argc, argv)) return *exit;

  // A mesh is packed once into the cache (with charts and baked textures when
  // `textured`, as ictinus-pack --textures does); a package is used as is.
  pipeline::PackOptions pack;
  pack.frame = app.options().frame;
  pack.build.cluster_triangles = cluster_triangles;
  pack.textures = textured;
  pack.texture_package = false;
  auto path = samples::package_of(app.options().input, pack,
                                  "c" + std::to_string(cluster_triangles) + (textured ? "_textured" : ""));
  if (!path) return app.fail(path.error());
  auto package = streaming::Package::open(*path);
  if (!package) return app.fail(package.error());
  const streaming::PackageInfo& info = package->info();
  if (textured && !info.has_textures)
    return app.fail(make_error(path->string(),
                               "--textured: the package has no textures (pack it with ictinus-pack "
                               "--textures)"));

  // Instances on a square grid in the ground plane.
  std::vector<vec3> offsets;
  const int side = static_cast<int>(std::ceil(std::sqrt(double(instances))));
  const vec3 extent = info.bounds.extent();
  const float spacing = 1.25f * std::max(extent.x, extent.z);
  Aabb scene;
  for (int i = 0; i < instances; ++i) {
    offsets.push_back({spacing * (float(i % side) - 0.5f * float(side - 1)), 0.0f,
                       spacing * (float(i / side) - 0.5f * float(side - 1))});
    scene.expand(info.bounds.min + offsets.back());
    scene.expand(info.bounds.max + offsets.back());
  }

  pipeline::StreamerOptions options;
  options.residency.system_budget = std::uint64_t(system_mb * 1e6);
  options.residency.video_budget = std::uint64_t(video_mb * 1e6);
  options.residency.upload_budget = std::uint64_t(upload_mb * 1e6);
  options.residency.prefetch = !no_prefetch;
  options.textured = textured;
  options.loader.throttle_bytes_per_second = throttle_mb * 1e6;
  options.loader.latency_ms = latency_ms;
  LodBands bands{.s = 0.5f, .lod_count = info.lod_count};
  const float safe_k = LodBands::min_k(info.max_cluster_radius, bands.s);
  bands.k = safe_k;  // until the first frame chooses k from its camera
  const streaming::LodControlOptions control_options{.system_budget = options.residency.system_budget,
                                                     .video_budget = options.residency.video_budget,
                                                     .target_ms = target_ms,
                                                     .max_cluster_radius = info.max_cluster_radius};
  streaming::LodController control(control_options, bands);

  if (auto started = app.start(Sphere::around(scene)); !started) return app.fail(started.error());
  auto streamer = pipeline::GlStreamer::create(*package, options);
  if (!streamer) return app.fail(streamer.error());
  auto& s = **streamer;
  const float edge = pipeline::lod0_edge_length(info, s.coarse_buffer());
  // k: --lod-k raised to the safe k, else the screen's bound for the first frame's
  // camera (LOD 0's edges span --pixel-error pixels where LOD 0 ends), raised likewise.
  const auto choose_k = [&](const Camera& camera, int height) {
    if (k > 0.0f) {
      if (k >= safe_k)
        std::fprintf(stderr, "streaming_sample: k %g (--lod-k; the safe k is %g)\n", k, safe_k);
      else
        std::fprintf(stderr, "streaming_sample: k %g: --lod-k %g raised to the smallest safe k\n", safe_k, k);
      return std::max(k, safe_k);
    }
    return samples::screen_default_k("streaming_sample", edge, camera, height, pixel_error, info.max_cluster_radius,
                                     bands.s);
  };

  pipeline::StreamerFrameStats last;
  std::size_t reported = 0;  // load failures printed so far
  auto previous = std::chrono::steady_clock::now();
  const int rc = app.run(
      [&](const samples::Frame& frame, samples::FrameStats& stats) {
        if (pace_ms > 0.0) std::this_thread::sleep_until(previous + std::chrono::duration<double, std::milli>(pace_ms));
        const auto now = std::chrono::steady_clock::now();
        const float frame_ms = std::chrono::duration<float, std::milli>(now - previous).count();
        previous = now;
        const Camera& camera = frame.camera;
        if (frame.index == 0) {
          bands.k = choose_k(camera, frame.size.y);
          control = streaming::LodController(control_options, bands);
        }
        if (auto_lod && frame.index > 0)
          bands = control.update(
              {.system_bytes = s.demand().system_bytes, .video_bytes = s.demand().video_bytes, .frame_ms = frame_ms});
        // A warm start: the first view's buffers are loaded before it is drawn.
        if (frame.index == 0 && !s.prefill(camera, bands, offsets, 60.0) && s.load_failures().empty())
          std::fprintf(stderr,
                       "streaming_sample: warning: the first view's buffers do not all fit the budgets (or took "
                       "over 60 s)\n");
        s.update(camera, bands, offsets);
        samples::clear_frame();
        last = s.draw(camera, bands, offsets, samples::shoulder_light(camera), frame.debug_view == "lod");
        samples::report_load_failures("streaming_sample", s.load_failures(), reported);
        stats.triangles = last.triangles;
        stats.draw_calls = last.draw_calls;
        const streaming::ResidencyStats& r = last.residency;
        stats.fields["system_bytes"] = r.system_bytes;
        stats.fields["video_bytes"] = r.video_bytes;
        stats.fields["system_budget"] = options.residency.system_budget;
        stats.fields["video_budget"] = options.residency.video_budget;
        stats.fields["resident_system_by_priority"] =
            std::vector<std::uint32_t>(r.resident_system, r.resident_system + 4);
        stats.fields["resident_video_by_priority"] = std::vector<std::uint32_t>(r.resident_video, r.resident_video + 4);
        stats.fields["unavailable"] = r.unavailable;
        stats.fields["loads_started"] = r.loads_started;
        stats.fields["uploads"] = r.uploads;
        stats.fields["load_errors"] = last.load_errors;
        stats.fields["clusters_via_cbh"] = last.clusters_via_cbh;
        stats.fields["clusters_streamed"] = last.clusters_streamed;
        stats.fields["textured"] = s.textured();
        stats.fields["lod_k"] = bands.k;
        stats.fields["lod_s"] = bands.s;
      },
      [&] {
        const streaming::ResidencyStats& r = last.residency;
        ImGui::Text("system %.1f / %.0f MB, video %.1f / %.0f MB", double(r.system_bytes) / 1e6, system_mb,
                    double(r.video_bytes) / 1e6, video_mb);
        ImGui::Text("resident by priority 3/2/1/0: video %u/%u/%u/%u", r.resident_video[3], r.resident_video[2],
                    r.resident_video[1], r.resident_video[0]);
        ImGui::Text("unavailable this frame: %u", r.unavailable);
        ImGui::Text("k %.3f  s %.2f", double(bands.k), double(bands.s));
        ImGui::Checkbox("automatic LOD control", &auto_lod);
      });
  return samples::streamed_exit_code("streaming_sample", rc, s.load_failures().size());
}
