// ictinus/gl/program.hpp: GLSL programs loaded from the shaders/ tree, with
// `#include "file"` resolved by the SDK (the same expansion the shader check
// feeds to glslang), `#define`s injected after `#version`, and compile errors
// rewritten to name the original file and line.
#pragma once

#include <ictinus/core/math.hpp>
#include <ictinus/core/result.hpp>
#include <ictinus/gl/objects.hpp>

#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace ictinus::gl {

// The folders `#include` and program files are looked up in, in order: the
// ICTINUS_SHADER_DIR environment variable; share/ictinus/shaders of the install
// prefix the running program lies in (<prefix>/bin), wherever that prefix was
// moved; the source tree's shaders/; the configured install's. A program outside
// the prefix passes its own folders, e.g. find_package's ${ictinus_SHADER_DIR}.
std::vector<std::filesystem::path> default_shader_dirs();

// A shader after include expansion. Each file gets a GLSL source-string number
// (its index in `files`) through `#line`, so a compiler's "3:17" means files[3], line 17.
struct ExpandedShader {
  std::string text;
  std::vector<std::filesystem::path> files;
};

// Expands `#include "name"` (relative to the including file, then to each of
// `dirs`), recursively, each file at most once per shader (later includes of it are
// skipped, like #pragma once). Defines are inserted as `#define NAME VALUE` after
// the `#version` line, which must come first. Pure C++: needs no GL context.
// Errors name file:line: missing include, include cycle, no #version.
Result<ExpandedShader> expand_shader(const std::filesystem::path& file, std::span<const std::filesystem::path> dirs,
                                     std::span<const std::pair<std::string, std::string>> defines = {});

// Rewrites compiler log lines that start with a source-string number ("0:12(3): error",
// "ERROR: 2:17: ...") to "file:line: ..." using `files`.
std::string map_shader_log(std::string_view log, std::span<const std::filesystem::path> files);

struct ShaderStage {
  GLenum stage;      // GL_VERTEX_SHADER, GL_FRAGMENT_SHADER, GL_COMPUTE_SHADER, ...
  std::string file;  // relative to the shader dirs, e.g. "viewer/mesh.vert"
};

class Program {
 public:
  Program() = default;
  ~Program();
  Program(Program&& o) noexcept : id_(std::exchange(o.id_, 0)), active_(std::move(o.active_)) {}
  Program& operator=(Program&& o) noexcept;
  Program(const Program&) = delete;
  Program& operator=(const Program&) = delete;

  // Compiles and links the stages. Errors carry the mapped compiler or linker log.
  static Result<Program> load(std::span<const ShaderStage> stages,
                              std::span<const std::pair<std::string, std::string>> defines = {},
                              std::span<const std::filesystem::path> dirs = {});  // empty: default_shader_dirs()

  GLuint id() const { return id_; }
  void use() const { glUseProgram(id_); }

  // Uniforms by explicit location (every shader declares layout(location = N)).
  // A location the linked program does not use (another variant's uniform, or one
  // the compiler removed) is skipped, so one set of calls serves every variant.
  void set(GLint location, float v) const {
    if (active(location)) glProgramUniform1f(id_, location, v);
  }
  void set(GLint location, int v) const {
    if (active(location)) glProgramUniform1i(id_, location, v);
  }
  void set(GLint location, std::uint32_t v) const {
    if (active(location)) glProgramUniform1ui(id_, location, v);
  }
  void set(GLint location, const glm::uvec4& v) const {
    if (active(location)) glProgramUniform4uiv(id_, location, 1, &v.x);
  }
  void set(GLint location, const vec2& v) const {
    if (active(location)) glProgramUniform2fv(id_, location, 1, &v.x);
  }
  void set(GLint location, const vec3& v) const {
    if (active(location)) glProgramUniform3fv(id_, location, 1, &v.x);
  }
  void set(GLint location, const vec4& v) const {
    if (active(location)) glProgramUniform4fv(id_, location, 1, &v.x);
  }
  void set(GLint location, const mat3& m) const {
    if (active(location)) glProgramUniformMatrix3fv(id_, location, 1, GL_FALSE, &m[0][0]);
  }
  void set(GLint location, const mat4& m) const {
    if (active(location)) glProgramUniformMatrix4fv(id_, location, 1, GL_FALSE, &m[0][0]);
  }
  bool active(GLint location) const {
    return location >= 0 && static_cast<std::size_t>(location) < active_.size() && active_[location];
  }

 private:
  explicit Program(GLuint id) : id_(id) {}
  GLuint id_ = 0;
  std::vector<bool> active_;  // by uniform location
};

}  // namespace ictinus::gl
