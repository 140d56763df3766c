// PLY by core's parser (ictinus/core/ply.hpp) into a PolygonSink: the one PLY
// reader, for load_mesh (into mesh_import.hpp's soup, then triangulated) and for
// the out-of-core scan.
//
// It collects what OpenMesh's PLYReader, which it replaced, delivered, so that
// loads stay the same: vertex x y z; nx ny nz; texture coordinates u or s, v or t;
// colours red green blue (or diffuse_red ...) and alpha, integers taken as 0-255
// and floats scaled by 255 and truncated, as that reader did; and the face lists
// vertex_indices or vertex_index. It also reads `tristrips` (a vertex_indices list
// per strip, -1 restarting it), which the classic range-scan archives ship and
// which OpenMesh never read. Any other element or property (the extra elements and
// per-vertex quality values of real scans) is read past. Reading stops after the
// last face or tristrips element, so what follows them cannot break a load.
#include "mesh_formats.hpp"

#include <ictinus/core/ply.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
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

Result<void> read_vertices(ply::Reader& in, const ply::Element& element, std::string_view subject, PolygonSink& sink) {
  std::vector<Role> roles;
  // Each attribute is set on every vertex where the element has any of its properties.
  std::uint8_t attributes = 0;
  for (const ply::Property& p : element.properties) {
    roles.push_back(vertex_role(p));
    const Role r = roles.back();
    if (r >= Role::kNx && r <= Role::kNz) attributes |= StreamVertex::kHasNormal;
    if (r == Role::kU || r == Role::kV) attributes |= StreamVertex::kHasUv;
    if (r >= Role::kRed) attributes |= StreamVertex::kHasColor;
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
    StreamVertex v;
    v.position = {f[0], f[1], f[2]};
    v.attributes = attributes;
    if (attributes & StreamVertex::kHasNormal) v.normal = {f[3], f[4], f[5]};
    if (attributes & StreamVertex::kHasUv) v.uv = {f[6], 1.0f - f[7]};
    if (attributes & StreamVertex::kHasColor)
      v.color = display_to_linear(vec4(c[0] / 255.0f, c[1] / 255.0f, c[2] / 255.0f, c[3] / 255.0f));
    if (auto delivered = sink.vertex(v); !delivered) return delivered;
  }
  return {};
}

// Vertex ids are 32-bit: a vertex past them is out of range.
constexpr std::uint64_t kMaxVertices = std::uint64_t{1} << 32;

bool is_index_list(const ply::Property& p) {
  return p.list && (p.name == "vertex_indices" || p.name == "vertex_index");
}

// "face 3 refers to vertex 7, but there are 3 vertices" (load_mesh's message since
// the indices were checked after reading). `index` is the file's value, any number.
Error out_of_range(std::string_view subject, const std::string& record, double index, std::uint64_t vertices) {
  const std::string value =
      index >= -9.0e15 && index <= 9.0e15 ? std::to_string(static_cast<long long>(index)) : std::to_string(index);
  return make_error(
      subject, record + " refers to vertex " + value + ", but there are " + std::to_string(vertices) + " vertices");
}

// Faces, each a polygon; shorter than 3 corners counted in `short_faces`.
Result<void> read_faces(ply::Reader& in, const ply::Element& element, std::string_view subject, std::uint64_t vertices,
                        PolygonSink& sink, std::uint64_t& short_faces) {
  std::vector<std::uint32_t> corners;
  while (in.next_record()) {
    for (const ply::Property& prop : element.properties) {
      if (!is_index_list(prop)) {
        if (!in.skip(prop)) return {};  // the caller names the failure
        continue;
      }
      std::uint32_t count = 0;
      if (!in.count(prop, count)) return {};
      corners.clear();
      for (std::uint32_t i = 0; i < count; ++i) {
        double index = 0.0;
        if (!in.value(prop.type, index)) return {};
        if (!(index >= 0.0 && index < double(std::min<std::uint64_t>(vertices, kMaxVertices))))
          return out_of_range(subject, "face " + std::to_string(in.record()), index, vertices);
        corners.push_back(static_cast<std::uint32_t>(index));
      }
      if (corners.size() < 3) {
        ++short_faces;
        continue;
      }
      if (auto delivered = sink.polygon(corners, {}, {}); !delivered) return delivered;
    }
  }
  return {};
}

// Triangle strips, OpenGL's order: triangle k of a run (counted from the strip's
// start or its last -1) is (s[k], s[k+1], s[k+2]), its winding flipped for odd k.
// Triangles with a repeated index join one run to the next (or are degenerate in
// the scan): they keep the parity, but are not polygons.
Result<void> read_tristrips(ply::Reader& in, const ply::Element& element, std::string_view subject,
                            std::uint64_t vertices, PolygonSink& sink) {
  while (in.next_record()) {
    for (const ply::Property& prop : element.properties) {
      if (!is_index_list(prop)) {
        if (!in.skip(prop)) return {};  // the caller names the failure
        continue;
      }
      std::uint32_t count = 0;
      if (!in.count(prop, count)) return {};
      std::uint32_t window[2] = {0, 0};  // the run's last two indices
      std::uint64_t run = 0;             // indices in the current run
      for (std::uint32_t i = 0; i < count; ++i) {
        double index = 0.0;
        if (!in.value(prop.type, index)) return {};
        if (index == -1.0) {
          run = 0;
          continue;
        }
        if (!(index >= 0.0 && index < double(std::min<std::uint64_t>(vertices, kMaxVertices))))
          return out_of_range(subject, "tristrips " + std::to_string(in.record()), index, vertices);
        const auto v = static_cast<std::uint32_t>(index);
        if (run >= 2 && v != window[0] && v != window[1] && window[0] != window[1]) {
          const std::uint64_t k = run - 2;
          const std::uint32_t triangle[3] = {k % 2 == 0 ? window[0] : window[1], k % 2 == 0 ? window[1] : window[0], v};
          if (auto delivered = sink.polygon(triangle, {}, {}); !delivered) return delivered;
        }
        window[0] = window[1];
        window[1] = v;
        ++run;
      }
    }
  }
  return {};
}

}  // namespace

Result<void> stream_ply(const std::filesystem::path& path, std::string_view subject, PolygonSink& sink,
                        const Reporter& reporter) {
  auto opened = ply::Reader::open(path);
  if (!opened) return opened.error();
  ply::Reader& in = *opened;
  // The counts begin() and the truncation message quote; the vertices must all come
  // before the first polygon, so that every index can be checked as it is read.
  const std::vector<ply::Element>& elements = in.header().elements;
  std::uint64_t declared_vertices = 0, declared_faces = 0, declared_strips = 0;
  std::size_t last_vertices = 0, first_polygons = elements.size(), last_polygons = 0;
  for (std::size_t e = 0; e < elements.size(); ++e) {
    const std::string& name = elements[e].name;
    if (name == "vertex") declared_vertices += elements[e].count, last_vertices = e;
    if (name == "face") declared_faces += elements[e].count;
    if (name == "tristrips") declared_strips += elements[e].count;
    if (name == "face" || name == "tristrips") first_polygons = std::min(first_polygons, e), last_polygons = e;
  }
  if (first_polygons < last_vertices && declared_vertices > 0)
    return make_error(subject, "the " + elements[first_polygons].name +
                                   " element comes before the vertex element (the vertices must come first)");
  if (auto begun = sink.begin(declared_vertices, declared_faces); !begun) return begun;

  std::uint64_t vertices = 0, short_faces = 0;
  for (std::size_t e = 0; const ply::Element* element = in.next_element(); ++e) {
    Result<void> read;
    if (element->name == "vertex") {
      read = read_vertices(in, *element, subject, sink);
    } else if (element->name == "face") {
      read = read_faces(in, *element, subject, vertices, sink, short_faces);
    } else if (element->name == "tristrips") {
      read = read_tristrips(in, *element, subject, vertices, sink);
    } else {
      in.skip_records();  // failures are named below
    }
    if (!read) return read;
    if (in.failed()) {
      if (!in.truncated()) return in.error();
      // "truncated: the header declares 8 vertices and 4 faces, but the data ends at face 2"
      const std::string polygons = declared_strips > 0 && declared_faces == 0
                                       ? std::to_string(declared_strips) + " tristrips"
                                       : std::to_string(declared_faces) + " faces";
      return make_error(subject, "truncated: the header declares " + std::to_string(declared_vertices) +
                                     " vertices and " + polygons + ", but the data ends at " + element->name + " " +
                                     std::to_string(in.record()));
    }
    if (element->name == "vertex") vertices += element->count;
    if (e == last_polygons && first_polygons < elements.size()) break;  // what follows is not needed
  }
  if (short_faces > 0)
    reporter.warn(std::string(subject) + ": skipped " + std::to_string(short_faces) +
                  " faces with fewer than 3 corners");
  return {};
}

}  // namespace ictinus::detail
