// ictinus/gl/context.hpp: an OpenGL 4.5 core context, from a GLFW window or
// headless through EGL, behind one type.
//
// Headless never touches GLFW or a display: EGL_EXT_platform_device first
// (a GPU, or Mesa's software device), Mesa's surfaceless platform second. A
// headless context has no default framebuffer: render into a gl::Framebuffer.
// KHR_debug messages (when `debug` is set) go to the Reporter, each distinct
// message once; errors() counts every GL error they reported.
#pragma once

#include <ictinus/core/log.hpp>
#include <ictinus/core/math.hpp>
#include <ictinus/core/result.hpp>

#include <cstdint>
#include <memory>
#include <string>

struct GLFWwindow;

namespace ictinus::gl {

struct ContextOptions {
  bool headless = true;
  ivec2 size{1280, 720};  // window size; ignored headless
  std::string title = "Ictinus";
  bool debug = true;  // KHR_debug output to the Reporter (notifications dropped)
  bool vsync = true;
};

class Context {
 public:
  // Creates the context and makes it current on the calling thread.
  // Errors: no display (windowed), no EGL device or platform that gives 4.5 core
  // (headless), with the reason each attempt failed.
  static Result<std::unique_ptr<Context>> create(const ContextOptions& options, Reporter reporter = {});

  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  bool headless() const { return window_ == nullptr; }
  GLFWwindow* window() const { return window_; }             // null when headless
  const std::string& renderer() const { return renderer_; }  // "GL_VENDOR / GL_RENDERER / GL_VERSION"
  const std::string& platform() const { return platform_; }  // "glfw", "egl-device", "egl-surfaceless"
  // GL errors (GL_DEBUG_TYPE_ERROR) raised so far; 0 when the context has no debug output.
  std::uint64_t errors() const;

  struct Debug;  // what the debug callback reaches (context.cpp)

  // Windowed only; no-ops headless.
  bool should_close() const;
  void swap_buffers();
  void poll_events();
  ivec2 framebuffer_size() const;

 private:
  Context() = default;
  struct Egl;
  GLFWwindow* window_ = nullptr;
  std::unique_ptr<Egl> egl_;
  std::unique_ptr<Debug> debug_;  // stable address for the debug callback
  std::string renderer_;
  std::string platform_;
};

// True when a window can be opened: a DISPLAY or WAYLAND_DISPLAY is set.
bool display_available();

}  // namespace ictinus::gl
