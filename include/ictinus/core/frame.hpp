// ictinus/core/frame.hpp: the SDK's world frame, and a scan's own.
//
// Everything after loading is +Y up, in metres: glTF's frame (its specification
// says so), the sky's and the sun's, the samples' framing, turntables and camera
// paths. Many scans are Z-up, or in millimetres: a SourceFrame says which axis of
// the file points up and how long its unit is, and maps the file's points and
// directions into the SDK's frame by a proper rotation (handedness kept, so
// triangles keep their winding and normals their side) and a scale. load_mesh
// applies it (MeshLoadOptions::frame); a package records the frame its input was
// in (streaming::PackageInfo::source_frame), so an engine whose world is Z-up can
// map the package back.
#pragma once

#include <ictinus/core/math.hpp>

#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace ictinus {

enum class Axis : std::uint8_t { kPosX, kPosY, kPosZ, kNegX, kNegY, kNegZ };

inline constexpr std::array<std::string_view, 6> kAxisNames = {"x", "y", "z", "-x", "-y", "-z"};

inline std::string_view to_string(Axis axis) { return kAxisNames[std::size_t(axis)]; }

// "x", "+x", "-x", ... (case-insensitive); nothing for anything else.
inline std::optional<Axis> parse_axis(std::string_view text) {
  std::string t(text.starts_with('+') ? text.substr(1) : text);
  for (char& c : t) c = char(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  for (std::size_t i = 0; i < kAxisNames.size(); ++i)
    if (t == kAxisNames[i]) return Axis(i);
  return std::nullopt;
}

// Metres per unit for "m", "dm", "cm", "mm", "in", "ft", or a positive finite number.
inline std::optional<double> parse_units(std::string_view text) {
  static constexpr std::pair<std::string_view, double> kUnits[] = {{"m", 1.0},    {"dm", 0.1},    {"cm", 0.01},
                                                                   {"mm", 0.001}, {"in", 0.0254}, {"ft", 0.3048}};
  for (const auto& [name, metres] : kUnits)
    if (text == name) return metres;
  double value = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(value) || value <= 0.0)
    return std::nullopt;
  return value;
}

struct SourceFrame {
  Axis up = Axis::kPosY;
  double meters_per_unit = 1.0;

  bool identity() const { return up == Axis::kPosY && meters_per_unit == 1.0; }
  bool operator==(const SourceFrame&) const = default;

  // A file direction in the SDK's frame: the rotation that takes `up` to +Y (about
  // x for a z axis, about z for an x axis; a half turn about x for -y). Exact: it
  // only permutes and negates coordinates.
  vec3 direction(const vec3& d) const {
    switch (up) {
      case Axis::kPosX:
        return {-d.y, d.x, d.z};
      case Axis::kNegX:
        return {d.y, -d.x, d.z};
      case Axis::kPosZ:
        return {d.x, d.z, -d.y};
      case Axis::kNegZ:
        return {d.x, -d.z, d.y};
      case Axis::kNegY:
        return {d.x, -d.y, -d.z};
      case Axis::kPosY:
        break;
    }
    return d;
  }
  // A file point in the SDK's frame: rotated, then in metres.
  vec3 point(const vec3& p) const {
    const vec3 r = direction(p);
    return meters_per_unit == 1.0 ? r : vec3(glm::dvec3(r) * meters_per_unit);  // 3000 mm is 3 m exactly
  }
};

}  // namespace ictinus
