// PLY by core's parser (ictinus/core/ply.hpp), the one the out-of-core scan
// uses too, into mesh_import.hpp's importer, then triangulated.
//
// It collects what OpenMesh's PLYReader, which it replaces, delivered, so that
// loads stay the same: vertex x y z; nx ny nz; texture coordinates u or s, v or t;
// colours red green blue (or diffuse_red ...) and alpha, integers taken as 0-255
// and floats scaled by 255 and truncated, as that reader did; and the face lists
// vertex_indices or vertex_index. Any other element or property (the extra
// elements and per-vertex quality values of real scans) is read past. Reading stops
// after the faces, so what follows them cannot break a load.
#include "mesh_import.hpp"

#include <ictinus/core/ply.hpp>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <vector>

namespace ictinus::detail {
namespace {

enum class Role : std::uint8_t { kSkip, kX, kY, kZ, kNx, kNy, kNz, kU, kV, kRed, kGreen, kBlue, kAlpha };

Role vertex_role(const ply::Property& p) {
  if (p.list) return Role::kSkip;
  const std::string& n = p.name;
  if (n == "x") return Role::kX;
  if (n == "y") return Role::kY;
  if (n == "z") return Role::kZ;
  if (n == "nx") return Role::kNx;
  if (n == "ny") return Role::kNy;
  if (n == "nz") return Role::kNz;
  if (n == "u" || n == "s") return Role::kU;
  if (n == "v" || n == "t") return Role::kV;
  if (n == "red" || n == "diffuse_red") return Role::kRed;
  if (n == "green" || n == "diffuse_green") return Role::kGreen;
  if (n == "blue" || n == "diffuse_blue") return Role::kBlue;
  if (n == "alpha") return Role::kAlpha;
  return Role::kSkip;
}

bool is_float(ply::Type type) { return type == ply::Type::kFloat32 || type == ply::Type::kFloat64; }

// A colour channel as 0-255: floats are scaled by 255 and truncated (OpenMesh's
// rule, so that colours load as before); values outside the range are clamped.
bool read_channel(ply::Reader& in, ply::Type type, std::uint8_t& out) {
  if (is_float(type)) {
    float value = 0.0f;
    if (!in.value(type, value)) return false;
    const float scaled = value * 255.0f;
    out = scaled >= 255.0f ? 255 : scaled > 0.0f ? static_cast<std::uint8_t>(scaled) : 0;
    return true;
  }
  double value = 0.0;
  if (!in.value(type, value)) return false;
  out = static_cast<std::uint8_t>(std::clamp(value, 0.0, 255.0));
  return true;
}

Result<void> read_vertices(ply::Reader& in, const ply::Element& element, std::string_view subject,
                           RawMeshImporter& raw) {
  std::vector<Role> roles;
  // Each attribute is set on every vertex where the element has any of its properties.
  bool has_normal = false, has_uv = false, has_color = false;
  for (const ply::Property& p : element.properties) {
    roles.push_back(vertex_role(p));
    const Role r = roles.back();
    if (r >= Role::kNx && r <= Role::kNz) has_normal = true;
    if (r == Role::kU || r == Role::kV) has_uv = true;
    if (r >= Role::kRed) has_color = true;
  }
  for (Role axis : {Role::kX, Role::kY, Role::kZ})
    if (std::find(roles.begin(), roles.end(), axis) == roles.end())
      return make_error(subject, "the vertex element has no x, y, z");
  while (in.next_record()) {
    float f[8] = {};  // x y z nx ny nz u v
    std::uint8_t c[4] = {0, 0, 0, 255};
    for (std::size_t p = 0; p < roles.size(); ++p) {
      const ply::Property& prop = element.properties[p];
      const Role r = roles[p];
      const bool ok = r == Role::kSkip  ? in.skip(prop)
                      : r >= Role::kRed ? read_channel(in, prop.type, c[int(r) - int(Role::kRed)])
                                        : in.value(prop.type, f[int(r) - int(Role::kX)]);
      if (!ok) return {};  // the caller names the failure
    }
    const om::VertexHandle vh = raw.add_vertex(om::Vec3f(f[0], f[1], f[2]));
    if (has_normal) raw.set_normal(vh, om::Vec3f(f[3], f[4], f[5]));
    if (has_uv) raw.set_texcoord(vh, om::Vec2f(f[6], f[7]));
    if (has_color) raw.set_color(vh, om::Vec4uc(c[0], c[1], c[2], c[3]));
  }
  return {};
}

void read_faces(ply::Reader& in, const ply::Element& element, RawMeshImporter& raw) {
  RawMeshImporter::VHandles handles;
  while (in.next_record()) {
    for (const ply::Property& prop : element.properties) {
      if (!prop.list || (prop.name != "vertex_indices" && prop.name != "vertex_index")) {
        if (!in.skip(prop)) return;
        continue;
      }
      std::uint32_t corners = 0;
      if (!in.count(prop, corners)) return;
      handles.clear();
      for (std::uint32_t i = 0; i < corners; ++i) {
        double index = 0.0;
        if (!in.value(prop.type, index)) return;
        // Out of range is -1, which triangulate names ("face 3 refers to vertex -1").
        handles.emplace_back(index >= 0.0 && index <= double(INT_MAX) ? static_cast<int>(index) : -1);
      }
      raw.add_face(handles);
    }
  }
}

}  // namespace

Result<void> read_ply_polygons(const std::filesystem::path& path, std::string_view subject, RawMeshImporter& raw) {
  auto opened = ply::Reader::open(path);
  if (!opened) return opened.error();
  ply::Reader& in = *opened;
  // The counts the truncation message quotes: of the last vertex and face elements, 0 without one.
  raw.declared_vertices = raw.declared_faces = 0;
  for (const ply::Element& element : in.header().elements) {
    if (element.name == "vertex") raw.declared_vertices = element.count;
    if (element.name == "face") raw.declared_faces = element.count;
  }
  while (const ply::Element* element = in.next_element()) {
    if (element->name == "vertex") {
      if (auto read = read_vertices(in, *element, subject, raw); !read) return read;
    } else if (element->name == "face") {
      read_faces(in, *element, raw);
    } else {
      in.skip_records();  // failures are named below
    }
    if (in.failed()) {
      if (!in.truncated()) return in.error();
      raw.stopped_at = element->name + " " + std::to_string(in.record());
      return make_error(subject, describe_truncation(raw));
    }
    if (element->name == "face") break;  // what follows the faces is not needed
  }
  return {};
}

}  // namespace ictinus::detail
