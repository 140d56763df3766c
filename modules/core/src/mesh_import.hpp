// Private to core_io: the polygon soup load_mesh fills from the PLY, OBJ and OFF
// streams (PolygonSoup, a PolygonSink: the same parsers the out-of-core scan
// reads through) and stage 2 of load_mesh, its triangulation (mesh_import.cpp).
#pragma once

#include "mesh_formats.hpp"

#include <ictinus/core/polygon_stream.hpp>

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

namespace ictinus::detail {

// StreamVertex's bits, and one of the soup's own.
enum AttributeBit : std::uint8_t {
  kHasNormal = StreamVertex::kHasNormal,
  kHasUv = StreamVertex::kHasUv,
  kHasColor = StreamVertex::kHasColor,
  kConflictingNormals = 8,
};

// Collects the stream as delivered: every vertex and polygon, in file order.
// The parsers have checked the indices; what the soup cannot tell them apart
// from, attributes some vertices lack, is decided by triangulate.
class PolygonSoup final : public PolygonSink {
 public:
  std::vector<vec3> positions;
  std::vector<vec3> normals;
  std::vector<vec2> uvs;  // already flipped to v = 0 at the top
  std::vector<vec4> colors;
  std::vector<std::uint8_t> attributes;  // AttributeBit per vertex

  std::vector<std::size_t> face_start{0};  // face f has corners [face_start[f], face_start[f + 1])
  std::vector<std::uint32_t> corners;      // vertex index per corner, as in the file
  std::vector<vec2> corner_uvs;            // per corner, where the face has them (OBJ "f v/vt")
  std::vector<std::uint8_t> face_has_corner_uvs;

  std::size_t face_count() const { return face_start.size() - 1; }

  Result<void> vertex(const StreamVertex& v) override {
    positions.push_back(v.position);
    normals.push_back(v.normal);
    uvs.push_back(v.uv);
    colors.push_back(v.color);
    attributes.push_back(v.attributes);
    return {};
  }

  // A face's corner normals and uvs are also set on its vertices, as OBJ readers
  // commonly do; a vertex whose corners name different normals keeps the last, and
  // is marked so that the loss is reported (a Mesh has no per-corner normals).
  Result<void> polygon(std::span<const std::uint32_t> face, std::span<const vec2> face_uvs,
                       std::span<const vec3> face_normals) override {
    for (std::size_t c = 0; c < face.size(); ++c) {
      const std::uint32_t v = face[c];
      corners.push_back(v);
      corner_uvs.push_back(face_uvs.empty() ? vec2(0.0f) : face_uvs[c]);
      if (v >= positions.size()) continue;  // a parser's bug: triangulate names it
      if (!face_normals.empty()) {
        if ((attributes[v] & kHasNormal) && normals[v] != face_normals[c]) attributes[v] |= kConflictingNormals;
        normals[v] = face_normals[c];
        attributes[v] |= kHasNormal;
      }
      if (!face_uvs.empty()) {
        uvs[v] = face_uvs[c];
        attributes[v] |= kHasUv;
      }
    }
    face_start.push_back(corners.size());
    face_has_corner_uvs.push_back(face_uvs.empty() ? 0 : 1);
    return {};
  }
};

// Stage 2: polygons fan-triangulated, vertices split where their corners carry
// different UVs; attributes that only some used vertices have are dropped (said through `reporter`).
Result<Mesh> triangulate(PolygonSoup& raw, std::string_view subject, const Reporter& reporter, MeshLoadReport& report);

}  // namespace ictinus::detail
