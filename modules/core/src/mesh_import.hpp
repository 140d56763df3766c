// Private to core_io: the polygon soup the PLY, OBJ and OFF readers fill
// (RawMeshImporter, an OpenMesh importer so that OpenMesh's OBJ reader can fill
// it too) and stage 2 of load_mesh, its triangulation (mesh_import.cpp).
#pragma once

#include "mesh_formats.hpp"

#include <OpenMesh/Core/IO/importer/BaseImporter.hh>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ictinus::detail {

namespace om = OpenMesh;

enum AttributeBit : std::uint8_t { kHasNormal = 1, kHasUv = 2, kHasColor = 4, kConflictingNormals = 8 };

// Collects what a reader delivers, as delivered: every polygon, in file order,
// with file indices (validated later, so a bad one is named rather than dropped).
class RawMeshImporter final : public om::IO::BaseImporter {
 public:
  std::vector<vec3> positions;
  std::vector<vec3> normals;
  std::vector<vec2> uvs;  // already flipped to v = 0 at the top
  std::vector<vec4> colors;
  std::vector<std::uint8_t> attributes;  // AttributeBit per vertex

  std::vector<std::size_t> face_start{0};  // face f has corners [face_start[f], face_start[f + 1])
  std::vector<int> corners;                // vertex index per corner, as in the file
  std::vector<vec2> corner_uvs;            // per corner, where the face has them (OBJ "f v/vt", PLY texcoord lists)
  std::vector<std::uint8_t> face_has_corner_uvs;

  std::optional<std::size_t> declared_vertices, declared_faces;  // the header's counts, where it has them
  std::optional<std::string> stopped_at;                         // "vertex 12": the record whose read failed

  std::size_t face_count() const { return face_start.size() - 1; }

  // Vertices.
  om::VertexHandle add_vertex(const om::Vec3f& p) override {
    positions.emplace_back(p[0], p[1], p[2]);
    normals.emplace_back(0.0f, 0.0f, 1.0f);
    uvs.emplace_back(0.0f);
    colors.emplace_back(1.0f);
    attributes.push_back(0);
    return om::VertexHandle(static_cast<int>(positions.size() - 1));
  }
  om::VertexHandle add_vertex(const om::Vec3d& p) override { return add_vertex(om::Vec3f(p)); }
  om::VertexHandle add_vertex() override { return add_vertex(om::Vec3f(0.0f, 0.0f, 0.0f)); }
  void set_point(om::VertexHandle vh, const om::Vec3f& p) override {
    if (auto v = vertex(vh)) positions[*v] = {p[0], p[1], p[2]};
  }
  // OBJReader has no per-corner normals: a vertex whose "f v//vn" corners name
  // different normals keeps the last, and is marked so that the loss is reported.
  void set_normal(om::VertexHandle vh, const om::Vec3f& n) override {
    const auto v = vertex(vh);
    if (!v) return;
    const vec3 normal(n[0], n[1], n[2]);
    if ((attributes[*v] & kHasNormal) && normals[*v] != normal) attributes[*v] |= kConflictingNormals;
    set(*v, normals, normal, kHasNormal);
  }
  void set_normal(om::VertexHandle vh, const om::Vec3d& n) override { set_normal(vh, om::Vec3f(n)); }
  void set_texcoord(om::VertexHandle vh, const om::Vec2f& t) override {
    if (auto v = vertex(vh)) set(*v, uvs, vec2(t[0], 1.0f - t[1]), kHasUv);
  }
  void set_texcoord(om::VertexHandle, const om::Vec3f&) override {}  // the reader also passes (u, v) alone
  void set_color(om::VertexHandle vh, const om::Vec3uc& c) override {
    set_color(vh, om::Vec4uc(c[0], c[1], c[2], 255));
  }
  void set_color(om::VertexHandle vh, const om::Vec4uc& c) override {
    set_color(vh, om::Vec4f(c[0] / 255.0f, c[1] / 255.0f, c[2] / 255.0f, c[3] / 255.0f));
  }
  void set_color(om::VertexHandle vh, const om::Vec3f& c) override { set_color(vh, om::Vec4f(c[0], c[1], c[2], 1.0f)); }
  void set_color(om::VertexHandle vh, const om::Vec4f& c) override {
    if (auto v = vertex(vh)) set(*v, colors, display_to_linear(vec4(c[0], c[1], c[2], c[3])), kHasColor);
  }

  // Faces.
  om::FaceHandle add_face(const VHandles& handles) override {
    for (const om::VertexHandle& vh : handles) {
      corners.push_back(vh.idx());
      corner_uvs.emplace_back(0.0f);
    }
    face_start.push_back(corners.size());
    face_has_corner_uvs.push_back(0);
    return om::FaceHandle(static_cast<int>(face_count() - 1));
  }
  // `texcoords` start at the face's first corner (OBJReader and PLYReader pass handles[0]).
  void add_face_texcoords(om::FaceHandle fh, om::VertexHandle, const std::vector<om::Vec2f>& texcoords) override {
    if (!fh.is_valid() || static_cast<std::size_t>(fh.idx()) + 1 != face_count()) return;
    const std::size_t start = face_start[face_count() - 1];
    // OBJReader drops repeated corners from the face but not from its texcoords.
    if (texcoords.size() != corners.size() - start) return;
    for (std::size_t i = 0; i < texcoords.size(); ++i)
      corner_uvs[start + i] = {texcoords[i][0], 1.0f - texcoords[i][1]};
    face_has_corner_uvs.back() = 1;
  }
  void add_face_texcoords(om::FaceHandle, om::VertexHandle, const std::vector<om::Vec3f>&) override {}

  void reserve(unsigned int vertex_count, unsigned int, unsigned int face_count) override {
    // Recorded, not reserved: a corrupt header must not allocate gigabytes.
    declared_vertices = vertex_count;
    declared_faces = face_count;
  }
  size_t n_vertices() const override { return positions.size(); }
  size_t n_faces() const override { return face_count(); }
  size_t n_edges() const override { return 0; }

  // What a polygon soup does not have: half-edges, edges, face attributes, status.
  om::HalfedgeHandle add_edge(om::VertexHandle, om::VertexHandle) override { return om::HalfedgeHandle(); }
  om::FaceHandle add_face(om::HalfedgeHandle) override { return om::FaceHandle(); }
  void set_face_texindex(om::FaceHandle, int) override {}
  void set_halfedge(om::VertexHandle, om::HalfedgeHandle) override {}
  void set_status(om::VertexHandle, const om::Attributes::StatusInfo&) override {}
  void set_next(om::HalfedgeHandle, om::HalfedgeHandle) override {}
  void set_face(om::HalfedgeHandle, om::FaceHandle) override {}
  void request_face_texcoords2D() override {}
  void set_texcoord(om::HalfedgeHandle, const om::Vec2f&) override {}
  void set_texcoord(om::HalfedgeHandle, const om::Vec3f&) override {}
  void set_status(om::HalfedgeHandle, const om::Attributes::StatusInfo&) override {}
  void set_color(om::EdgeHandle, const om::Vec3uc&) override {}
  void set_color(om::EdgeHandle, const om::Vec4uc&) override {}
  void set_color(om::EdgeHandle, const om::Vec3f&) override {}
  void set_color(om::EdgeHandle, const om::Vec4f&) override {}
  void set_status(om::EdgeHandle, const om::Attributes::StatusInfo&) override {}
  void set_normal(om::FaceHandle, const om::Vec3f&) override {}
  void set_normal(om::FaceHandle, const om::Vec3d&) override {}
  void set_color(om::FaceHandle, const om::Vec3uc&) override {}
  void set_color(om::FaceHandle, const om::Vec4uc&) override {}
  void set_color(om::FaceHandle, const om::Vec3f&) override {}
  void set_color(om::FaceHandle, const om::Vec4f&) override {}
  void set_status(om::FaceHandle, const om::Attributes::StatusInfo&) override {}
  void add_texture_information(int, std::string) override {}

 private:
  // Readers pass OBJ indices through unchecked; an out-of-range one is reported by the face that uses it.
  std::optional<std::size_t> vertex(om::VertexHandle vh) {
    if (!vh.is_valid() || static_cast<std::size_t>(vh.idx()) >= positions.size()) return std::nullopt;
    return static_cast<std::size_t>(vh.idx());
  }
  template <typename T>
  void set(std::size_t v, std::vector<T>& attribute, const T& value, AttributeBit bit) {
    attribute[v] = value;
    attributes[v] |= bit;
  }
};

// OpenMesh's readers are process-wide singletons that keep per-file state
// (the PLY reader's element list), and its

// "truncated: the header declares 8 vertices and 4 faces, but the data ends at face 2".
std::string describe_truncation(const RawMeshImporter& raw);

// Stage 2: polygons fan-triangulated, vertices split where their corners carry
// different UVs; attributes that only some used vertices have are dropped (said through `reporter`).
Result<Mesh> triangulate(RawMeshImporter& raw, std::string_view subject, const Reporter& reporter,
                         MeshLoadReport& report);

}  // namespace ictinus::detail
