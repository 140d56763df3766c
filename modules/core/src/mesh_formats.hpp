// Private to core_io: the format readers and writers behind load_mesh and
// save_mesh (mesh_io.cpp), one file each, and the colour transfer they share.
#pragma once

#include <ictinus/core/log.hpp>
#include <ictinus/core/mesh.hpp>
#include <ictinus/core/mesh_io.hpp>
#include <ictinus/core/result.hpp>

#include <cmath>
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

class RawMeshImporter;  // mesh_import.hpp

// Polygon readers: the file's vertices and polygons into `raw`, as read; load_mesh
// then triangulates (mesh_import.hpp), validates, welds and repairs. Errors name `subject`.
Result<void> read_ply_polygons(const std::filesystem::path& path, std::string_view subject,
                               RawMeshImporter& raw);  // read_ply.cpp, through ictinus/core/ply.hpp
Result<void> read_obj_polygons(const std::filesystem::path& path, std::string_view subject,
                               RawMeshImporter& raw);  // read_obj.cpp, through ictinus/core/obj.hpp
Result<void> read_off_polygons(const std::filesystem::path& path, std::string_view subject,
                               RawMeshImporter& raw);  // read_off.cpp
// glTF: its triangles, already split by corner attributes.
Result<Mesh> read_gltf(const std::filesystem::path& path, bool binary, std::string_view subject,
                       const Reporter& reporter);  // read_gltf.cpp, through tinygltf

// Writers (write_mesh.cpp): the bytes of a validated mesh.
std::string off_text(const Mesh& mesh);
std::string obj_text(const Mesh& mesh);
std::string ply_bytes(const Mesh& mesh);

}  // namespace ictinus::detail
