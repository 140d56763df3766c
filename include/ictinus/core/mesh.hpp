// ictinus/core/mesh.hpp: the one indexed triangle mesh every module consumes,
// and the readers that fill it: PLY, OBJ and OFF through OpenMesh's readers,
// glTF 2.0 (.gltf / .glb) through tinygltf.
//
// Loading never silently changes geometry: what it repairs it says through the
// Reporter and counts in MeshLoadReport; what it cannot repair is an error that
// names the file and the element ("bunny.ply: vertex 17 has a non-finite coordinate").
#pragma once

#include <ictinus/core/bounds.hpp>
#include <ictinus/core/image.hpp>
#include <ictinus/core/log.hpp>
#include <ictinus/core/math.hpp>
#include <ictinus/core/result.hpp>

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace ictinus {

struct Material {
  std::string name;
  vec4 base_color{1.0f};      // linear RGBA factor
  Image8 base_color_texture;  // empty when the material has none; RGBA, sRGB-encoded
};

struct Mesh {
  std::vector<vec3> positions;
  std::vector<vec3> normals;                      // empty, or one unit normal per vertex
  std::vector<vec2> uvs;                          // empty, or one per vertex (v = 0 at the image's top row)
  std::vector<vec4> colors;                       // empty, or one linear RGBA per vertex
  std::vector<std::uint32_t> indices;             // three per triangle, counter-clockwise = front
  std::vector<std::uint32_t> triangle_materials;  // empty, or one index into `materials` per triangle
  std::vector<Material> materials;

  std::size_t vertex_count() const { return positions.size(); }
  std::size_t triangle_count() const { return indices.size() / 3; }
  Aabb bounds() const { return Aabb::of(positions); }
};

// Edge-use statistics of a triangle mesh, by vertex index.
struct MeshTopology {
  std::size_t boundary_edges = 0;        // used by one triangle
  std::size_t non_manifold_edges = 0;    // used by three or more triangles
  std::size_t inconsistent_edges = 0;    // used by two triangles in the same direction (orientation flips)
  std::size_t degenerate_triangles = 0;  // a repeated index or zero area
  // The first offending edges, by (smaller, larger) vertex index; meaningful when the count is non-zero.
  std::array<std::uint32_t, 2> first_non_manifold_edge{};
  std::array<std::uint32_t, 2> first_inconsistent_edge{};
  bool closed() const { return boundary_edges == 0 && non_manifold_edges == 0; }
};

// O(T log T) in the number of triangles.
MeshTopology analyze_topology(const Mesh& mesh);

struct MeshLoadOptions {
  bool compute_missing_normals = true;  // area-weighted vertex normals when the file has none
  bool weld = true;                     // merge vertices with bit-identical attributes
  bool remove_degenerate = true;        // drop triangles with a repeated index or zero area
};

// What loading changed or noticed. Changes to the geometry (removed triangles,
// dropped faces) and non-manifold edges are logged as warnings; bookkeeping that
// keeps the surface (welding, triangulation, open boundaries) at info level.
struct MeshLoadReport {
  std::size_t welded_vertices = 0;        // vertices removed by welding
  std::size_t removed_degenerate = 0;     // triangles dropped
  std::size_t triangulated_polygons = 0;  // faces with more than three corners, fanned
  bool computed_normals = false;
  MeshTopology topology;  // of the mesh as returned
};

// Reads a mesh, chosen by extension (.ply .obj .off .gltf .glb, case-insensitive).
// Polygons are fan-triangulated. glTF: every primitive of every mesh of the
// default scene, node transforms applied, base-colour textures decoded.
// Errors: missing file, unknown extension, unreadable or truncated data, an index
// out of range, a non-finite position, no triangles. Non-manifold edges are not an
// error: they are reported (a later stage that needs a manifold rejects them).
Result<Mesh> load_mesh(const std::filesystem::path& path, const MeshLoadOptions& options = {},
                       const Reporter& reporter = {}, MeshLoadReport* report = nullptr);

// Writes positions, normals, UVs and colours where present (.ply .obj .off).
Result<void> save_mesh(const std::filesystem::path& path, const Mesh& mesh);

// Area-weighted vertex normals (replaces mesh.normals). Vertices of only degenerate
// triangles get +z. O(V + T).
void compute_vertex_normals(Mesh& mesh);

// Drops triangles with a repeated index or zero area (the same test as
// MeshTopology::degenerate_triangles), keeping triangle_materials in step.
// Returns the number removed. O(T).
std::size_t remove_degenerate_triangles(Mesh& mesh);

// Merges vertices whose position, normal, UV and colour are bit-identical and
// rewrites the indices. Returns the number of vertices removed. O(V log V).
std::size_t weld_vertices(Mesh& mesh);

// Checks the invariants of the struct (attribute sizes, indices in range, finite
// positions); the error names `subject` and the first offending element.
Result<void> validate_mesh(const Mesh& mesh, std::string_view subject);

}  // namespace ictinus
