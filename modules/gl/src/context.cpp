// Context creation: a GLFW window, or headless EGL without any display.
//
// Headless order (docs/architecture.md, "Headless rendering"): EGL_EXT_platform_device,
// hardware devices before Mesa's software one, then EGL_MESA_platform_surfaceless. Each
// attempt that fails says why, so "no context" is never a mystery.
#include <ictinus/gl/context.hpp>
#include <ictinus/gl/gl.hpp>

#include <epoxy/egl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <set>
#include <string>
#include <vector>

namespace ictinus::gl {

struct Context::Egl {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
};

// What the debug callback reaches: where messages go, which were said, how many errors.
struct Context::Debug {
  Reporter reporter;
  std::set<GLuint> said;  // message ids already reported (a message per draw would flood the log)
  std::uint64_t errors = 0;
};

namespace {

void GLAPIENTRY debug_message(GLenum, GLenum type, GLuint id, GLenum severity, GLsizei length, const GLchar* text,
                              const void* user) {
  if (severity == GL_DEBUG_SEVERITY_NOTIFICATION) return;
  auto* debug = static_cast<Context::Debug*>(const_cast<void*>(user));
  debug->errors += type == GL_DEBUG_TYPE_ERROR;
  if (!debug->said.insert(id).second) return;
  const LogLevel level = (type == GL_DEBUG_TYPE_ERROR || severity == GL_DEBUG_SEVERITY_HIGH) ? LogLevel::kError
                         : severity == GL_DEBUG_SEVERITY_MEDIUM                              ? LogLevel::kWarning
                                                                                             : LogLevel::kInfo;
  debug->reporter.message(level, std::string("GL: ") + std::string(text, length < 0 ? std::strlen(text) : length) +
                                     " (said once; later ones are counted)");
}

std::string gl_string(GLenum name) {
  const auto* s = reinterpret_cast<const char*>(glGetString(name));
  return s ? s : "?";
}

bool has_extension(const char* list, std::string_view name) {
  if (!list) return false;
  std::string_view all(list);
  for (std::size_t pos = 0; (pos = all.find(name, pos)) != std::string_view::npos; pos += name.size()) {
    const bool starts = pos == 0 || all[pos - 1] == ' ';
    const bool ends = pos + name.size() == all.size() || all[pos + name.size()] == ' ';
    if (starts && ends) return true;
  }
  return false;
}

// Initializes `display` and creates a current 4.5 core context on it without a surface.
Result<EGLContext> make_egl_context(EGLDisplay display, bool debug) {
  EGLint major = 0, minor = 0;
  if (!eglInitialize(display, &major, &minor)) return Error{"eglInitialize failed"};
  if (!has_extension(eglQueryString(display, EGL_EXTENSIONS), "EGL_KHR_surfaceless_context")) {
    eglTerminate(display);
    return Error{"no EGL_KHR_surfaceless_context"};
  }
  if (!eglBindAPI(EGL_OPENGL_API)) {
    eglTerminate(display);
    return Error{"eglBindAPI(EGL_OPENGL_API) failed"};
  }
  const EGLint config_attribs[] = {
      EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8, EGL_NONE};
  EGLConfig config = EGL_NO_CONFIG_KHR;
  EGLint count = 0;
  if (!eglChooseConfig(display, config_attribs, &config, 1, &count) || count == 0) config = EGL_NO_CONFIG_KHR;
  const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                    4,
                                    EGL_CONTEXT_MINOR_VERSION,
                                    5,
                                    EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                    EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                    EGL_CONTEXT_OPENGL_DEBUG,
                                    debug ? EGL_TRUE : EGL_FALSE,
                                    EGL_NONE};
  EGLContext context = eglCreateContext(display, config, EGL_NO_CONTEXT, context_attribs);
  if (context == EGL_NO_CONTEXT) {
    eglTerminate(display);
    return Error{"no OpenGL 4.5 core context (eglCreateContext error 0x" + std::to_string(eglGetError()) + ")"};
  }
  if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
    eglDestroyContext(display, context);
    eglTerminate(display);
    return Error{"eglMakeCurrent failed"};
  }
  return context;
}

}  // namespace

bool display_available() {
  const char* x11 = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  return (x11 && *x11) || (wayland && *wayland);
}

Result<std::unique_ptr<Context>> Context::create(const ContextOptions& options, Reporter reporter) {
  std::unique_ptr<Context> ctx(new Context());
  ctx->debug_ = std::make_unique<Debug>(Debug{std::move(reporter), {}, 0});

  if (options.headless) {
    std::string tried;
    auto attempt = [&](EGLDisplay display, const char* what) -> bool {
      if (display == EGL_NO_DISPLAY) {
        tried += std::string(tried.empty() ? "" : "; ") + what + ": no display";
        return false;
      }
      auto made = make_egl_context(display, options.debug);
      if (!made) {
        tried += std::string(tried.empty() ? "" : "; ") + what + ": " + made.error().message;
        return false;
      }
      ctx->egl_ = std::make_unique<Egl>(Egl{display, *made});
      return true;
    };

    const char* client_extensions = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (has_extension(client_extensions, "EGL_EXT_platform_device")) {
      EGLint count = 0;
      eglQueryDevicesEXT(0, nullptr, &count);
      std::vector<EGLDeviceEXT> devices(count);
      eglQueryDevicesEXT(count, devices.data(), &count);
      // Hardware first: Mesa lists its software rasterizer as a device too.
      std::stable_partition(devices.begin(), devices.end(), [](EGLDeviceEXT d) {
        return !has_extension(eglQueryDeviceStringEXT(d, EGL_EXTENSIONS), "EGL_MESA_device_software");
      });
      for (EGLDeviceEXT device : devices) {
        if (attempt(eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, device, nullptr), "EGL device")) {
          ctx->platform_ = "egl-device";
          break;
        }
      }
    } else {
      tried = "EGL_EXT_platform_device: not supported";
    }
    if (!ctx->egl_ && has_extension(client_extensions, "EGL_MESA_platform_surfaceless") &&
        attempt(eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr),
                "EGL surfaceless")) {
      ctx->platform_ = "egl-surfaceless";
    }
    if (!ctx->egl_) return Error{"headless OpenGL 4.5: no EGL platform worked (" + tried + ")"};
  } else {
    if (!glfwInit()) return Error{"window: GLFW could not initialize (is a display available? try --headless)"};
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    glfwWindowHint(GLFW_OPENGL_DEBUG_CONTEXT, options.debug ? GLFW_TRUE : GLFW_FALSE);
    ctx->window_ = glfwCreateWindow(options.size.x, options.size.y, options.title.c_str(), nullptr, nullptr);
    if (!ctx->window_) {
      glfwTerminate();
      return Error{"window: no OpenGL 4.5 core context from GLFW (try --headless)"};
    }
    glfwMakeContextCurrent(ctx->window_);
    glfwSwapInterval(options.vsync ? 1 : 0);
    ctx->platform_ = "glfw";
  }

  if (epoxy_gl_version() < 45) return Error{"OpenGL 4.5 core required, got " + gl_string(GL_VERSION)};
  ctx->renderer_ = gl_string(GL_VENDOR) + " / " + gl_string(GL_RENDERER) + " / " + gl_string(GL_VERSION);
  if (options.debug) {
    glEnable(GL_DEBUG_OUTPUT);
    glEnable(GL_DEBUG_OUTPUT_SYNCHRONOUS);  // messages arrive on the call that caused them
    glDebugMessageCallback(debug_message, ctx->debug_.get());
  }
  return ctx;
}

Context::~Context() {
  if (window_) {
    glfwDestroyWindow(window_);
    glfwTerminate();
  }
  if (egl_) {
    eglMakeCurrent(egl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(egl_->display, egl_->context);
    eglTerminate(egl_->display);
  }
}

std::uint64_t Context::errors() const { return debug_->errors; }

bool Context::should_close() const { return window_ && glfwWindowShouldClose(window_); }
void Context::swap_buffers() {
  if (window_) glfwSwapBuffers(window_);
}
void Context::poll_events() {
  if (window_) glfwPollEvents();
}
ivec2 Context::framebuffer_size() const {
  ivec2 size{0};
  if (window_) glfwGetFramebufferSize(window_, &size.x, &size.y);
  return size;
}

}  // namespace ictinus::gl
