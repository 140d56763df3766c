// Stage 2 of load_mesh: the polygon soup a reader filled, to triangles.
#include "mesh_import.hpp"

#include <algorithm>
#include <bit>
#include <map>
#include <utility>

namespace ictinus::detail {
namespace {

// An attribute is kept when every vertex a face uses has it; unused vertices
// keep the importer's defaults. Partial attributes are dropped, not invented.
bool keep_attribute(const PolygonSoup& raw, const std::vector<std::uint8_t>& used, AttributeBit bit, const char* name,
                    std::string_view subject, const Reporter& reporter) {
  std::size_t with = 0, used_without = 0;
  for (std::size_t v = 0; v < raw.attributes.size(); ++v) {
    if (raw.attributes[v] & bit)
      ++with;
    else if (used[v])
      ++used_without;
  }
  if (with > 0 && used_without > 0)
    reporter.info(std::string(subject) + ": " + std::to_string(used_without) + " vertices in faces have no " + name +
                  "; ignoring the file's " + name);
  return with > 0 && used_without == 0;
}

}  // namespace

Result<Mesh> triangulate(PolygonSoup& raw, std::string_view subject, const Reporter& reporter, MeshLoadReport& report) {
  const std::size_t file_vertices = raw.positions.size();
  std::vector<std::uint8_t> used(file_vertices, 0);
  for (std::size_t f = 0; f < raw.face_count(); ++f) {
    for (std::size_t c = raw.face_start[f]; c < raw.face_start[f + 1]; ++c) {
      const std::uint32_t v = raw.corners[c];
      if (v >= file_vertices)
        return make_error(subject, "face " + std::to_string(f) + " refers to vertex " + std::to_string(v) +
                                       ", but there are " + std::to_string(file_vertices) + " vertices");
      used[v] = 1;
    }
  }
  Mesh mesh;
  mesh.positions = std::move(raw.positions);
  if (keep_attribute(raw, used, kHasNormal, "normals", subject, reporter)) {
    mesh.normals = std::move(raw.normals);
    const auto conflicts = std::count_if(raw.attributes.begin(), raw.attributes.end(),
                                         [](std::uint8_t a) { return a & kConflictingNormals; });
    if (conflicts > 0)
      reporter.warn(std::string(subject) + ": " + std::to_string(conflicts) +
                    " vertices have different normals in different faces; each keeps the last one");
  }
  if (keep_attribute(raw, used, kHasColor, "colors", subject, reporter)) mesh.colors = std::move(raw.colors);
  const bool corner_uvs =
      std::find(raw.face_has_corner_uvs.begin(), raw.face_has_corner_uvs.end(), 1) != raw.face_has_corner_uvs.end();
  if (corner_uvs || keep_attribute(raw, used, kHasUv, "uvs", subject, reporter)) mesh.uvs = std::move(raw.uvs);

  // A vertex takes the UV of the first corner that uses it; a corner with another
  // UV gets a copy of the vertex (one per distinct UV), as a seam needs.
  if (corner_uvs) {
    std::vector<std::uint8_t> claimed(file_vertices, 0);
    std::map<std::pair<std::uint32_t, std::uint64_t>, std::uint32_t> copies;
    for (std::size_t f = 0; f < raw.face_count(); ++f) {
      if (!raw.face_has_corner_uvs[f]) continue;
      for (std::size_t c = raw.face_start[f]; c < raw.face_start[f + 1]; ++c) {
        const std::uint32_t v = raw.corners[c];
        const vec2 uv = raw.corner_uvs[c];
        if (!claimed[v]) {
          claimed[v] = 1;
          mesh.uvs[v] = uv;
          continue;
        }
        if (std::bit_cast<std::uint64_t>(mesh.uvs[v]) == std::bit_cast<std::uint64_t>(uv)) continue;
        const auto [it, inserted] = copies.try_emplace({v, std::bit_cast<std::uint64_t>(uv)},
                                                       static_cast<std::uint32_t>(mesh.positions.size()));
        if (inserted) {
          const vec3 position = mesh.positions[v];
          mesh.positions.push_back(position);
          mesh.uvs.push_back(uv);
          if (!mesh.normals.empty()) mesh.normals.push_back(vec3(mesh.normals[v]));
          if (!mesh.colors.empty()) mesh.colors.push_back(vec4(mesh.colors[v]));
        }
        raw.corners[c] = it->second;
      }
    }
  }

  // The parsers deliver 3 or more corners (and say what they skipped).
  for (std::size_t f = 0; f < raw.face_count(); ++f) {
    const std::size_t start = raw.face_start[f], size = raw.face_start[f + 1] - start;
    if (size > 3) ++report.triangulated_polygons;
    for (std::size_t i = 1; i + 1 < size; ++i)
      for (std::size_t c : {start, start + i, start + i + 1}) mesh.indices.push_back(raw.corners[c]);
  }
  if (report.triangulated_polygons > 0)
    reporter.info(std::string(subject) + ": fan-triangulated " + std::to_string(report.triangulated_polygons) +
                  " polygons");
  return mesh;
}

}  // namespace ictinus::detail
