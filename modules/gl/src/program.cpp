// Shader programs: the SDK's own #include expansion (so the runtime and the
// glslang shader check compile exactly the same text) and error logs mapped back
// to file:line through GLSL's `#line <line> <source-string>`.
#include <ictinus/gl/program.hpp>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>

namespace ictinus::gl {

namespace fs = std::filesystem;

std::vector<fs::path> default_shader_dirs() {
  std::vector<fs::path> dirs;
  if (const char* env = std::getenv("ICTINUS_SHADER_DIR"); env && *env) dirs.emplace_back(env);
  std::error_code ec;
  // An installed program's own copy, wherever the install prefix was moved:
  // <prefix>/bin/program finds <prefix>/share/ictinus/shaders.
  const fs::path program = fs::read_symlink("/proc/self/exe", ec);
  const fs::path beside = ec ? fs::path() : (program.parent_path() / ICTINUS_SHADER_DIR_FROM_BINDIR).lexically_normal();
  for (const fs::path& dir : {beside, fs::path(ICTINUS_SOURCE_SHADER_DIR), fs::path(ICTINUS_INSTALL_SHADER_DIR)})
    if (!dir.empty() && fs::is_directory(dir, ec) && std::find(dirs.begin(), dirs.end(), dir) == dirs.end())
      dirs.push_back(dir);
  return dirs;
}

namespace {

std::string_view trim_left(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  return s;
}

// `#include "name"` → name; anything else → empty.
std::string_view include_target(std::string_view line) {
  line = trim_left(line);
  if (!line.starts_with('#')) return {};
  line = trim_left(line.substr(1));
  if (!line.starts_with("include")) return {};
  line = trim_left(line.substr(7));
  if (line.size() < 2 || line.front() != '"') return {};
  const auto close = line.find('"', 1);
  return close == std::string_view::npos ? std::string_view{} : line.substr(1, close - 1);
}

struct Expander {
  std::span<const fs::path> dirs;
  std::span<const std::pair<std::string, std::string>> defines;
  ExpandedShader result;
  std::vector<fs::path> stack;  // canonical paths being expanded, for cycle errors

  std::optional<fs::path> resolve(const fs::path& from, std::string_view name) const {
    std::error_code ec;
    if (fs::path local = from.parent_path() / name; fs::is_regular_file(local, ec)) return local;
    for (const fs::path& dir : dirs)
      if (fs::path p = dir / name; fs::is_regular_file(p, ec)) return p;
    return std::nullopt;
  }

  Result<void> expand(const fs::path& file, bool root) {
    std::ifstream in(file, std::ios::binary);
    if (!in) return Error{file.string() + ": cannot read shader"};
    const int index = static_cast<int>(result.files.size());
    result.files.push_back(file);
    stack.push_back(fs::weakly_canonical(file));
    if (!root) result.text += "#line 1 " + std::to_string(index) + "\n";

    bool seen_version = !root;
    std::string line;
    for (int number = 1; std::getline(in, line); ++number) {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      const std::string where = file.string() + ":" + std::to_string(number);
      if (std::string_view name = include_target(line); !name.empty()) {
        if (!seen_version) return Error{where + ": #include before #version"};
        const auto target = resolve(file, name);
        if (!target) return Error{where + ": cannot find include \"" + std::string(name) + "\""};
        const fs::path canonical = fs::weakly_canonical(*target);
        for (const fs::path& open : stack)
          if (open == canonical) return Error{where + ": include cycle through \"" + std::string(name) + "\""};
        bool already = false;
        for (const fs::path& done : result.files) already = already || fs::weakly_canonical(done) == canonical;
        if (!already) {
          if (auto r = expand(*target, false); !r) return r;
          result.text += "#line " + std::to_string(number + 1) + " " + std::to_string(index) + "\n";
        } else {
          result.text += "\n";  // keeps the line count without a #line
        }
        continue;
      }
      result.text += line;
      result.text += '\n';
      if (!seen_version && trim_left(line).starts_with("#version")) {
        seen_version = true;
        for (const auto& [name, value] : defines) result.text += "#define " + name + " " + value + "\n";
        if (!defines.empty()) result.text += "#line " + std::to_string(number + 1) + " 0\n";
      }
    }
    if (!seen_version) return Error{file.string() + ": no #version line"};
    stack.pop_back();
    return {};
  }
};

std::optional<int> parse_int(std::string_view& s) {
  int value = 0;
  std::size_t n = 0;
  while (n < s.size() && std::isdigit(static_cast<unsigned char>(s[n]))) value = value * 10 + (s[n++] - '0');
  if (n == 0) return std::nullopt;
  s.remove_prefix(n);
  return value;
}

}  // namespace

Result<ExpandedShader> expand_shader(const fs::path& file, std::span<const fs::path> dirs,
                                     std::span<const std::pair<std::string, std::string>> defines) {
  Expander e{dirs, defines, {}, {}};
  if (auto r = e.expand(file, true); !r) return r.error();
  return std::move(e.result);
}

std::string map_shader_log(std::string_view log, std::span<const fs::path> files) {
  std::string out;
  std::istringstream lines{std::string(log)};
  std::string line;
  while (std::getline(lines, line)) {
    std::string_view rest = line;
    std::string prefix;
    for (std::string_view tag : {"ERROR: ", "WARNING: "}) {
      if (rest.starts_with(tag)) {
        prefix = std::string(tag);
        rest.remove_prefix(tag.size());
      }
    }
    // Mesa "S:L(C): ...", NVIDIA "S(L) : ...", glslang "S:L: ...".
    std::string_view cursor = rest;
    const auto source = parse_int(cursor);
    std::optional<int> number;
    if (source && !cursor.empty() && (cursor.front() == ':' || cursor.front() == '(')) {
      const char open = cursor.front();
      cursor.remove_prefix(1);
      number = parse_int(cursor);
      if (number && open == '(' && cursor.starts_with(")")) cursor.remove_prefix(1);
      if (number && cursor.starts_with("(")) {  // Mesa's column
        const auto close = cursor.find(')');
        if (close != std::string_view::npos) cursor.remove_prefix(close + 1);
      }
    }
    if (number && *source >= 0 && static_cast<std::size_t>(*source) < files.size()) {
      out += prefix + files[*source].string() + ":" + std::to_string(*number) + std::string(cursor);
    } else {
      out += line;
    }
    out += '\n';
  }
  return out;
}

Program::~Program() {
  if (id_) glDeleteProgram(id_);
}

Program& Program::operator=(Program&& o) noexcept {
  if (this != &o) {
    if (id_) glDeleteProgram(id_);
    id_ = std::exchange(o.id_, 0);
    active_ = std::move(o.active_);
  }
  return *this;
}

namespace {

// Whether a uniform of GL type `type` is a sampler or an image (GL 4.5's opaque types, by their enum ranges).
bool is_opaque(GLenum type) {
  const auto in = [type](GLenum first, GLenum last) { return type >= first && type <= last; };
  return in(GL_SAMPLER_1D, GL_SAMPLER_2D_RECT_SHADOW) ||           // classic samplers
         in(GL_SAMPLER_1D_ARRAY, GL_SAMPLER_CUBE_SHADOW) ||        // array and shadow samplers
         in(GL_INT_SAMPLER_1D, GL_UNSIGNED_INT_SAMPLER_BUFFER) ||  // integer samplers (after the uvec types)
         in(GL_SAMPLER_CUBE_MAP_ARRAY, GL_UNSIGNED_INT_SAMPLER_CUBE_MAP_ARRAY) ||
         in(GL_IMAGE_1D, GL_UNSIGNED_INT_IMAGE_2D_MULTISAMPLE_ARRAY) ||  // images
         in(GL_SAMPLER_2D_MULTISAMPLE, GL_UNSIGNED_INT_SAMPLER_2D_MULTISAMPLE_ARRAY) ||
         type == GL_UNSIGNED_INT_ATOMIC_COUNTER;
}

std::string info_log(GLuint object, bool is_program) {
  GLint length = 0;
  is_program ? glGetProgramiv(object, GL_INFO_LOG_LENGTH, &length) : glGetShaderiv(object, GL_INFO_LOG_LENGTH, &length);
  std::string log(static_cast<std::size_t>(std::max(length, 1)), '\0');
  is_program ? glGetProgramInfoLog(object, length, nullptr, log.data())
             : glGetShaderInfoLog(object, length, nullptr, log.data());
  log.resize(std::strlen(log.c_str()));
  return log;
}

// A compiler log is many lines; an Error is one. Keep the first few diagnostics.
std::string first_lines(const std::string& log, int count) {
  std::string out;
  std::istringstream in(log);
  std::string line;
  for (int i = 0; i < count && std::getline(in, line);) {
    if (line.empty()) continue;
    out += (out.empty() ? "" : " | ") + line;
    ++i;
  }
  return out;
}

}  // namespace

Result<Program> Program::load(std::span<const ShaderStage> stages,
                              std::span<const std::pair<std::string, std::string>> defines,
                              std::span<const fs::path> dirs) {
  const std::vector<fs::path> fallback = dirs.empty() ? default_shader_dirs() : std::vector<fs::path>{};
  if (dirs.empty()) dirs = fallback;

  Program program(glCreateProgram());
  std::vector<GLuint> shaders;
  auto cleanup = [&] {
    for (GLuint s : shaders) glDeleteShader(s);
  };
  std::string names;
  for (const ShaderStage& stage : stages) {
    names += (names.empty() ? "" : " + ") + stage.file;
    std::optional<fs::path> path;
    std::error_code ec;
    for (const fs::path& dir : dirs)
      if (!path && fs::is_regular_file(dir / stage.file, ec)) path = dir / stage.file;
    if (!path) {
      cleanup();
      return Error{stage.file + ": shader not found in the shader folders (set ICTINUS_SHADER_DIR)"};
    }
    auto expanded = expand_shader(*path, dirs, defines);
    if (!expanded) {
      cleanup();
      return expanded.error();
    }
    const GLuint shader = glCreateShader(stage.stage);
    shaders.push_back(shader);
    const char* text = expanded->text.c_str();
    glShaderSource(shader, 1, &text, nullptr);
    glCompileShader(shader);
    GLint ok = GL_FALSE;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      const std::string log = map_shader_log(info_log(shader, false), expanded->files);
      cleanup();
      return Error{stage.file + ": compile failed: " + first_lines(log, 4)};
    }
    glAttachShader(program.id_, shader);
  }
  glLinkProgram(program.id_);
  cleanup();
  GLint linked = GL_FALSE;
  glGetProgramiv(program.id_, GL_LINK_STATUS, &linked);
  if (!linked) return Error{names + ": link failed: " + first_lines(info_log(program.id_, true), 4)};

  GLint uniforms = 0, longest = 0;
  glGetProgramiv(program.id_, GL_ACTIVE_UNIFORMS, &uniforms);
  glGetProgramiv(program.id_, GL_ACTIVE_UNIFORM_MAX_LENGTH, &longest);
  std::string name(static_cast<std::size_t>(std::max(longest, 1)), '\0');
  for (GLint i = 0; i < uniforms; ++i) {
    GLsizei length = 0;
    glGetActiveUniformName(program.id_, static_cast<GLuint>(i), longest, &length, name.data());
    const GLint location = glGetUniformLocation(program.id_, std::string(name.data(), length).c_str());
    if (location < 0) continue;  // in a block: not set by location
    // Samplers and images take their units from layout(binding) and are never set
    // through set(); left out, so a set() meant for a location this program does not
    // use (one program's uniform list applied to another's shaders) cannot land on a
    // sampler the linker put there and rebind it.
    const GLuint index = static_cast<GLuint>(i);
    GLint type = 0;
    glGetActiveUniformsiv(program.id_, 1, &index, GL_UNIFORM_TYPE, &type);
    if (is_opaque(GLenum(type))) continue;
    // An array's elements take consecutive locations from its first.
    GLint elements = 1;
    glGetActiveUniformsiv(program.id_, 1, &index, GL_UNIFORM_SIZE, &elements);
    const auto last = static_cast<std::size_t>(location + std::max(elements, 1) - 1);
    if (program.active_.size() <= last) program.active_.resize(last + 1, false);
    for (std::size_t l = static_cast<std::size_t>(location); l <= last; ++l) program.active_[l] = true;
  }
  return program;
}

}  // namespace ictinus::gl
