// stream_polygons (ictinus/core/polygon_stream.hpp): the dispatch by extension to
// the one parser of each format (read_ply.cpp, read_obj.cpp, read_off.cpp), and
// glTF's stream, read whole through tinygltf (read_gltf.cpp) and then delivered.
#include <ictinus/core/polygon_stream.hpp>

#include "mesh_formats.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>
#include <utility>

namespace ictinus {
namespace detail {

std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

Result<void> check_readable(const std::filesystem::path& path, std::string_view subject) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return make_error(subject, "no such file");
  if (!std::filesystem::is_regular_file(path, ec)) return make_error(subject, "not a regular file");
  if (std::FILE* readable = std::fopen(path.c_str(), "rb"))
    std::fclose(readable);
  else
    return make_error(subject, std::string("cannot open: ") + std::strerror(errno));  // "Permission denied"
  return {};
}

PolygonParser polygon_parser(std::string_view extension) {
  return extension == ".ply"   ? stream_ply
         : extension == ".obj" ? stream_obj
         : extension == ".off" ? stream_off
                               : nullptr;
}

}  // namespace detail

namespace {

// "5200 MB", or "503 kB" below 10 MB (a test's budget, or a small machine's).
std::string in_units(std::uint64_t bytes) {
  if (bytes >= 10'000'000) return std::to_string((bytes + 500'000) / 1'000'000) + " MB";
  return std::to_string((bytes + 500) / 1000) + " kB";
}

// glTF has no streaming reader: tinygltf takes the file whole, and its triangles
// are built before the first one can be delivered.
Result<void> stream_gltf(const std::filesystem::path& path, bool binary, std::string_view subject, PolygonSink& sink,
                         const PolygonStreamOptions& options, const Reporter& reporter) {
  if (options.max_memory_bytes > 0) {
    const std::uint64_t needs = detail::estimate_gltf_memory(path, binary, options.max_memory_bytes);
    if (needs > options.max_memory_bytes)
      return make_error(subject, "reading it needs about " + in_units(needs) +
                                     " in memory (tinygltf holds the whole file), over the budget of " +
                                     in_units(options.max_memory_bytes) + "; convert it to PLY to pack it out of core");
  }
  auto read = detail::read_gltf(path, binary, subject, reporter, /*geometry_only=*/true);
  if (!read) return read.error();
  const Mesh& mesh = *read;
  if (auto begun = sink.begin(mesh.vertex_count(), mesh.triangle_count()); !begun) return begun;
  const std::uint8_t attributes = (mesh.normals.empty() ? 0 : StreamVertex::kHasNormal) |
                                  (mesh.uvs.empty() ? 0 : StreamVertex::kHasUv) |
                                  (mesh.colors.empty() ? 0 : StreamVertex::kHasColor);
  for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
    StreamVertex vertex;
    vertex.position = mesh.positions[v];
    if (!mesh.normals.empty()) vertex.normal = mesh.normals[v];
    if (!mesh.uvs.empty()) vertex.uv = mesh.uvs[v];           // glTF's v is already 0 at the top
    if (!mesh.colors.empty()) vertex.color = mesh.colors[v];  // and its COLOR_0 linear
    vertex.attributes = attributes;
    if (auto delivered = sink.vertex(vertex); !delivered) return delivered;
  }
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t)
    if (auto delivered = sink.polygon(std::span(mesh.indices).subspan(3 * t, 3), {}, {}); !delivered) return delivered;
  return {};
}

}  // namespace

Result<void> stream_polygons(const std::filesystem::path& path, PolygonSink& sink, const PolygonStreamOptions& options,
                             const Reporter& reporter) {
  const std::string subject = path.string();
  if (auto readable = detail::check_readable(path, subject); !readable) return readable;
  const std::string ext = detail::lower_extension(path);
  if (const detail::PolygonParser parser = detail::polygon_parser(ext)) return parser(path, subject, sink, reporter);
  if (ext == ".gltf" || ext == ".glb") return stream_gltf(path, ext == ".glb", subject, sink, options, reporter);
  return make_error(subject, "unknown mesh extension '" + ext + "' (supported: " + detail::kReadableExtensions + ")");
}

}  // namespace ictinus
