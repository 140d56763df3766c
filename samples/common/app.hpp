// samples/common/app.hpp: the shallow frame loop every sample shares.
//
// It owns what is the same in every sample and nothing else: the common options
// (--headless --size --frames --camera-path --capture --stats --debug-view and the
// positional input), the context and an offscreen render target of --size, the
// camera (a path, a turntable when headless, orbit/fly controls when windowed),
// CPU and GPU frame times, capture to PNG/folder/MP4, the stats JSON and the HUD.
// A sample adds its own options to cli(), loads its data, then calls run() with
// a function that draws one frame into the bound target.
//
//   App app("viewer", "Renders any mesh ...");
//   app.set_debug_views({"normals", "wireframe", "backfaces"});
//   if (auto exit = app.parse(argc, argv)) return *exit;
//   ... load the input, app.fail(error) on bad input ...
//   if (auto started = app.start(bounds); !started) return app.fail(started.error());
//   ... create GL resources ...
//   return app.run([&](const Frame& frame, FrameStats& stats) { ... });
#pragma once

#include "camera_path.hpp"

#include <ictinus/core/camera.hpp>
#include <ictinus/core/frame.hpp>
#include <ictinus/core/mesh_io.hpp>
#include <ictinus/core/result.hpp>
#include <ictinus/gl/context.hpp>
#include <ictinus/gl/objects.hpp>
#include <ictinus/gl/timer.hpp>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace ictinus::samples {

struct Options {
  std::string input;      // the positional argument: a mesh or package
  bool headless = false;  // also forced when no display is available
  ivec2 size{1280, 720};
  int frames = 0;  // 0: headless picks (see --help); windowed runs until closed
  std::string camera_path;
  std::string capture;  // out.png | out_dir/ | out.mp4
  std::string stats;
  std::string debug_view;  // one of the sample's debug views, or empty
  SourceFrame frame;       // --up, --units: a mesh input's frame (a package is in the SDK's already)
};

struct Frame {
  int index = 0;
  int count = 0;  // 0 when windowed without --frames
  const Camera& camera;
  ivec2 size;
  const std::string& debug_view;
};

struct FrameStats {
  std::uint64_t triangles = 0;  // as submitted
  std::uint64_t draw_calls = 0;
  nlohmann::json fields = nlohmann::json::object();  // the sample's own per-frame fields
};

// What every sample draws with, so their images compare pixel for pixel.
inline constexpr vec4 kBackground{0.07f, 0.08f, 0.10f, 1.0f};
// Clears the bound target to kBackground and depth 1.
inline void clear_frame() {
  glClearColor(kBackground.x, kBackground.y, kBackground.z, kBackground.w);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
}
// A key light over the camera's right shoulder, in world space.
inline vec3 shoulder_light(const Camera& camera) {
  const vec3 to_eye = -camera.forward();
  const vec3 right = glm::normalize(glm::cross(camera.up, to_eye));
  return glm::normalize(0.6f * to_eye + 0.7f * camera.up + 0.6f * right);
}

class App {
 public:
  App(std::string name, std::string description);
  ~App();

  CLI::App& cli() { return *cli_; }
  // How to load the input mesh: into the SDK's frame from --up and --units.
  MeshLoadOptions mesh_load_options() const {
    MeshLoadOptions o;
    o.frame = options_.frame;
    return o;
  }
  void set_debug_views(std::vector<std::string> views) { debug_views_ = std::move(views); }
  // `required = false`: the sample has a built-in scene; options().input is then empty.
  void set_input_help(std::string help, bool required = true) {
    input_help_ = std::move(help);
    input_required_ = required;
  }
  // The camera path used when --camera-path is not given (default: none).
  void set_default_camera_path(std::string path) { default_camera_path_ = std::move(path); }
  // The same with a path the sample made itself (not a file).
  void set_default_camera_path(CameraPath path) { default_path_ = std::move(path); }

  // Parses the command line. Returns an exit code when the program should stop
  // now (0 after --help, 1 after printing the one-line reason for bad options).
  std::optional<int> parse(int argc, char** argv);
  const Options& options() const { return options_; }

  // Opens the context (headless when asked or when there is no display) and the
  // render target; `scene` frames the default camera and denormalizes paths.
  Result<void> start(const Sphere& scene);

  using RenderFunction = std::function<void(const Frame&, FrameStats&)>;
  using HudFunction = std::function<void()>;  // extra ImGui widgets, windowed only
  // Work before a frame that its times must not include (waiting for data in an
  // offline render, say); called before the frame's timers start.
  using PrepareFunction = std::function<void(const Frame&)>;
  // Stats that cost work the frame itself does not need (reading its depth back,
  // say); called after the frame's timers stop, with its target still bound.
  using MeasureFunction = std::function<void(const Frame&, FrameStats&)>;
  // Runs the frames; returns the process exit code.
  int run(const RenderFunction& render, const HudFunction& hud = {}, const PrepareFunction& prepare = {},
          const MeasureFunction& measure = {});
  bool writes_stats() const { return !options_.stats.empty(); }

  // Prints "<sample>: <message>" on one stderr line; returns 1.
  int fail(const Error& error) const;

 private:
  Camera frame_camera(int index, int count);
  Result<void> write_stats() const;

  std::string name_;
  std::unique_ptr<CLI::App> cli_;
  std::vector<std::string> debug_views_;
  std::string input_help_ = "mesh file (.ply .obj .off .gltf .glb)";
  bool input_required_ = true;
  std::string default_camera_path_;
  std::optional<CameraPath> default_path_;
  Options options_;
  std::optional<CameraPath> path_;
  Sphere scene_;
  std::unique_ptr<gl::Context> context_;
  std::optional<gl::Framebuffer> target_;
  gl::GpuTimer gpu_timer_;
  OrbitController orbit_;
  FlyController fly_;
  bool flying_ = false;
  bool follow_path_ = true;  // windowed with a path: P leaves it for free flight
  Camera last_camera_;
  std::chrono::steady_clock::time_point run_start_;
  nlohmann::json frames_ = nlohmann::json::array();
};

}  // namespace ictinus::samples
