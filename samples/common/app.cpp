#include "app.hpp"

#include <cli.hpp>

#include <ictinus/core/image.hpp>
#include <ictinus/core/image_io.hpp>
#include <ictinus/core/output_file.hpp>
#include <ictinus/gl/capture.hpp>
#include <ictinus/gl/gl.hpp>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>

namespace ictinus::samples {

namespace fs = std::filesystem;

namespace {

enum class CaptureKind { kNone, kLastFrame, kEveryFrame, kVideo };

CaptureKind capture_kind(const std::string& target) {
  if (target.empty()) return CaptureKind::kNone;
  const std::string ext = fs::path(target).extension().string();
  if (ext == ".png") return CaptureKind::kLastFrame;
  if (ext == ".mp4") return CaptureKind::kVideo;
  std::error_code ec;
  if (target.back() == '/' || fs::is_directory(target, ec)) return CaptureKind::kEveryFrame;
  return CaptureKind::kNone;
}

struct Summary {
  double mean = 0, p50 = 0, p95 = 0, max = 0;
};

Summary summarize(std::vector<double> v) {
  Summary s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  s.p50 = v[v.size() / 2];
  s.p95 = v[std::min(v.size() - 1, static_cast<std::size_t>(0.95 * static_cast<double>(v.size())))];
  s.max = v.back();
  return s;
}

nlohmann::json to_json(const Summary& s) { return {{"mean", s.mean}, {"p50", s.p50}, {"p95", s.p95}, {"max", s.max}}; }

}  // namespace

App::App(std::string name, std::string description)
    : name_(std::move(name)), cli_(std::make_unique<CLI::App>(description, name_)) {
  cli::show_defaults(*cli_);
}

App::~App() = default;

std::optional<int> App::parse(int argc, char** argv) {
  CLI::App& cli = *cli_;
  cli.add_option("input", options_.input, input_help_)->required(input_required_);
  cli.add_flag("--headless", options_.headless, "render offscreen through EGL, no window (implied without a display)");
  std::string size = "1280x720";
  cli.add_option("--size", size, "render size WxH")->default_str("1280x720");
  cli.add_option("--frames", options_.frames,
                 "frames to render; headless default: the camera path at 30 fps, 120 for a video, else 1; "
                 "windowed default: until the window closes")
      ->check(CLI::Range(0, 10000000));
  cli.add_option("--camera-path", options_.camera_path,
                 "JSON camera path (docs/file_formats.md), sampled evenly over --frames");
  cli.add_option("--capture", options_.capture, "out.png (last frame) | out_dir/ (every frame) | out.mp4 (video)");
  cli.add_option("--stats", options_.stats, "write per-frame statistics (JSON) to this file");
  cli::add_source_frame(cli, options_.frame, "a mesh input's");
  auto* debug = cli.add_option("--debug-view", options_.debug_view, "debug visualisation");
  if (!debug_views_.empty())
    debug->check(CLI::IsMember(debug_views_));
  else
    debug->check(CLI::IsMember(std::vector<std::string>{}));
  cli.footer("Exit status: 0 on success, 1 with one line on stderr naming the input and the problem.");

  if (auto exit = cli::parse(cli, argc, argv)) return *exit;

  int w = 0, h = 0;
  char extra = 0;
  if (std::sscanf(size.c_str(), "%dx%d%c", &w, &h, &extra) != 2 || w <= 0 || h <= 0)
    return fail(make_error("--size " + size, "expected WxH, e.g. 1280x720"));
  if (w > 16384 || h > 16384) return fail(make_error("--size " + size, "is larger than 16384 pixels a side"));
  options_.size = {w, h};
  if (!options_.capture.empty() && capture_kind(options_.capture) == CaptureKind::kNone)
    return fail(make_error("--capture " + options_.capture, "expected out.png, out_dir/ or out.mp4"));
  if (options_.camera_path.empty()) options_.camera_path = default_camera_path_;
  if (!options_.camera_path.empty()) {
    auto path = CameraPath::load(options_.camera_path);
    if (!path) return fail(path.error());
    path_ = std::move(*path);
  } else if (default_path_) {
    path_ = default_path_;
  }
  if (!options_.headless && !gl::display_available()) options_.headless = true;
  return std::nullopt;
}

int App::fail(const Error& error) const {
  std::fprintf(stderr, "%s: %s\n", name_.c_str(), error.message.c_str());
  return 1;
}

Result<void> App::start(const Sphere& scene) {
  scene_ = scene;
  gl::ContextOptions context_options;
  context_options.headless = options_.headless;
  context_options.size = options_.size;
  context_options.title = "Ictinus — " + name_;
  auto context = gl::Context::create(context_options, Reporter::stderr_reporter());
  if (!context) return context.error();
  context_ = std::move(*context);
  auto target = gl::Framebuffer::create(options_.size.x, options_.size.y);
  if (!target) return target.error();
  target_ = std::move(*target);

  const Camera start = Camera::framing(scene_, glm::radians(45.0f), float(options_.size.x) / float(options_.size.y));
  orbit_ = OrbitController::looking_at(start);
  fly_ = FlyController::looking_at(start);

  if (!context_->headless()) {
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;
    ImGui_ImplGlfw_InitForOpenGL(context_->window(), true);
    ImGui_ImplOpenGL3_Init("#version 450");
  }
  return {};
}

Camera App::frame_camera(int index, int count) {
  const float aspect = float(options_.size.x) / float(options_.size.y);
  if (path_ && (context_->headless() || follow_path_)) {
    // A window without --frames plays the path in real time, looping.
    const float duration = path_->end_time() - path_->start_time();
    const float time =
        count > 0 ? path_->frame_time(index, count)
        : duration > 0.0f
            ? path_->start_time() +
                  std::fmod(std::chrono::duration<float>(std::chrono::steady_clock::now() - run_start_).count(),
                            duration)
            : path_->start_time();
    return path_->camera(time, scene_, aspect);
  }
  Camera c = Camera::framing(scene_, glm::radians(45.0f), aspect);
  if (context_->headless()) {
    // Turntable: one full turn over the run, starting at the framing view.
    OrbitController turn = orbit_;
    if (count > 1) turn.rotate(2.0f * kPi * float(index) / float(count), 0.0f);
    turn.apply(c);
  } else {
    flying_ ? fly_.apply(c) : orbit_.apply(c);
  }
  c.fit_depth_range(scene_);
  return c;
}

int App::run(const RenderFunction& render, const HudFunction& hud, const PrepareFunction& prepare,
             const MeasureFunction& measure) {
  const bool headless = context_->headless();
  int count = options_.frames;
  const CaptureKind capture = capture_kind(options_.capture);
  if (count == 0 && headless) {
    if (path_)
      count = std::max(1, int(std::lround((path_->end_time() - path_->start_time()) * 30.0f)) + 1);
    else
      count = capture == CaptureKind::kVideo ? 120 : 1;
  }

  std::unique_ptr<gl::VideoWriter> video;
  if (capture == CaptureKind::kVideo) {
    auto opened = gl::VideoWriter::open(options_.capture, options_.size.x, options_.size.y);
    if (!opened) return fail(opened.error());
    video = std::move(*opened);
  }
  if (capture == CaptureKind::kEveryFrame) {
    std::error_code ec;
    fs::create_directories(options_.capture, ec);
    if (ec) return fail(make_error("--capture " + options_.capture, "cannot create folder: " + ec.message()));
  }

  run_start_ = std::chrono::steady_clock::now();
  std::vector<gl::GpuTimer::Sample> gpu_samples;
  std::vector<double> cpu_ms;
  double last_cpu_ms = 0.0, last_gpu_ms = 0.0;
  FrameStats last;
  bool show_hud = true;
  double last_mouse_x = 0, last_mouse_y = 0;
  if (!headless) glfwGetCursorPos(context_->window(), &last_mouse_x, &last_mouse_y);
  auto previous = std::chrono::steady_clock::now();
  std::array<bool, GLFW_KEY_LAST + 1> key_was_down{};
  auto key_pressed = [&](int key) {  // true on the frame the key goes down
    const bool down = glfwGetKey(context_->window(), key) == GLFW_PRESS;
    const bool pressed = down && !key_was_down[key];
    key_was_down[key] = down;
    return pressed;
  };

  for (int i = 0; count == 0 || i < count; ++i) {
    if (!headless) {
      context_->poll_events();
      if (context_->should_close()) break;
      GLFWwindow* w = context_->window();
      const auto now = std::chrono::steady_clock::now();
      const float dt = std::chrono::duration<float>(now - previous).count();
      previous = now;
      double mx = 0, my = 0;
      glfwGetCursorPos(w, &mx, &my);
      const float dx = float(mx - last_mouse_x) * 0.005f, dy = float(my - last_mouse_y) * 0.005f;
      last_mouse_x = mx;
      last_mouse_y = my;
      const bool mouse_free = !ImGui::GetIO().WantCaptureMouse;
      if (glfwGetKey(w, GLFW_KEY_ESCAPE) == GLFW_PRESS) glfwSetWindowShouldClose(w, GLFW_TRUE);
      if (key_pressed(GLFW_KEY_TAB)) flying_ = !flying_;
      if (path_ && key_pressed(GLFW_KEY_P)) {  // leave the path where it is, flying; or go back to it
        follow_path_ = !follow_path_;
        if (!follow_path_) {
          fly_ = FlyController::looking_at(last_camera_);
          flying_ = true;
        }
      }
      if (key_pressed(GLFW_KEY_F1)) show_hud = !show_hud;
      if (mouse_free && glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS) {
        flying_ ? fly_.rotate(-dx, -dy) : orbit_.rotate(-dx, dy);
      }
      if (mouse_free) orbit_.zoom(std::pow(0.9f, ImGui::GetIO().MouseWheel));
      if (flying_) {
        const float speed = scene_.radius * dt * (glfwGetKey(w, GLFW_KEY_LEFT_SHIFT) ? 1.0f : 0.25f);
        auto key = [&](int k) { return glfwGetKey(w, k) == GLFW_PRESS ? 1.0f : 0.0f; };
        fly_.move(speed * vec3(key(GLFW_KEY_D) - key(GLFW_KEY_A), key(GLFW_KEY_E) - key(GLFW_KEY_Q),
                               key(GLFW_KEY_W) - key(GLFW_KEY_S)));
      }
    }

    const Camera camera = frame_camera(i, count);
    last_camera_ = camera;
    const Frame frame{i, count, camera, options_.size, options_.debug_view};
    FrameStats stats;
    if (prepare) prepare(frame);
    const auto cpu_start = std::chrono::steady_clock::now();
    gpu_timer_.begin(i);
    target_->bind();
    render(frame, stats);
    gpu_timer_.end();
    last_cpu_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - cpu_start).count();
    cpu_ms.push_back(last_cpu_ms);
    gpu_timer_.collect(gpu_samples);
    if (!gpu_samples.empty()) last_gpu_ms = gpu_samples.back().milliseconds;
    if (measure) measure(frame, stats);

    nlohmann::json record = {{"frame", i},
                             {"cpu_ms", last_cpu_ms},
                             {"gpu_ms", nullptr},
                             {"triangles", stats.triangles},
                             {"draw_calls", stats.draw_calls}};
    record.update(stats.fields);
    frames_.push_back(std::move(record));
    last = std::move(stats);

    const bool last_frame = count != 0 && i == count - 1;
    if (capture == CaptureKind::kEveryFrame || capture == CaptureKind::kVideo ||
        (capture == CaptureKind::kLastFrame && last_frame)) {
      const Image8 pixels = gl::read_pixels(*target_);
      Result<void> written;
      if (video) {
        written = video->write(pixels);
      } else if (capture == CaptureKind::kEveryFrame) {
        char file[32];
        std::snprintf(file, sizeof file, "frame_%04d.png", i);
        written = save_png(fs::path(options_.capture) / file, pixels);
      } else {
        written = save_png(options_.capture, pixels);
      }
      if (!written) return fail(written.error());
    }

    if (!headless) {
      const ivec2 window = context_->framebuffer_size();
      glBlitNamedFramebuffer(target_->id(), 0, 0, 0, target_->width(), target_->height(), 0, 0, window.x, window.y,
                             GL_COLOR_BUFFER_BIT, GL_LINEAR);
      glBindFramebuffer(GL_FRAMEBUFFER, 0);
      glViewport(0, 0, window.x, window.y);
      ImGui_ImplOpenGL3_NewFrame();
      ImGui_ImplGlfw_NewFrame();
      ImGui::NewFrame();
      if (show_hud) {
        ImGui::SetNextWindowPos({10, 10}, ImGuiCond_FirstUseEver);
        ImGui::Begin(name_.c_str(), nullptr, ImGuiWindowFlags_AlwaysAutoResize);
        ImGui::Text("%s", context_->renderer().c_str());
        ImGui::Text("CPU %.2f ms   GPU %.2f ms", last_cpu_ms, last_gpu_ms);
        ImGui::Text("triangles %llu   draw calls %llu", static_cast<unsigned long long>(last.triangles),
                    static_cast<unsigned long long>(last.draw_calls));
        if (path_ && follow_path_) {
          ImGui::Text("camera path%s%s (P: free flight, F1: hide)", options_.camera_path.empty() ? "" : ": ",
                      options_.camera_path.c_str());
        } else {
          if (path_) ImGui::Text("P: back to the camera path");
          ImGui::Text("%s (Tab: %s, F1: hide)", flying_ ? "fly: WASD QE, drag to look" : "orbit: drag, wheel",
                      flying_ ? "orbit" : "fly");
        }
        if (hud) hud();
        ImGui::End();
      }
      ImGui::Render();
      ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
      context_->swap_buffers();
    }
  }

  gpu_timer_.finish(gpu_samples);
  for (const auto& s : gpu_samples)
    if (s.frame >= 0 && s.frame < static_cast<std::int64_t>(frames_.size()))
      frames_[s.frame]["gpu_ms"] = s.milliseconds;
  if (!headless) {
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
  }
  if (video) {
    if (auto finished = video->finish(); !finished) return fail(finished.error());
    std::printf("%s: wrote %d frames to %s\n", name_.c_str(), video->frames_written(), options_.capture.c_str());
  }
  if (auto written = write_stats(); !written) return fail(written.error());
  if (const std::uint64_t errors = context_->errors(); errors > 0)
    std::fprintf(stderr, "%s: warning: the frames raised %llu GL errors (the first of each kind is above)\n",
                 name_.c_str(), static_cast<unsigned long long>(errors));
  return 0;
}

Result<void> App::write_stats() const {
  if (options_.stats.empty()) return {};
  std::vector<double> cpu, gpu, triangles, draws;
  for (const auto& f : frames_) {
    cpu.push_back(f["cpu_ms"].get<double>());
    if (f["gpu_ms"].is_number()) gpu.push_back(f["gpu_ms"].get<double>());
    triangles.push_back(f["triangles"].get<double>());
    draws.push_back(f["draw_calls"].get<double>());
  }
  const nlohmann::json doc = {{"frames", frames_},
                              {"summary",
                               {{"sample", name_},
                                {"input", options_.input},
                                {"frames", frames_.size()},
                                {"size", {options_.size.x, options_.size.y}},
                                {"renderer", context_->renderer()},
                                {"platform", context_->platform()},
                                {"gl_errors", context_->errors()},
                                {"cpu_ms", to_json(summarize(cpu))},
                                {"gpu_ms", to_json(summarize(gpu))},
                                {"gpu_frames_measured", gpu.size()},
                                {"triangles_mean", summarize(triangles).mean},
                                {"draw_calls_mean", summarize(draws).mean}}}};
  return write_file(options_.stats, doc.dump(2) + "\n");
}

}  // namespace ictinus::samples
