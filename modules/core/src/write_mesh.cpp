// The writers behind save_mesh: OFF, OBJ and binary PLY are a few lines each.
#include "mesh_formats.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cstdint>

namespace ictinus::detail {
namespace {

void append(std::string& out, float value) {
  char buffer[32];
  out.append(buffer,
             std::to_chars(buffer, buffer + sizeof buffer, value).ptr);  // shortest text that reads back exactly
}
void append(std::string& out, std::size_t value) {
  char buffer[24];
  out.append(buffer, std::to_chars(buffer, buffer + sizeof buffer, value).ptr);
}
template <typename... Floats>
void append_floats(std::string& out, Floats... values) {
  ((out += ' ', append(out, values)), ...);
}

std::uint8_t to_display8(float linear) {
  return static_cast<std::uint8_t>(std::lround(std::clamp(linear_to_srgb(linear), 0.0f, 1.0f) * 255.0f));
}
std::uint8_t to_8bit(float value) {
  return static_cast<std::uint8_t>(std::lround(std::clamp(value, 0.0f, 1.0f) * 255.0f));
}

template <typename T>
void put_little_endian(std::string& out, T value) {
  auto bytes = std::bit_cast<std::array<char, sizeof(T)>>(value);
  if constexpr (std::endian::native == std::endian::big) std::reverse(bytes.begin(), bytes.end());
  out.append(bytes.data(), bytes.size());
}

}  // namespace

// OFF as OpenMesh and Geomview read it: "[ST][C][N]OFF", then per vertex
// position [normal] [colour] [uv] (Geomview's OFF documentation).
std::string off_text(const Mesh& mesh) {
  std::string out;
  if (!mesh.uvs.empty()) out += "ST";
  if (!mesh.colors.empty()) out += "C";
  if (!mesh.normals.empty()) out += "N";
  out += "OFF\n";
  append(out, mesh.vertex_count());
  out += ' ';
  append(out, mesh.triangle_count());
  out += " 0\n";
  for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
    const vec3& p = mesh.positions[v];
    append(out, p.x);
    append_floats(out, p.y, p.z);
    if (!mesh.normals.empty()) append_floats(out, mesh.normals[v].x, mesh.normals[v].y, mesh.normals[v].z);
    if (!mesh.colors.empty()) {
      // Integers, so that OpenMesh's reader takes them for 8-bit RGBA.
      const vec4& c = mesh.colors[v];
      for (std::uint8_t value : {to_display8(c.x), to_display8(c.y), to_display8(c.z), to_8bit(c.w)}) {
        out += ' ';
        append(out, std::size_t{value});
      }
    }
    if (!mesh.uvs.empty()) append_floats(out, mesh.uvs[v].x, 1.0f - mesh.uvs[v].y);
    out += '\n';
  }
  for (std::size_t i = 0; i < mesh.indices.size(); i += 3) {
    out += '3';
    for (int c = 0; c < 3; ++c) {
      out += ' ';
      append(out, std::size_t{mesh.indices[i + c]});
    }
    out += '\n';
  }
  return out;
}

std::string obj_text(const Mesh& mesh) {
  std::string out = "# written by Ictinus\n";
  for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
    out += 'v';
    append_floats(out, mesh.positions[v].x, mesh.positions[v].y, mesh.positions[v].z);
    if (!mesh.colors.empty())  // the common "v x y z r g b" extension; OBJ has no alpha
      append_floats(out, linear_to_srgb(mesh.colors[v].x), linear_to_srgb(mesh.colors[v].y),
                    linear_to_srgb(mesh.colors[v].z));
    out += '\n';
  }
  for (const vec2& uv : mesh.uvs) {
    out += "vt";
    append_floats(out, uv.x, 1.0f - uv.y);
    out += '\n';
  }
  for (const vec3& n : mesh.normals) {
    out += "vn";
    append_floats(out, n.x, n.y, n.z);
    out += '\n';
  }
  for (std::size_t i = 0; i < mesh.indices.size(); i += 3) {
    out += 'f';
    for (int c = 0; c < 3; ++c) {
      const std::size_t index = mesh.indices[i + c] + 1;  // OBJ counts from 1
      out += ' ';
      append(out, index);
      if (!mesh.uvs.empty() || !mesh.normals.empty()) out += '/';
      if (!mesh.uvs.empty()) append(out, index);
      if (!mesh.normals.empty()) {
        out += '/';
        append(out, index);
      }
    }
    out += '\n';
  }
  return out;
}

// Binary little-endian PLY (Turk, "The PLY Polygon File Format", 1994), with the
// property names most readers map (s/t for UVs) and a uchar list count (some,
// OpenMesh's PLYReader among them, reject uint32 list counts).
std::string ply_bytes(const Mesh& mesh) {
  std::string out = "ply\nformat binary_little_endian 1.0\ncomment written by Ictinus\nelement vertex ";
  append(out, mesh.vertex_count());
  out += "\nproperty float x\nproperty float y\nproperty float z\n";
  if (!mesh.normals.empty()) out += "property float nx\nproperty float ny\nproperty float nz\n";
  if (!mesh.uvs.empty()) out += "property float s\nproperty float t\n";
  if (!mesh.colors.empty())
    out += "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n";
  out += "element face ";
  append(out, mesh.triangle_count());
  out += "\nproperty list uchar int vertex_indices\nend_header\n";
  for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
    for (float value : {mesh.positions[v].x, mesh.positions[v].y, mesh.positions[v].z}) put_little_endian(out, value);
    if (!mesh.normals.empty())
      for (float value : {mesh.normals[v].x, mesh.normals[v].y, mesh.normals[v].z}) put_little_endian(out, value);
    if (!mesh.uvs.empty())
      for (float value : {mesh.uvs[v].x, 1.0f - mesh.uvs[v].y}) put_little_endian(out, value);
    if (!mesh.colors.empty()) {
      const vec4& c = mesh.colors[v];
      for (std::uint8_t value : {to_display8(c.x), to_display8(c.y), to_display8(c.z), to_8bit(c.w)})
        put_little_endian(out, value);
    }
  }
  for (std::size_t i = 0; i < mesh.indices.size(); i += 3) {
    put_little_endian(out, std::uint8_t{3});
    for (int c = 0; c < 3; ++c) put_little_endian(out, static_cast<std::int32_t>(mesh.indices[i + c]));
  }
  return out;
}

}  // namespace ictinus::detail
