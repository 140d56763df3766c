// OFF, read here into a PolygonSink: the one OFF reader, for load_mesh (into
// mesh_import.hpp's soup, then triangulated) and for the out-of-core scan.
//
// OpenMesh's OFFReader reads a face's corner count without checking the stream,
// so a truncated file makes it loop on an uninitialised count (a hang, or garbage
// indices, depending on the build). OFF is small enough to read exactly: the
// keyword ([ST][C][N]OFF), "V F E", V vertex lines (x y z [nx ny nz] [r g b [a]]
// [u v], in the order of the keyword's letters), F face lines (n i0 .. in-1 and
// an optional colour, ignored); '#' starts a comment.
#include "mesh_formats.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <istream>
#include <limits>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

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

Result<void> stream_off(const std::filesystem::path& path, std::string_view subject, PolygonSink& sink,
                        const Reporter& reporter) {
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
  const auto declared_vertices = static_cast<std::uint64_t>(counts[0]);
  const auto declared_faces = static_cast<std::uint64_t>(counts[1]);
  if (declared_vertices > std::uint64_t{UINT32_MAX} + 1)  // vertex ids are 32-bit
    return make_error(subject, "the header declares " + std::to_string(declared_vertices) +
                                   " vertices, more than 32-bit indices reach");
  if (auto begun = sink.begin(declared_vertices, declared_faces); !begun) return begun;
  std::uint64_t vertices = 0, faces = 0;  // read so far
  // "truncated: the header declares 8 vertices and 4 faces, but the file holds 8 vertices and 2 faces"
  auto truncated = [&] {
    return make_error(subject, "truncated: the header declares " + std::to_string(declared_vertices) +
                                   " vertices and " + std::to_string(declared_faces) + " faces, but the file holds " +
                                   std::to_string(vertices) + " vertices and " + std::to_string(faces) + " faces");
  };

  const std::size_t floats_per_vertex = 3 + (has_normal ? 3 : 0) + (has_color ? 3 : 0) + (has_uv ? 2 : 0);
  std::array<float, 12> values{};
  for (; vertices < declared_vertices; ++vertices) {
    if (!lines.next(line)) return truncated();
    // A colour may have a fourth (alpha) value: read one more than needed.
    const std::size_t n = parse_numbers<float>(line, std::span(values.data(), floats_per_vertex + (has_color ? 1 : 0)));
    if (n < floats_per_vertex && in.eof()) return truncated();  // cut mid-line
    if (n < floats_per_vertex)
      return make_error(subject, "vertex " + std::to_string(vertices) + ": expected " +
                                     std::to_string(floats_per_vertex) + " numbers, got '" + line + "'");
    StreamVertex v;
    v.position = {values[0], values[1], values[2]};
    std::size_t at = 3;
    if (has_normal) {
      v.normal = {values[at], values[at + 1], values[at + 2]};
      v.attributes |= StreamVertex::kHasNormal;
      at += 3;
    }
    if (has_color) {
      const bool alpha = n > floats_per_vertex;
      // Colours are 0-255 integers or 0-1 floats; OFF says nothing, so the range tells.
      const float scale = std::max({values[at], values[at + 1], values[at + 2]}) > 1.0f ? 1.0f / 255.0f : 1.0f;
      v.color = display_to_linear(vec4(values[at] * scale, values[at + 1] * scale, values[at + 2] * scale,
                                       alpha ? values[at + 3] * scale : 1.0f));
      v.attributes |= StreamVertex::kHasColor;
      at += alpha ? 4 : 3;
    }
    if (has_uv) {
      v.uv = {values[at], 1.0f - values[at + 1]};
      v.attributes |= StreamVertex::kHasUv;
    }
    if (auto delivered = sink.vertex(v); !delivered) return delivered;
  }

  std::vector<long long> face;
  std::vector<std::uint32_t> corners;
  std::uint64_t short_faces = 0;
  for (; faces < declared_faces; ++faces) {
    if (!lines.next(line)) return truncated();
    long long count = 0;
    if (parse_numbers<long long>(line, std::span(&count, 1)) != 1 || count < 1 || count > (1 << 16))
      return make_error(subject, "face " + std::to_string(faces) + ": expected a corner count, got '" + line + "'");
    face.assign(static_cast<std::size_t>(count) + 1, 0);
    if (parse_numbers<long long>(line, std::span(face)) != face.size()) {
      if (in.eof()) return truncated();  // cut mid-line
      return make_error(subject, "face " + std::to_string(faces) + ": expected " + std::to_string(count) +
                                     " vertex indices, got '" + line + "'");
    }
    corners.clear();
    for (std::size_t c = 1; c < face.size(); ++c) {
      if (face[c] < 0 || static_cast<std::uint64_t>(face[c]) >= declared_vertices)
        return make_error(subject, "face " + std::to_string(faces) + " refers to vertex " + std::to_string(face[c]) +
                                       ", but there are " + std::to_string(declared_vertices) + " vertices");
      corners.push_back(static_cast<std::uint32_t>(face[c]));
    }
    if (corners.size() < 3) {
      ++short_faces;
      continue;
    }
    if (auto delivered = sink.polygon(corners, {}, {}); !delivered) return delivered;
  }
  if (short_faces > 0)
    reporter.warn(std::string(subject) + ": skipped " + std::to_string(short_faces) +
                  " faces with fewer than 3 corners");
  return {};
}

}  // namespace ictinus::detail
