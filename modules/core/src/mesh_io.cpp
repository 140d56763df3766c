// Mesh reading and writing. Stages of load_mesh:
//   1. read the file into raw vertices and polygons: PLY/OBJ through OpenMesh's
//      readers into our own importer (not an OpenMesh mesh, whose add_face drops
//      non-manifold faces), OFF by our own reader into the same, glTF through tinygltf;
//   2. fan-triangulate polygons, split vertices whose OBJ/PLY corners carry different UVs;
//   3. validate, weld, drop degenerate triangles, compute missing normals;
//   4. measure the topology and say what was found.
// Writers are our own: OFF, OBJ and binary PLY are a few lines each.
#include <ictinus/core/mesh_io.hpp>
#include <ictinus/core/mesh_ops.hpp>

#include <tiny_gltf.h>
#include <OpenMesh/Core/IO/Options.hh>
#include <OpenMesh/Core/IO/importer/BaseImporter.hh>
#include <OpenMesh/Core/IO/reader/OBJReader.hh>
#include <OpenMesh/Core/IO/reader/PLYReader.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <glm/gtc/quaternion.hpp>

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <utility>

namespace ictinus {
namespace {

namespace om = OpenMesh;

std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

std::string first_line(const std::string& text) {
  std::string line = text.substr(0, text.find('\n'));
  while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.pop_back();
  return line;
}

// PLY, OBJ and OFF colours are display values; Mesh holds linear ones.
// The sRGB transfer function of IEC 61966-2-1.
float srgb_to_linear(float c) { return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f); }
float linear_to_srgb(float l) { return l <= 0.0031308f ? 12.92f * l : 1.055f * std::pow(l, 1.0f / 2.4f) - 0.055f; }
vec4 display_to_linear(const vec4& c) { return {srgb_to_linear(c.x), srgb_to_linear(c.y), srgb_to_linear(c.z), c.w}; }

// --- PLY / OBJ through OpenMesh ------------------------------------------------

// Thrown by the importer to stop an OpenMesh reader that would carry on after a
// failed read: its loops run to the header's counts whatever the stream says,
// repeating stale values (a truncated binary PLY would fill its faces with garbage indices).
struct ReadStopped {};

enum AttributeBit : std::uint8_t { kHasNormal = 1, kHasUv = 2, kHasColor = 4, kConflictingNormals = 8 };

// Collects what a reader delivers, as delivered: every polygon, in file order,
// with file indices (validated later, so a bad one is named rather than dropped).
class RawMeshImporter final : public om::IO::BaseImporter {
 public:
  // `watched`: the stream the reader parses; a failed read on it stops the reader.
  explicit RawMeshImporter(const std::istream* watched) : watched_(watched) {}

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
  std::optional<std::string> stopped_at;                         // "vertex 12": the element whose read failed

  std::size_t face_count() const { return face_start.size() - 1; }

  // Vertices.
  om::VertexHandle add_vertex(const om::Vec3f& p) override {
    check_stream("vertex", positions.size());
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
    check_stream("face", face_count());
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
  // Every callback follows the reads that produced its values, so a failed
  // stream here means those values are stale.
  void check_stream(const char* element, std::size_t index) {
    if (watched_ && watched_->fail()) {
      stopped_at = std::string(element) + " " + std::to_string(index);
      throw ReadStopped{};
    }
  }
  // Readers pass OBJ indices through unchecked; an out-of-range one is reported by the face that uses it.
  std::optional<std::size_t> vertex(om::VertexHandle vh) {
    check_stream("vertex", vh.is_valid() ? static_cast<std::size_t>(vh.idx()) : positions.size());
    if (!vh.is_valid() || static_cast<std::size_t>(vh.idx()) >= positions.size()) return std::nullopt;
    return static_cast<std::size_t>(vh.idx());
  }
  template <typename T>
  void set(std::size_t v, std::vector<T>& attribute, const T& value, AttributeBit bit) {
    attribute[v] = value;
    attributes[v] |= bit;
  }

  const std::istream* watched_;
};

// OpenMesh's readers are process-wide singletons that keep per-file state
// (the PLY reader's element list), and its
// omerr/omlog/omout streams are process-wide too: reads take turns, and the
// streams are muted while one runs (the SDK speaks through the Reporter).
std::mutex& openmesh_mutex() {
  static std::mutex mutex;
  return mutex;
}

class MutedOpenMeshStreams {
 public:
  MutedOpenMeshStreams() : err_(omerr().is_enabled()), log_(omlog().is_enabled()), out_(omout().is_enabled()) {
    omerr().disable();
    omlog().disable();
    omout().disable();
  }
  ~MutedOpenMeshStreams() {
    if (err_) omerr().enable();
    if (log_) omlog().enable();
    if (out_) omout().enable();
  }
  MutedOpenMeshStreams(const MutedOpenMeshStreams&) = delete;
  MutedOpenMeshStreams& operator=(const MutedOpenMeshStreams&) = delete;

 private:
  bool err_, log_, out_;
};

// PLYReader loops forever on a header without "end_header" (its keyword loop
// ignores end of file), so that is checked first.
Result<void> check_ply_header(const std::filesystem::path& path, std::string_view subject) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::size_t read = 0;
  while (read < (1u << 20) && std::getline(in, line)) {
    read += line.size() + 1;
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.pop_back();
    if (line == "end_header") return {};
  }
  return make_error(subject, "truncated or not a PLY file: no end_header line");
}

std::string describe_truncation(const RawMeshImporter& raw) {
  std::string text = "truncated: the header declares ";
  if (raw.declared_vertices) text += std::to_string(*raw.declared_vertices) + " vertices and ";
  if (raw.declared_faces) text += std::to_string(*raw.declared_faces) + " faces";
  if (raw.stopped_at) return text + ", but the data ends at " + *raw.stopped_at;
  return text + ", but the file holds " + std::to_string(raw.positions.size()) + " vertices and " +
         std::to_string(raw.face_count()) + " faces";
}

// Runs the reader for `ext` over the file into `raw`; the error says why it failed.
Result<void> run_openmesh_reader(const std::filesystem::path& path, const std::string& ext, std::string_view subject,
                                 RawMeshImporter& raw, std::ifstream& stream) {
  om::IO::BaseReader& reader = ext == ".ply" ? static_cast<om::IO::BaseReader&>(om::IO::PLYReader())
                                             : static_cast<om::IO::BaseReader&>(om::IO::OBJReader());
  om::IO::Options wanted;
  wanted += om::IO::Options::VertexNormal;
  wanted += om::IO::Options::VertexTexCoord;
  wanted += om::IO::Options::VertexColor;
  wanted += om::IO::Options::FaceTexCoord;
  const std::string file = path.string();
  const std::string format = ext.substr(1);

  std::lock_guard lock(openmesh_mutex());
  MutedOpenMeshStreams muted;
  bool ok = false;
  try {
    if (!reader.can_u_read(file)) return make_error(subject, "not a valid " + format + " file (unreadable header)");
    // OBJ is read by name, so that its reader finds .mtl files next to it; it
    // parses line by line into its own string streams, so there is nothing to watch.
    ok = ext == ".obj" ? reader.read(file, raw, wanted) : reader.read(stream, raw, wanted);
  } catch (const ReadStopped&) {
    ok = false;
  } catch (const std::exception& e) {
    return make_error(subject, std::string("OpenMesh: ") + e.what());
  }
  if (raw.stopped_at && !stream.eof()) {
    const bool at_vertex = raw.stopped_at->starts_with("vertex");
    return make_error(
        subject, *raw.stopped_at + (at_vertex ? " has a non-finite or unreadable value" : " has an unreadable index"));
  }
  if (raw.stopped_at || (!ok && stream.eof())) return make_error(subject, describe_truncation(raw));
  if (!ok) return make_error(subject, "OpenMesh could not read it as " + format);
  // PLYReader also stops, without a failed read, at an end of file that falls between two elements.
  if ((raw.declared_vertices && raw.positions.size() < *raw.declared_vertices) ||
      (raw.declared_faces && raw.face_count() < *raw.declared_faces))
    return make_error(subject, describe_truncation(raw));
  return {};
}

// An attribute is kept when every vertex a face uses has it; unused vertices
// keep the importer's defaults. Partial attributes are dropped, not invented.
bool keep_attribute(const RawMeshImporter& raw, const std::vector<std::uint8_t>& used, AttributeBit bit,
                    const char* name, std::string_view subject, const Reporter& reporter) {
  std::size_t with = 0, used_without = 0;
  for (std::size_t v = 0; v < raw.attributes.size(); ++v) {
    if (raw.attributes[v] & bit)
      ++with;
    else if (used[v])
      ++used_without;
  }
  if (with > 0 && used_without > 0)
    reporter.info(std::string(subject) + ": " + std::to_string(used_without) + " vertices in faces have no " + name +
                  "; ignoring the file's " + name);
  return with > 0 && used_without == 0;
}

// Stage 2: polygons to triangles, corner UVs to vertices.
Result<Mesh> triangulate(RawMeshImporter& raw, std::string_view subject, const Reporter& reporter,
                         MeshLoadReport& report) {
  const std::size_t file_vertices = raw.positions.size();
  std::vector<std::uint8_t> used(file_vertices, 0);
  for (std::size_t f = 0; f < raw.face_count(); ++f) {
    for (std::size_t c = raw.face_start[f]; c < raw.face_start[f + 1]; ++c) {
      const int v = raw.corners[c];
      if (v < 0 || static_cast<std::size_t>(v) >= file_vertices)
        return make_error(subject, "face " + std::to_string(f) + " refers to vertex " + std::to_string(v) +
                                       ", but there are " + std::to_string(file_vertices) + " vertices");
      used[v] = 1;
    }
  }
  Mesh mesh;
  mesh.positions = std::move(raw.positions);
  if (keep_attribute(raw, used, kHasNormal, "normals", subject, reporter)) {
    mesh.normals = std::move(raw.normals);
    const auto conflicts = std::count_if(raw.attributes.begin(), raw.attributes.end(),
                                         [](std::uint8_t a) { return a & kConflictingNormals; });
    if (conflicts > 0)
      reporter.warn(std::string(subject) + ": " + std::to_string(conflicts) +
                    " vertices have different normals in different faces; each keeps the last one");
  }
  if (keep_attribute(raw, used, kHasColor, "colors", subject, reporter)) mesh.colors = std::move(raw.colors);
  const bool corner_uvs =
      std::find(raw.face_has_corner_uvs.begin(), raw.face_has_corner_uvs.end(), 1) != raw.face_has_corner_uvs.end();
  if (corner_uvs || keep_attribute(raw, used, kHasUv, "uvs", subject, reporter)) mesh.uvs = std::move(raw.uvs);

  // A vertex takes the UV of the first corner that uses it; a corner with another
  // UV gets a copy of the vertex (one per distinct UV), as a seam needs.
  if (corner_uvs) {
    std::vector<std::uint8_t> claimed(file_vertices, 0);
    std::map<std::pair<int, std::uint64_t>, int> copies;
    for (std::size_t f = 0; f < raw.face_count(); ++f) {
      if (!raw.face_has_corner_uvs[f]) continue;
      for (std::size_t c = raw.face_start[f]; c < raw.face_start[f + 1]; ++c) {
        const int v = raw.corners[c];
        const vec2 uv = raw.corner_uvs[c];
        if (!claimed[v]) {
          claimed[v] = 1;
          mesh.uvs[v] = uv;
          continue;
        }
        if (std::bit_cast<std::uint64_t>(mesh.uvs[v]) == std::bit_cast<std::uint64_t>(uv)) continue;
        const auto [it, inserted] =
            copies.try_emplace({v, std::bit_cast<std::uint64_t>(uv)}, static_cast<int>(mesh.positions.size()));
        if (inserted) {
          const vec3 position = mesh.positions[v];
          mesh.positions.push_back(position);
          mesh.uvs.push_back(uv);
          if (!mesh.normals.empty()) mesh.normals.push_back(vec3(mesh.normals[v]));
          if (!mesh.colors.empty()) mesh.colors.push_back(vec4(mesh.colors[v]));
        }
        raw.corners[c] = it->second;
      }
    }
  }

  std::size_t short_faces = 0;
  for (std::size_t f = 0; f < raw.face_count(); ++f) {
    const std::size_t start = raw.face_start[f], size = raw.face_start[f + 1] - start;
    if (size < 3) {
      ++short_faces;
      continue;
    }
    if (size > 3) ++report.triangulated_polygons;
    for (std::size_t i = 1; i + 1 < size; ++i)
      for (std::size_t c : {start, start + i, start + i + 1})
        mesh.indices.push_back(static_cast<std::uint32_t>(raw.corners[c]));
  }
  if (report.triangulated_polygons > 0)
    reporter.info(std::string(subject) + ": fan-triangulated " + std::to_string(report.triangulated_polygons) +
                  " polygons");
  if (short_faces > 0)
    reporter.warn(std::string(subject) + ": skipped " + std::to_string(short_faces) +
                  " faces with fewer than 3 corners");
  return mesh;
}

// --- OFF, read here -------------------------------------------------------------
//
// OpenMesh's OFFReader reads a face's corner count without checking the stream,
// so a truncated file makes it loop on an uninitialised count (a hang, or garbage
// indices, depending on the build). OFF is small enough to read exactly: the
// keyword ([ST][C][N]OFF), "V F E", V vertex lines (x y z [nx ny nz] [r g b [a]]
// [u v], in the order of the keyword's letters), F face lines (n i0 .. in-1 and
// an optional colour, ignored); '#' starts a comment.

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

Result<void> read_off(const std::filesystem::path& path, std::string_view subject, RawMeshImporter& raw) {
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

// PLY and OBJ through OpenMesh's readers, OFF read here; then triangulated.
Result<Mesh> read_polygons(const std::filesystem::path& path, const std::string& ext, std::string_view subject,
                           const Reporter& reporter, MeshLoadReport& report) {
  if (ext == ".off") {
    RawMeshImporter raw(nullptr);
    if (auto read = read_off(path, subject, raw); !read) return read.error();
    return triangulate(raw, subject, reporter, report);
  }
  if (ext == ".ply")
    if (auto header = check_ply_header(path, subject); !header) return header.error();
  std::ifstream stream;
  if (ext != ".obj") {
    stream.open(path, std::ios::binary);
    if (!stream) return make_error(subject, std::string("cannot open: ") + std::strerror(errno));
  }
  RawMeshImporter raw(ext == ".obj" ? nullptr : &stream);
  if (auto read = run_openmesh_reader(path, ext, subject, raw, stream); !read) return read.error();
  return triangulate(raw, subject, reporter, report);
}

// --- glTF through tinygltf ----------------------------------------------------

// An accessor's elements in place: element i starts at data + i * stride.
struct AccessorData {
  const unsigned char* data = nullptr;
  std::size_t count = 0;
  std::size_t stride = 0;
  int components = 0;
  int component_type = 0;
  bool normalized = false;
};

Result<AccessorData> locate_accessor(const tinygltf::Model& model, int index, std::string_view subject,
                                     const std::string& what) {
  auto fail = [&](const std::string& problem) { return make_error(subject, what + ": " + problem); };
  if (index < 0 || static_cast<std::size_t>(index) >= model.accessors.size())
    return fail("no accessor " + std::to_string(index));
  const tinygltf::Accessor& accessor = model.accessors[index];
  if (accessor.sparse.isSparse) return fail("sparse accessors are not supported");
  if (accessor.bufferView < 0 || static_cast<std::size_t>(accessor.bufferView) >= model.bufferViews.size())
    return fail("accessor " + std::to_string(index) + " has no buffer view");
  const tinygltf::BufferView& view = model.bufferViews[accessor.bufferView];
  if (view.buffer < 0 || static_cast<std::size_t>(view.buffer) >= model.buffers.size())
    return fail("buffer view " + std::to_string(accessor.bufferView) + " has no buffer");
  const std::vector<unsigned char>& buffer = model.buffers[view.buffer].data;
  const int component_size = tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(accessor.componentType));
  const int components = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(accessor.type));
  const int stride = accessor.ByteStride(view);
  if (component_size <= 0 || components <= 0 || stride <= 0)
    return fail("accessor " + std::to_string(index) + " has an invalid type or stride");
  AccessorData a{nullptr,    accessor.count,         static_cast<std::size_t>(stride),
                 components, accessor.componentType, accessor.normalized};
  const std::size_t element_size = static_cast<std::size_t>(component_size) * components;
  const std::size_t start = view.byteOffset + accessor.byteOffset;
  // The count is checked on its own first, so that count * stride cannot wrap around.
  const bool fits = a.count <= buffer.size() && start <= buffer.size() &&
                    (a.count == 0 || start + (a.count - 1) * a.stride + element_size <=
                                         std::min(buffer.size(), view.byteOffset + view.byteLength));
  if (!fits) return fail("accessor " + std::to_string(index) + " reads past the end of its buffer");
  a.data = buffer.data() + start;
  return a;
}

// glTF 2.0 §3.11: normalized integers map to [0, 1] (unsigned) or [-1, 1] (signed).
float read_component(const unsigned char* p, int type, bool normalized) {
  auto load = [p]<typename T>(T) {
    T value;
    std::memcpy(&value, p, sizeof(T));
    return value;
  };
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return load(float{});
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return normalized ? load(std::uint8_t{}) / 255.0f : load(std::uint8_t{});
    case TINYGLTF_COMPONENT_TYPE_BYTE:
      return normalized ? std::max(load(std::int8_t{}) / 127.0f, -1.0f) : load(std::int8_t{});
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return normalized ? load(std::uint16_t{}) / 65535.0f : load(std::uint16_t{});
    case TINYGLTF_COMPONENT_TYPE_SHORT:
      return normalized ? std::max(load(std::int16_t{}) / 32767.0f, -1.0f) : load(std::int16_t{});
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
      return static_cast<float>(load(std::uint32_t{}));
    default:
      return 0.0f;
  }
}

// Reads element i of `a` into up to 4 floats; components the accessor lacks keep `fill`.
vec4 read_element(const AccessorData& a, std::size_t i, vec4 fill) {
  const unsigned char* element = a.data + i * a.stride;
  const int size = tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(a.component_type));
  for (int c = 0; c < std::min(a.components, 4); ++c)
    fill[c] = read_component(element + c * size, a.component_type, a.normalized);
  return fill;
}

Result<std::vector<std::uint32_t>> read_indices(const tinygltf::Model& model, int index, std::string_view subject,
                                                const std::string& what) {
  auto located = locate_accessor(model, index, subject, what);
  if (!located) return located.error();
  const AccessorData& a = *located;
  const int type = a.component_type;
  if (a.components != 1 ||
      (type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
       type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT))
    return make_error(subject, what + ": indices must be unsigned 8, 16 or 32-bit scalars");
  std::vector<std::uint32_t> indices(a.count);
  for (std::size_t i = 0; i < a.count; ++i) {
    const unsigned char* p = a.data + i * a.stride;
    if (type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE) {
      indices[i] = *p;
    } else if (type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
      std::uint16_t value;
      std::memcpy(&value, p, sizeof value);
      indices[i] = value;
    } else {
      std::memcpy(&indices[i], p, sizeof(std::uint32_t));
    }
  }
  return indices;
}

mat4 local_transform(const tinygltf::Node& node) {
  if (node.matrix.size() == 16) {
    mat4 m;
    for (int i = 0; i < 16; ++i) glm::value_ptr(m)[i] = static_cast<float>(node.matrix[i]);  // both column-major
    return m;
  }
  mat4 m(1.0f);
  if (node.translation.size() == 3)
    m = glm::translate(m, vec3(node.translation[0], node.translation[1], node.translation[2]));
  if (node.rotation.size() == 4) {
    const glm::quat q(static_cast<float>(node.rotation[3]), static_cast<float>(node.rotation[0]),
                      static_cast<float>(node.rotation[1]),
                      static_cast<float>(node.rotation[2]));  // glTF stores x, y, z, w
    m *= glm::mat4_cast(q);
  }
  if (node.scale.size() == 3) m = glm::scale(m, vec3(node.scale[0], node.scale[1], node.scale[2]));
  return m;
}

Image8 to_rgba8(const tinygltf::Image& image) {
  if (image.width <= 0 || image.height <= 0 || image.component < 1 || image.component > 4 ||
      (image.bits != 8 && image.bits != 16))
    return {};
  const std::size_t pixels = std::size_t(image.width) * image.height;
  const std::size_t bytes = static_cast<std::size_t>(image.bits / 8);
  if (image.image.size() < pixels * image.component * bytes) return {};
  Image8 out(image.width, image.height, 4, 255);
  for (std::size_t p = 0; p < pixels; ++p) {
    for (int c = 0; c < image.component; ++c) {
      const unsigned char* src = image.image.data() + (p * image.component + c) * bytes;
      std::uint8_t value = *src;
      if (bytes == 2) {
        std::uint16_t wide;
        std::memcpy(&wide, src, 2);
        value = static_cast<std::uint8_t>((wide * 255u + 32767u) / 65535u);
      }
      out.pixels[p * 4 + c] = value;
    }
    if (image.component <= 2) {  // gray or gray + alpha
      std::uint8_t* px = &out.pixels[p * 4];
      if (image.component == 2) px[3] = px[1];
      px[1] = px[2] = px[0];
    }
  }
  return out;
}

class GltfMeshBuilder {
 public:
  GltfMeshBuilder(const tinygltf::Model& model, std::string_view subject, const Reporter& reporter)
      : model_(model), subject_(subject), reporter_(reporter) {}

  Result<Mesh> build() {
    const int scene = model_.defaultScene >= 0 ? model_.defaultScene : (model_.scenes.empty() ? -1 : 0);
    if (scene >= static_cast<int>(model_.scenes.size()))
      return make_error(subject_, "no scene " + std::to_string(scene));
    if (scene < 0) {
      for (std::size_t m = 0; m < model_.meshes.size(); ++m)
        if (auto r = add_mesh(static_cast<int>(m), mat4(1.0f)); !r) return r.error();
    } else {
      for (int node : model_.scenes[scene].nodes)
        if (auto r = add_node(node, mat4(1.0f), 0); !r) return r.error();
    }
    if (!any_uvs_) mesh_.uvs.clear();
    if (!any_colors_) mesh_.colors.clear();
    if (primitives_without_normals_ > 0) {
      if (primitives_without_normals_ < primitives_)
        reporter_.info(std::string(subject_) + ": " + std::to_string(primitives_without_normals_) +
                       " primitives have no NORMAL; ignoring the file's normals");
      mesh_.normals.clear();
    }
    if (skipped_primitives_ > 0)
      reporter_.warn(std::string(subject_) + ": skipped " + std::to_string(skipped_primitives_) +
                     " point or line primitives");
    if (uses_materials_)
      add_materials();
    else
      mesh_.triangle_materials.clear();
    return std::move(mesh_);
  }

 private:
  Result<void> add_node(int index, const mat4& parent, std::size_t depth) {
    if (index < 0 || static_cast<std::size_t>(index) >= model_.nodes.size())
      return make_error(subject_, "no node " + std::to_string(index));
    if (depth > model_.nodes.size()) return make_error(subject_, "the node hierarchy has a cycle");
    const tinygltf::Node& node = model_.nodes[index];
    const mat4 world = parent * local_transform(node);
    if (node.mesh >= 0)
      if (auto r = add_mesh(node.mesh, world); !r) return r;
    for (int child : node.children)
      if (auto r = add_node(child, world, depth + 1); !r) return r;
    return {};
  }

  Result<void> add_mesh(int index, const mat4& world) {
    if (index < 0 || static_cast<std::size_t>(index) >= model_.meshes.size())
      return make_error(subject_, "no mesh " + std::to_string(index));
    const std::vector<tinygltf::Primitive>& primitives = model_.meshes[index].primitives;
    for (std::size_t p = 0; p < primitives.size(); ++p)
      if (auto r =
              add_primitive(primitives[p], world, "mesh " + std::to_string(index) + " primitive " + std::to_string(p));
          !r)
        return r;
    return {};
  }

  Result<void> add_primitive(const tinygltf::Primitive& primitive, const mat4& world, const std::string& what) {
    const int mode = primitive.mode < 0 ? TINYGLTF_MODE_TRIANGLES : primitive.mode;
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN) {
      ++skipped_primitives_;
      return {};
    }
    auto attribute = [&](const char* name) -> std::optional<Result<AccessorData>> {
      const auto it = primitive.attributes.find(name);
      if (it == primitive.attributes.end()) return std::nullopt;
      return locate_accessor(model_, it->second, subject_, what + " " + name);
    };
    const auto positions = attribute("POSITION");
    if (!positions) return make_error(subject_, what + " has no POSITION");
    if (!*positions) return positions->error();
    const AccessorData& position_data = positions->value();
    const std::size_t count = position_data.count;
    const std::size_t base = mesh_.positions.size();

    const mat3 normal_matrix = glm::transpose(glm::inverse(mat3(world)));
    for (std::size_t i = 0; i < count; ++i)
      mesh_.positions.push_back(vec3(world * vec4(vec3(read_element(position_data, i, vec4(0.0f))), 1.0f)));

    ++primitives_;
    mesh_.normals.resize(base + count, vec3(0.0f, 0.0f, 1.0f));
    if (const auto normals = attribute("NORMAL")) {
      if (!*normals) return normals->error();
      if (normals->value().count < count) return make_error(subject_, what + " has fewer normals than positions");
      for (std::size_t i = 0; i < count; ++i) {
        const vec3 n = normal_matrix * vec3(read_element(normals->value(), i, vec4(0.0f)));
        mesh_.normals[base + i] = glm::length(n) > 0.0f ? glm::normalize(n) : vec3(0.0f, 0.0f, 1.0f);
      }
    } else {
      ++primitives_without_normals_;
    }
    mesh_.uvs.resize(base + count, vec2(0.0f));
    if (const auto uvs = attribute("TEXCOORD_0")) {
      if (!*uvs) return uvs->error();
      if (uvs->value().count < count) return make_error(subject_, what + " has fewer TEXCOORD_0 than positions");
      for (std::size_t i = 0; i < count; ++i) mesh_.uvs[base + i] = vec2(read_element(uvs->value(), i, vec4(0.0f)));
      any_uvs_ = true;
    }
    mesh_.colors.resize(base + count, vec4(1.0f));
    if (const auto colors = attribute("COLOR_0")) {
      if (!*colors) return colors->error();
      if (colors->value().count < count) return make_error(subject_, what + " has fewer COLOR_0 than positions");
      for (std::size_t i = 0; i < count; ++i) mesh_.colors[base + i] = read_element(colors->value(), i, vec4(1.0f));
      any_colors_ = true;
    }

    std::vector<std::uint32_t> corners;
    if (primitive.indices >= 0) {
      auto indices = read_indices(model_, primitive.indices, subject_, what + " indices");
      if (!indices) return indices.error();
      corners = std::move(indices).value();
    } else {
      corners.resize(count);
      for (std::size_t i = 0; i < count; ++i) corners[i] = static_cast<std::uint32_t>(i);
    }
    for (std::uint32_t c : corners)
      if (c >= count)
        return make_error(
            subject_, what + ": index " + std::to_string(c) + " out of range (" + std::to_string(count) + " vertices)");

    // A mirroring transform turns counter-clockwise triangles clockwise.
    const bool mirrored = glm::determinant(mat3(world)) < 0.0f;
    const std::uint32_t material =
        primitive.material >= 0 ? static_cast<std::uint32_t>(primitive.material) : kNoMaterial;
    uses_materials_ = uses_materials_ || primitive.material >= 0;
    auto add_triangle = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
      if (mirrored) std::swap(b, c);
      for (std::uint32_t v : {a, b, c}) mesh_.indices.push_back(static_cast<std::uint32_t>(base) + v);
      mesh_.triangle_materials.push_back(material);
    };
    // Strip and fan orders from glTF 2.0 §3.7.2.1.
    if (mode == TINYGLTF_MODE_TRIANGLES) {
      for (std::size_t i = 0; i + 2 < corners.size(); i += 3) add_triangle(corners[i], corners[i + 1], corners[i + 2]);
    } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
      for (std::size_t i = 0; i + 2 < corners.size(); ++i)
        i % 2 == 0 ? add_triangle(corners[i], corners[i + 1], corners[i + 2])
                   : add_triangle(corners[i + 1], corners[i], corners[i + 2]);
    } else {
      for (std::size_t i = 1; i + 1 < corners.size(); ++i) add_triangle(corners[0], corners[i], corners[i + 1]);
    }
    return {};
  }

  void add_materials() {
    for (const tinygltf::Material& source : model_.materials) {
      Material material;
      material.name = source.name;
      const std::vector<double>& factor = source.pbrMetallicRoughness.baseColorFactor;
      if (factor.size() == 4) material.base_color = vec4(factor[0], factor[1], factor[2], factor[3]);
      const tinygltf::TextureInfo& info = source.pbrMetallicRoughness.baseColorTexture;
      if (info.index >= 0) {
        if (info.texCoord != 0)
          reporter_.warn(std::string(subject_) + ": material '" + source.name + "' uses TEXCOORD_" +
                         std::to_string(info.texCoord) + "; only TEXCOORD_0 is read");
        const int image =
            static_cast<std::size_t>(info.index) < model_.textures.size() ? model_.textures[info.index].source : -1;
        if (image >= 0 && static_cast<std::size_t>(image) < model_.images.size())
          material.base_color_texture = to_rgba8(model_.images[image]);
        if (material.base_color_texture.empty())
          reporter_.warn(std::string(subject_) + ": material '" + source.name +
                         "': base colour texture could not be decoded");
      }
      mesh_.materials.push_back(std::move(material));
    }
    const std::uint32_t fallback = static_cast<std::uint32_t>(mesh_.materials.size());
    bool needs_fallback = false;
    for (std::uint32_t& m : mesh_.triangle_materials) {
      if (m == kNoMaterial || m >= fallback) {
        m = fallback;
        needs_fallback = true;
      }
    }
    if (needs_fallback) mesh_.materials.push_back(Material{"default", vec4(1.0f), {}});
  }

  static constexpr std::uint32_t kNoMaterial = ~0u;
  const tinygltf::Model& model_;
  std::string_view subject_;
  const Reporter& reporter_;
  Mesh mesh_;
  std::size_t primitives_ = 0, primitives_without_normals_ = 0, skipped_primitives_ = 0;
  bool any_uvs_ = false, any_colors_ = false, uses_materials_ = false;
};

Result<Mesh> read_gltf(const std::filesystem::path& path, bool binary, std::string_view subject,
                       const Reporter& reporter) {
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string error, warning;
  bool ok = false;
  try {
    ok = binary ? loader.LoadBinaryFromFile(&model, &error, &warning, path.string())
                : loader.LoadASCIIFromFile(&model, &error, &warning, path.string());
  } catch (const std::exception& e) {
    return make_error(subject, std::string("tinygltf: ") + e.what());
  }
  if (!ok)
    return make_error(subject, "cannot read as glTF: " +
                                   (error.empty() ? std::string("tinygltf gave no reason") : first_line(error)));
  if (!warning.empty()) reporter.warn(std::string(subject) + ": " + first_line(warning));
  return GltfMeshBuilder(model, subject, reporter).build();
}

// --- writers ----------------------------------------------------------------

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

template <typename T>
void put_little_endian(std::string& out, T value) {
  auto bytes = std::bit_cast<std::array<char, sizeof(T)>>(value);
  if constexpr (std::endian::native == std::endian::big) std::reverse(bytes.begin(), bytes.end());
  out.append(bytes.data(), bytes.size());
}

// Binary little-endian PLY (Turk, "The PLY Polygon File Format", 1994). Property
// names are those OpenMesh's PLYReader maps: s/t for UVs, and a uchar list
// count (it rejects uint32 list counts).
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

constexpr const char* kReadableExtensions = ".ply .obj .off .gltf .glb";

}  // namespace

Result<Mesh> load_mesh(const std::filesystem::path& path, const MeshLoadOptions& options, const Reporter& reporter,
                       MeshLoadReport* report) {
  const std::string subject = path.string();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return make_error(subject, "no such file");
  if (!std::filesystem::is_regular_file(path, ec)) return make_error(subject, "not a regular file");
  const std::string ext = lower_extension(path);

  MeshLoadReport local;
  Result<Mesh> read =
      make_error(subject, "unknown mesh extension '" + ext + "' (supported: " + kReadableExtensions + ")");
  if (ext == ".ply" || ext == ".obj" || ext == ".off") read = read_polygons(path, ext, subject, reporter, local);
  if (ext == ".gltf" || ext == ".glb") read = read_gltf(path, ext == ".glb", subject, reporter);
  if (!read) return read;
  Mesh mesh = std::move(read).value();

  if (auto valid = validate_mesh(mesh, subject); !valid) return valid.error();
  if (options.weld) {
    local.welded_vertices = weld_vertices(mesh);
    if (local.welded_vertices > 0)
      reporter.info(subject + ": welded " + std::to_string(local.welded_vertices) + " duplicate vertices");
  }
  if (options.remove_degenerate) {
    local.removed_degenerate = remove_degenerate_triangles(mesh);
    if (local.removed_degenerate > 0)
      reporter.warn(subject + ": removed " + std::to_string(local.removed_degenerate) + " degenerate triangles");
  }
  if (mesh.indices.empty())
    return make_error(subject, local.removed_degenerate > 0
                                   ? "no triangles left after removing " + std::to_string(local.removed_degenerate) +
                                         " degenerate ones"
                                   : std::string("no triangles"));

  if (mesh.normals.empty() && options.compute_missing_normals) {
    compute_vertex_normals(mesh);
    local.computed_normals = true;
  }
  for (vec3& n : mesh.normals) {
    const float length = glm::length(n);
    n = length > 0.0f && std::isfinite(length) ? n / length : vec3(0.0f, 0.0f, 1.0f);
  }

  local.topology = analyze_topology(mesh);
  if (local.topology.non_manifold_edges > 0)
    reporter.warn(subject + ": " + std::to_string(local.topology.non_manifold_edges) +
                  " non-manifold edges (used by 3 or more triangles)");
  if (local.topology.boundary_edges > 0)
    reporter.info(subject + ": open surface, " + std::to_string(local.topology.boundary_edges) + " boundary edges");
  if (local.topology.degenerate_triangles > 0)
    reporter.info(subject + ": " + std::to_string(local.topology.degenerate_triangles) + " degenerate triangles kept");
  if (report) *report = local;
  return mesh;
}

Result<void> save_mesh(const std::filesystem::path& path, const Mesh& mesh) {
  const std::string subject = path.string();
  if (auto valid = validate_mesh(mesh, subject); !valid) return valid;
  const std::string ext = lower_extension(path);
  std::string bytes;
  if (ext == ".ply") {
    if (mesh.vertex_count() > std::size_t{INT32_MAX})
      return make_error(subject, "too many vertices for PLY's int indices");
    bytes = ply_bytes(mesh);
  } else if (ext == ".obj") {
    bytes = obj_text(mesh);
  } else if (ext == ".off") {
    bytes = off_text(mesh);
  } else {
    return make_error(subject, "unknown mesh extension '" + ext + "' for writing (supported: .ply .obj .off)");
  }
  std::ofstream out(path, std::ios::binary);
  if (!out) return make_error(subject, std::string("cannot open for writing: ") + std::strerror(errno));
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) return make_error(subject, "write failed");
  return {};
}

}  // namespace ictinus
