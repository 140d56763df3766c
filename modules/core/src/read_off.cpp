// OFF, read here (into mesh_import.hpp's importer, then triangulated).
//
// OpenMesh's OFFReader reads a face's corner count without checking the stream,
// so a truncated file makes it loop on an uninitialised count (a hang, or garbage
// indices, depending on the build). OFF is small enough to read exactly: the
// keyword ([ST][C][N]OFF), "V F E", V vertex lines (x y z [nx ny nz] [r g b [a]]
// [u v], in the order of the keyword's letters), F face lines (n i0 .. in-1 and
// an optional colour, ignored); '#' starts a comment.
#include "mesh_import.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <istream>
#include <limits>
#include <span>
#include <type_traits>

namespace ictinus::detail {
namespace {

class OffLines {
 public:
  explicit OffLines(std::istream& in) : in_(in) {}
  // The next line with content, comment removed; false at the end of the file.
  bool next(std::string& line) {
    while (std::getline(in_, line)) {
      if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
      if (line.find_first_not_of(" \t\r") != std::string::npos) return true;
    }
    return false;
  }

 private:
  std::istream& in_;
};

// Parses up to `out.size()` numbers from `line`; returns how many it read.
template <typename T>
std::size_t parse_numbers(std::string_view line, std::span<T> out) {
  std::size_t n = 0;
  const char* p = line.data();
  const char* end = line.data() + line.size();
  while (n < out.size()) {
    while (p < end && std::isspace(static_cast<unsigned char>(*p))) ++p;
    if (p == end) break;
    if constexpr (std::is_floating_point_v<T>) {
      // strtof, not from_chars: it also reads "nan" and "inf", which validation then names.
      char* stop = nullptr;
      const std::string token(p,
                              std::find_if(p, end, [](char c) { return std::isspace(static_cast<unsigned char>(c)); }));
      out[n] = std::strtof(token.c_str(), &stop);
      if (stop != token.c_str() + token.size()) break;
      p += token.size();
    } else {
      const auto [next, ec] = std::from_chars(p, end, out[n]);
      if (ec != std::errc() || (next < end && !std::isspace(static_cast<unsigned char>(*next)))) break;
      p = next;
    }
    ++n;
  }
  return n;
}

}  // namespace

Result<void> read_off_polygons(const std::filesystem::path& path, std::string_view subject, RawMeshImporter& raw) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(subject, std::string("cannot open: ") + std::strerror(errno));
  OffLines lines(in);
  std::string line;
  if (!lines.next(line)) return make_error(subject, "empty file");

  // The keyword may share its line with the counts ("OFF 4 2 0").
  std::string_view rest = line;
  rest.remove_prefix(std::min(rest.find_first_not_of(" \t"), rest.size()));
  const std::size_t keyword_end = std::min(rest.find_first_of(" \t\r"), rest.size());
  const std::string keyword(rest.substr(0, keyword_end));
  if (keyword.size() < 3 || keyword.substr(keyword.size() - 3) != "OFF")
    return make_error(subject, "not an OFF file (first word is '" + keyword + "', expected OFF)");
  const std::string prefix = keyword.substr(0, keyword.size() - 3);
  if (prefix.find_first_not_of("STCN") != std::string::npos)
    return make_error(subject, "unsupported OFF variant '" + keyword + "' (supported: [ST][C][N]OFF)");
  const bool has_uv = prefix.find("ST") != std::string::npos;
  const bool has_color = prefix.find('C') != std::string::npos;
  const bool has_normal = prefix.find('N') != std::string::npos;
  rest.remove_prefix(keyword_end);
  if (rest.find("BINARY") != std::string_view::npos) return make_error(subject, "binary OFF is not supported");

  std::string counts_line(rest);
  if (counts_line.find_first_not_of(" \t\r") == std::string::npos && !lines.next(counts_line))
    return make_error(subject, "truncated: no vertex and face counts after " + keyword);
  std::array<long long, 3> counts{};
  if (parse_numbers<long long>(counts_line, counts) < 2 || counts[0] < 0 || counts[1] < 0)
    return make_error(subject,
                      "expected 'vertices faces edges' counts after " + keyword + ", got '" + counts_line + "'");
  raw.declared_vertices = static_cast<std::size_t>(counts[0]);
  raw.declared_faces = static_cast<std::size_t>(counts[1]);

  const std::size_t floats_per_vertex = 3 + (has_normal ? 3 : 0) + (has_color ? 3 : 0) + (has_uv ? 2 : 0);
  std::array<float, 12> values{};
  for (std::size_t v = 0; v < *raw.declared_vertices; ++v) {
    if (!lines.next(line)) return make_error(subject, describe_truncation(raw));
    // A colour may have a fourth (alpha) value: read one more than needed.
    const std::size_t n = parse_numbers<float>(line, std::span(values.data(), floats_per_vertex + (has_color ? 1 : 0)));
    if (n < floats_per_vertex && in.eof()) return make_error(subject, describe_truncation(raw));  // cut mid-line
    if (n < floats_per_vertex)
      return make_error(subject, "vertex " + std::to_string(v) + ": expected " + std::to_string(floats_per_vertex) +
                                     " numbers, got '" + line + "'");
    raw.add_vertex(om::Vec3f(values[0], values[1], values[2]));
    std::size_t at = 3;
    if (has_normal) {
      raw.set_normal(om::VertexHandle(int(v)), om::Vec3f(values[at], values[at + 1], values[at + 2]));
      at += 3;
    }
    if (has_color) {
      const bool alpha = n > floats_per_vertex;
      // Colours are 0-255 integers or 0-1 floats; OFF says nothing, so the range tells.
      const float scale = std::max({values[at], values[at + 1], values[at + 2]}) > 1.0f ? 1.0f / 255.0f : 1.0f;
      raw.set_color(om::VertexHandle(int(v)), om::Vec4f(values[at] * scale, values[at + 1] * scale,
                                                        values[at + 2] * scale, alpha ? values[at + 3] * scale : 1.0f));
      at += alpha ? 4 : 3;
    }
    if (has_uv) raw.set_texcoord(om::VertexHandle(int(v)), om::Vec2f(values[at], values[at + 1]));
  }

  std::vector<long long> face;
  for (std::size_t f = 0; f < *raw.declared_faces; ++f) {
    if (!lines.next(line)) return make_error(subject, describe_truncation(raw));
    long long corners = 0;
    if (parse_numbers<long long>(line, std::span(&corners, 1)) != 1 || corners < 1 || corners > (1 << 16))
      return make_error(subject, "face " + std::to_string(f) + ": expected a corner count, got '" + line + "'");
    face.assign(static_cast<std::size_t>(corners) + 1, 0);
    if (parse_numbers<long long>(line, std::span(face)) != face.size()) {
      if (in.eof()) return make_error(subject, describe_truncation(raw));  // cut mid-line
      return make_error(subject, "face " + std::to_string(f) + ": expected " + std::to_string(corners) +
                                     " vertex indices, got '" + line + "'");
    }
    RawMeshImporter::VHandles handles;
    for (std::size_t c = 1; c < face.size(); ++c)
      handles.emplace_back(static_cast<int>(std::clamp<long long>(face[c], -1, std::numeric_limits<int>::max())));
    raw.add_face(handles);
  }
  return {};
}

}  // namespace ictinus::detail
