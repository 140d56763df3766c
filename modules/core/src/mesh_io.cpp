// Mesh reading and writing: the dispatch by extension and the stages every
// format shares. Stages of load_mesh:
//   1. read the file into raw vertices and polygons (mesh_import.hpp's soup) through
//      the format's one streaming parser (polygon_stream.hpp), the out-of-core scan's
//      too: PLY by core's parser (ply.hpp, read_ply.cpp), OBJ by core's parser (obj.hpp,
//      read_obj.cpp), OFF by our own (read_off.cpp); glTF through tinygltf (read_gltf.cpp);
//   2. fan-triangulate polygons, split vertices whose corners carry different UVs (mesh_import.cpp);
//   3. validate, weld, drop degenerate triangles, compute missing normals;
//   4. measure the topology and say what was found.
// Writers are our own (write_mesh.cpp): OFF, OBJ and binary PLY are a few lines each.
#include <ictinus/core/mesh_io.hpp>
#include <ictinus/core/mesh_ops.hpp>
#include <ictinus/core/output_file.hpp>

#include "mesh_formats.hpp"
#include "mesh_import.hpp"

#include <cmath>
#include <cstdint>
#include <string>
#include <utility>

namespace ictinus {

Result<Mesh> load_mesh(const std::filesystem::path& path, const MeshLoadOptions& options, const Reporter& reporter,
                       MeshLoadReport* report) {
  const std::string subject = path.string();
  if (auto readable = detail::check_readable(path, subject); !readable) return readable.error();
  const std::string ext = detail::lower_extension(path);

  MeshLoadReport local;
  Result<Mesh> read =
      make_error(subject, "unknown mesh extension '" + ext + "' (supported: " + detail::kReadableExtensions + ")");
  if (const detail::PolygonParser parser = detail::polygon_parser(ext)) {
    detail::PolygonSoup raw;
    if (auto r = parser(path, subject, raw, reporter); !r) return r.error();
    read = detail::triangulate(raw, subject, reporter, local);
  }
  if (ext == ".gltf" || ext == ".glb") read = detail::read_gltf(path, ext == ".glb", subject, reporter);
  if (!read) return read;
  Mesh mesh = std::move(read).value();
  if (!options.frame.identity()) {  // before validation: a scale that overflows is named there
    for (vec3& p : mesh.positions) p = options.frame.point(p);
    for (vec3& n : mesh.normals) n = options.frame.direction(n);
  }

  if (auto valid = validate_mesh(mesh, subject); !valid) return valid.error();
  if (options.weld) {
    local.welded_vertices = weld_vertices(mesh);
    if (local.welded_vertices > 0)
      reporter.info(subject + ": welded " + std::to_string(local.welded_vertices) + " duplicate vertices");
  }
  if (options.remove_degenerate) {
    local.removed_degenerate = remove_degenerate_triangles(mesh);
    if (local.removed_degenerate > 0)
      reporter.warn(subject + ": removed " + std::to_string(local.removed_degenerate) + " degenerate triangles");
  }
  if (options.repair && options.remove_degenerate) {  // repair_manifold needs the repeated indices gone
    local.repaired = repair_manifold(mesh);
    if (local.repaired.total() > 0) reporter.warn(subject + ": " + describe(local.repaired));
  }
  if (mesh.indices.empty())
    return make_error(subject, local.removed_degenerate > 0
                                   ? "no triangles left after removing " + std::to_string(local.removed_degenerate) +
                                         " degenerate ones"
                                   : std::string("no triangles"));

  if (mesh.normals.empty() && options.compute_missing_normals) {
    compute_vertex_normals(mesh);
    local.computed_normals = true;
  }
  for (vec3& n : mesh.normals) {
    const float length = glm::length(n);
    n = length > 0.0f && std::isfinite(length) ? n / length : vec3(0.0f, 0.0f, 1.0f);
  }

  local.topology = analyze_topology(mesh);
  if (local.topology.non_manifold_edges > 0)
    reporter.warn(subject + ": " + std::to_string(local.topology.non_manifold_edges) +
                  " non-manifold edges (used by 3 or more triangles)");
  if (local.topology.boundary_edges > 0)
    reporter.info(subject + ": open surface, " + std::to_string(local.topology.boundary_edges) + " boundary edges");
  if (local.topology.degenerate_triangles > 0)
    reporter.info(subject + ": " + std::to_string(local.topology.degenerate_triangles) + " degenerate triangles kept");
  if (report) *report = local;
  return mesh;
}

Result<void> save_mesh(const std::filesystem::path& path, const Mesh& mesh) {
  const std::string subject = path.string();
  if (auto valid = validate_mesh(mesh, subject); !valid) return valid;
  const std::string ext = detail::lower_extension(path);
  std::string bytes;
  if (ext == ".ply") {
    if (mesh.vertex_count() > std::size_t{INT32_MAX})
      return make_error(subject, "too many vertices for PLY's int indices");
    bytes = detail::ply_bytes(mesh);
  } else if (ext == ".obj") {
    bytes = detail::obj_text(mesh);
  } else if (ext == ".off") {
    bytes = detail::off_text(mesh);
  } else {
    return make_error(subject, "unknown mesh extension '" + ext + "' for writing (supported: .ply .obj .off)");
  }
  return write_file(path, bytes);
}

}  // namespace ictinus