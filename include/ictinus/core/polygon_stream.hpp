// ictinus/core/polygon_stream.hpp: a mesh file as a stream of vertices and polygons
// (tier core_io). The one reader of each format, for both sides: load_mesh fills its
// in-memory polygon soup from it, and the out-of-core scan (pipeline) reads a file
// larger than memory through it, one record at a time.
//
//   PLY   ASCII and binary, either endianness (core/ply.hpp): the vertex element
//         (x y z; nx ny nz; u/s v/t; red green blue alpha) and either `face` lists
//         (vertex_indices / vertex_index) or `tristrips` (a vertex_indices list per
//         strip, -1 restarting it, every other triangle's winding flipped, as the
//         classic range-scan archives ship them; the strips' joining triangles, with
//         a repeated index, are not polygons); other elements are read past;
//   OBJ   core/obj.hpp: v (with optional colours), vt, f with v/vt/vn corners;
//   OFF   OFF, COFF, NOFF, STOFF headers (ASCII);
//   glTF  .gltf / .glb through tinygltf, which holds the whole file: refused when
//         PolygonStreamOptions::max_memory_bytes says it would not fit.
//
// Errors name the file and the place ("scan.ply: truncated in face 1200 of 5000",
// "a.obj: line 4: f 1 2 9: corner 3 '9': refers to vertex 9, and 3 are defined so
// far"), or come from the sink, which stops the stream.
#pragma once

#include <ictinus/core/log.hpp>
#include <ictinus/core/math.hpp>
#include <ictinus/core/result.hpp>

#include <cstdint>
#include <filesystem>
#include <span>

namespace ictinus {

// One vertex as the file has it (no frame applied: MeshLoadOptions::frame is the caller's).
struct StreamVertex {
  enum : std::uint8_t { kHasNormal = 1, kHasUv = 2, kHasColor = 4 };
  vec3 position{0.0f};
  vec3 normal{0.0f, 0.0f, 1.0f};
  vec2 uv{0.0f};                // v = 0 at the top of the image (the file's t flipped)
  vec4 color{1.0f};             // linear (the file's display values through the sRGB curve)
  std::uint8_t attributes = 0;  // which of the above the file gives for this vertex
};

// Receives the stream. Vertex ids are the order of vertex() calls, from 0; a
// polygon names only vertices already delivered (OBJ) or declared (PLY, OFF:
// checked against the header's count, and every vertex comes before any face).
// An error a call returns stops the stream: stream_polygons returns it as it is.
class PolygonSink {
 public:
  virtual ~PolygonSink() = default;
  // Once, first: the header's counts (0 where the format has none: OBJ, and PLY
  // tristrips, whose triangles are only known by reading them). A corrupt header
  // can declare any count: reserve from it only within reason.
  virtual Result<void> begin(std::uint64_t declared_vertices, std::uint64_t declared_polygons) {
    (void)declared_vertices, (void)declared_polygons;
    return {};
  }
  virtual Result<void> vertex(const StreamVertex& v) = 0;
  // Three or more corners (vertex ids), in the file's winding (shorter faces are
  // skipped, with one warning through the Reporter). Per-corner attributes, each one
  // per corner where every corner of the face names one (OBJ "f v/vt/vn"), else
  // empty: `corner_uvs` flipped as StreamVertex::uv is, `corner_normals` as in the
  // file (not normalised). OBJ gives no per-vertex normals or uvs, only these.
  virtual Result<void> polygon(std::span<const std::uint32_t> corners, std::span<const vec2> corner_uvs,
                               std::span<const vec3> corner_normals) = 0;
};

struct PolygonStreamOptions {
  // glTF only (read whole by tinygltf): refuse, before reading, a file whose reading
  // would take more than this many bytes in memory; 0: no limit. The estimate is
  // from sizes alone, about 5 times the bytes tinygltf reads (the file and the
  // external buffers it names): the file and a copy of its buffers held, its JSON
  // parsed, and the vertices and triangles built from them (48 bytes a vertex and
  // 16 a triangle against 24-48 bytes a vertex in a typical file).
  std::uint64_t max_memory_bytes = 0;
};

// Streams `path` into `sink` by its extension (.ply .obj .off .gltf .glb), one
// record at a time for PLY, OBJ and OFF; glTF is read whole first, geometry only
// (node transforms applied, strips and fans as triangles; materials and textures
// are not decoded).
Result<void> stream_polygons(const std::filesystem::path& path, PolygonSink& sink,
                             const PolygonStreamOptions& options = {}, const Reporter& reporter = {});

}  // namespace ictinus
