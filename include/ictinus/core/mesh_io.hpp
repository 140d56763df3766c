// ictinus/core/mesh_io.hpp: the readers and writers of Mesh: PLY, OBJ and OFF by
// core's own streaming parsers (polygon_stream.hpp, the same the out-of-core pack
// reads through), glTF 2.0 (.gltf / .glb) through tinygltf.
// Tier core_io (compiled; tinygltf stays private to it).
//
// Loading never silently changes geometry: what it repairs it says through the
// Reporter and counts in MeshLoadReport; what it cannot repair is an error that
// names the file and the element ("bunny.ply: vertex 17 has a non-finite coordinate").
#pragma once

#include <ictinus/core/log.hpp>
#include <ictinus/core/frame.hpp>
#include <ictinus/core/mesh.hpp>
#include <ictinus/core/result.hpp>

#include <cstddef>
#include <filesystem>

namespace ictinus {

struct MeshLoadOptions {
  bool compute_missing_normals = true;  // area-weighted vertex normals when the file has none
  bool weld = true;                     // merge vertices with bit-identical attributes
  bool remove_degenerate = true;        // drop triangles with a repeated index or zero area
  // Make it an oriented 2-manifold with border (repair_manifold: duplicate triangles
  // dropped, non-manifold vertices and edges split): what real scans need.
  bool repair = true;
  // The file's up axis and unit: its points and normals are mapped into the SDK's
  // frame (+Y up, metres; core/frame.hpp) as they are read.
  SourceFrame frame;
};

// What loading changed or noticed. Changes to the geometry (removed triangles,
// dropped faces, the manifold repair) are logged as warnings; bookkeeping that
// keeps the surface (welding, triangulation, open boundaries) at info level.
struct MeshLoadReport {
  std::size_t welded_vertices = 0;        // vertices removed by welding
  std::size_t removed_degenerate = 0;     // triangles dropped
  std::size_t triangulated_polygons = 0;  // faces with more than three corners, fanned
  bool computed_normals = false;
  ManifoldRepair repaired;  // with MeshLoadOptions::repair
  MeshTopology topology;    // of the mesh as returned
};

// Reads a mesh, chosen by extension (.ply .obj .off .gltf .glb, case-insensitive).
// Polygons are fan-triangulated. glTF: every primitive of every mesh of the
// default scene, node transforms applied, base-colour textures decoded.
// Errors: missing file, unknown extension, unreadable or truncated data, an index
// out of range, a non-finite position, no triangles. Non-manifold edges and
// vertices and duplicate faces are not an error: they are repaired
// (MeshLoadOptions::repair) with one warning that counts what changed.
Result<Mesh> load_mesh(const std::filesystem::path& path, const MeshLoadOptions& options = {},
                       const Reporter& reporter = {}, MeshLoadReport* report = nullptr);

// Writes positions, normals, UVs and colours where present (.ply .obj .off).
Result<void> save_mesh(const std::filesystem::path& path, const Mesh& mesh);

}  // namespace ictinus
