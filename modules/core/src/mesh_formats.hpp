// Private to core_io: the format readers and writers behind load_mesh and
// save_mesh (mesh_io.cpp), one file each, and the colour transfer they share.
#pragma once

#include <ictinus/core/log.hpp>
#include <ictinus/core/mesh.hpp>
#include <ictinus/core/mesh_io.hpp>
#include <ictinus/core/polygon_stream.hpp>
#include <ictinus/core/result.hpp>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace ictinus::detail {

// PLY, OBJ and OFF colours are display values; Mesh holds linear ones.
// The sRGB transfer function of IEC 61966-2-1.
inline float srgb_to_linear(float c) { return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f); }
inline float linear_to_srgb(float l) {
  return l <= 0.0031308f ? 12.92f * l : 1.055f * std::pow(l, 1.0f / 2.4f) - 0.055f;
}
inline vec4 display_to_linear(const vec4& c) {
  return {srgb_to_linear(c.x), srgb_to_linear(c.y), srgb_to_linear(c.z), c.w};
}

// The one parser of each polygon format (polygon_stream.hpp): the file's vertices
// and polygons into `sink`, as read, each checked as it comes (an index out of
// range, a truncated file); load_mesh streams into a PolygonSoup and then
// triangulates (mesh_import.hpp), validates, welds and repairs. Errors name
// `subject`; warnings (faces skipped) go to `reporter`.
Result<void> stream_ply(const std::filesystem::path& path, std::string_view subject, PolygonSink& sink,
                        const Reporter& reporter);  // read_ply.cpp, through ictinus/core/ply.hpp
Result<void> stream_obj(const std::filesystem::path& path, std::string_view subject, PolygonSink& sink,
                        const Reporter& reporter);  // read_obj.cpp, through ictinus/core/obj.hpp
Result<void> stream_off(const std::filesystem::path& path, std::string_view subject, PolygonSink& sink,
                        const Reporter& reporter);  // read_off.cpp

// By lower-case extension (".ply"): the stream of that format, or nullptr.
using PolygonParser = Result<void> (*)(const std::filesystem::path&, std::string_view, PolygonSink&, const Reporter&);
PolygonParser polygon_parser(std::string_view extension);  // polygon_stream.cpp

// The checks every read starts with: "no such file", "not a regular file", "cannot open: ...".
Result<void> check_readable(const std::filesystem::path& path, std::string_view subject);  // polygon_stream.cpp
std::string lower_extension(const std::filesystem::path& path);
inline constexpr const char* kReadableExtensions = ".ply .obj .off .gltf .glb";

// glTF: its triangles, already split by corner attributes. `geometry_only`: no
// images decoded and no materials (what a stream of polygons carries).
Result<Mesh> read_gltf(const std::filesystem::path& path, bool binary, std::string_view subject,
                       const Reporter& reporter, bool geometry_only = false);  // read_gltf.cpp, through tinygltf
// What reading it through tinygltf takes in memory, roughly (polygon_stream.hpp,
// PolygonStreamOptions::max_memory_bytes); a .gltf's text is not scanned for its
// external buffers when the file alone is over `limit`.
std::uint64_t estimate_gltf_memory(const std::filesystem::path& path, bool binary,
                                   std::uint64_t limit);  // read_gltf.cpp

// Writers (write_mesh.cpp): the bytes of a validated mesh.
std::string off_text(const Mesh& mesh);
std::string obj_text(const Mesh& mesh);
std::string ply_bytes(const Mesh& mesh);

}  // namespace ictinus::detail
