// shader_check ROOT FILE: expands FILE (relative to ROOT) with the SDK's own
// #include expansion, compiles it to SPIR-V under OpenGL semantics with
// glslangValidator, and prints glslang's diagnostics mapped back to the original
// file:line. A line `// variant: NAME` in FILE adds a compile with NAME defined
// to 1, so #ifdef'd code is checked too. Exit 0 when every variant compiles.
#include <ictinus/gl/program.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <span>
#include <string>
#include <vector>

#include <unistd.h>

namespace fs = std::filesystem;

namespace {

bool compile(const fs::path& file, std::span<const fs::path> dirs,
             std::span<const std::pair<std::string, std::string>> defines, const std::string& variant) {
  auto expanded = ictinus::gl::expand_shader(file, dirs, defines);
  if (!expanded) {
    std::fprintf(stderr, "%s\n", expanded.error().message.c_str());
    return false;
  }

  // Same extension, so glslang picks the stage from the name.
  const fs::path scratch = fs::temp_directory_path() / ("ictinus_shader_check_" + std::to_string(::getpid()) + variant);
  fs::create_directories(scratch);
  const fs::path source = scratch / file.filename();
  std::ofstream(source, std::ios::binary) << expanded->text;
  const std::string command =
      "glslangValidator -G --target-env opengl -o " + (scratch / "out.spv").string() + " " + source.string() + " 2>&1";
  std::string log;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) {
    std::fprintf(stderr, "cannot run glslangValidator (install glslang-tools)\n");
    return false;
  }
  char buffer[4096];
  while (std::fgets(buffer, sizeof buffer, pipe)) log += buffer;
  const int status = pclose(pipe);
  fs::remove_all(scratch);

  // glslang names the main file by its path and included ones by #line source number.
  std::string mapped = ictinus::gl::map_shader_log(log, expanded->files);
  for (std::size_t pos; (pos = mapped.find(source.string())) != std::string::npos;)
    mapped.replace(pos, source.string().size(), file.string());
  if (!variant.empty()) std::printf("[variant %s]\n", variant.c_str());
  std::printf("%s", mapped.c_str());
  return status == 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: shader_check SHADER_ROOT FILE\n");
    return 1;
  }
  const fs::path root = argv[1];
  const fs::path file = root / argv[2];
  const fs::path dirs[] = {root};
  std::vector<std::string> variants = {""};
  {
    std::ifstream in(file);
    for (std::string line; std::getline(in, line);)
      if (line.rfind("// variant: ", 0) == 0) variants.push_back(line.substr(12));
  }
  int failures = 0;
  for (const std::string& variant : variants) {
    std::vector<std::pair<std::string, std::string>> defines;
    if (!variant.empty()) defines.emplace_back(variant, "1");
    failures += compile(file, dirs, defines, variant) ? 0 : 1;
  }
  return failures == 0 ? 0 : 1;
}
