// stream_polygons (ictinus/core/polygon_stream.hpp) against small files written
// here whose right answer is known: PLY triangle strips (restarts, joining
// triangles, every other winding flipped) against the same surface as a face
// list; the stream against load_mesh's mesh, format by format (the same parser
// behind both); indices out of range named; a sink's error stopping the stream;
// glTF refused over a memory budget.
#include <ictinus/core/mesh.hpp>
#include <ictinus/core/mesh_io.hpp>
#include <ictinus/core/polygon_stream.hpp>

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

namespace ictinus {
namespace {

namespace fs = std::filesystem;

fs::path temp_path(const std::string& name) {
  const fs::path dir = fs::path(testing::TempDir()) /
                       ("ictinus_polygon_stream_test_" + std::to_string(::getpid()));  // CTest runs tests in parallel
  fs::create_directories(dir);
  return dir / name;
}

void write_file(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(out.good()) << path;
}

template <typename T>
void append_raw(std::string& out, const T& value) {
  static_assert(std::endian::native == std::endian::little, "the binary files here are written little-endian");
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out.append(bytes, sizeof(T));
}

// Records the whole stream, call by call.
struct RecordingSink : PolygonSink {
  std::uint64_t declared_vertices = ~0ull, declared_polygons = ~0ull;
  int begins = 0;
  std::vector<StreamVertex> vertices;
  std::vector<std::vector<std::uint32_t>> polygons;
  std::vector<std::vector<vec2>> uvs;
  std::vector<std::vector<vec3>> normals;

  Result<void> begin(std::uint64_t v, std::uint64_t p) override {
    ++begins;
    declared_vertices = v, declared_polygons = p;
    return {};
  }
  Result<void> vertex(const StreamVertex& v) override {
    EXPECT_EQ(begins, 1) << "begin() comes once, first";
    vertices.push_back(v);
    return {};
  }
  Result<void> polygon(std::span<const std::uint32_t> corners, std::span<const vec2> corner_uvs,
                       std::span<const vec3> corner_normals) override {
    EXPECT_GE(corners.size(), 3u);
    EXPECT_TRUE(corner_uvs.empty() || corner_uvs.size() == corners.size());
    EXPECT_TRUE(corner_normals.empty() || corner_normals.size() == corners.size());
    for (std::uint32_t c : corners) EXPECT_LT(c, vertices.size()) << "a corner names a vertex not yet delivered";
    polygons.emplace_back(corners.begin(), corners.end());
    uvs.emplace_back(corner_uvs.begin(), corner_uvs.end());
    normals.emplace_back(corner_normals.begin(), corner_normals.end());
    return {};
  }
};

// --- PLY triangle strips --------------------------------------------------------

// A W x H grid of vertices in the z = 0 plane, vertex (i, j) = j * W + i at (i, j, 0):
// (W - 1) x (H - 1) quads, two counter-clockwise triangles each (normal +z).
constexpr int kW = 4, kH = 5;
std::uint32_t grid(int i, int j) { return static_cast<std::uint32_t>(j * kW + i); }

// The strip of quad row j, in the order range scans write it: (0, j+1), (0, j), (1, j+1), (1, j), ...
// Its triangle k is (s[k], s[k+1], s[k+2]) for even k and (s[k+1], s[k], s[k+2]) for odd k.
std::vector<int> row_strip(int j) {
  std::vector<int> s;
  for (int i = 0; i < kW; ++i) s.insert(s.end(), {int(grid(i, j + 1)), int(grid(i, j))});
  return s;
}

// The same triangles as a face list: quad (i, j) as the strip makes it.
std::vector<std::array<std::uint32_t, 3>> grid_faces() {
  std::vector<std::array<std::uint32_t, 3>> faces;
  for (int j = 0; j + 1 < kH; ++j)
    for (int i = 0; i + 1 < kW; ++i) {
      faces.push_back({grid(i, j + 1), grid(i, j), grid(i + 1, j + 1)});
      faces.push_back({grid(i + 1, j + 1), grid(i, j), grid(i + 1, j)});
    }
  return faces;
}

// Two strips covering the grid, with every feature the archives use:
//   strip 0: row 0 without its last index (an odd run: 2W - 3 triangles), -1, row 1;
//   strip 1: row 0's missing triangle alone, -1, row 2, joined to row 3 by repeating
//            row 2's last and row 3's first index (four triangles with a repeated index).
// A parity not reset at -1 or at a new strip flips whole rows; a joiner emitted is a
// degenerate triangle; an index dropped loses a triangle.
std::vector<std::vector<int>> grid_strips() {
  std::vector<int> first = row_strip(0);
  first.pop_back();
  first.push_back(-1);
  const std::vector<int> row1 = row_strip(1);
  first.insert(first.end(), row1.begin(), row1.end());

  std::vector<int> second = {int(grid(kW - 1, 1)), int(grid(kW - 2, 0)), int(grid(kW - 1, 0)), -1};
  const std::vector<int> row2 = row_strip(2), row3 = row_strip(3);
  second.insert(second.end(), row2.begin(), row2.end());
  second.push_back(row2.back());
  second.push_back(row3.front());
  second.insert(second.end(), row3.begin(), row3.end());
  return {first, second};
}

std::string ply_header(const std::string& format, const std::string& polygons) {
  return "ply\nformat " + format + " 1.0\ncomment a range scan\nelement vertex " + std::to_string(kW * kH) +
         "\nproperty float x\nproperty float y\nproperty float z\nproperty float confidence\n" + polygons +
         "end_header\n";
}

std::string tristrips_ply(bool binary, const std::vector<std::vector<int>>& strips) {
  // As Stanford's archives declare them: int counts, int indices; a per-vertex value read past.
  std::string out =
      ply_header(binary ? "binary_little_endian" : "ascii",
                 "element tristrips " + std::to_string(strips.size()) + "\nproperty list int int vertex_indices\n");
  for (int j = 0; j < kH; ++j)
    for (int i = 0; i < kW; ++i) {
      if (binary) {
        for (float v : {float(i), float(j), 0.0f, 0.5f}) append_raw(out, v);
      } else {
        out += std::to_string(i) + " " + std::to_string(j) + " 0 0.5\n";
      }
    }
  for (const std::vector<int>& strip : strips) {
    if (binary) {
      append_raw(out, static_cast<std::int32_t>(strip.size()));
      for (int v : strip) append_raw(out, static_cast<std::int32_t>(v));
    } else {
      out += std::to_string(strip.size());
      for (int v : strip) out += " " + std::to_string(v);
      out += "\n";
    }
  }
  return out;
}

std::string face_list_ply() {
  const auto faces = grid_faces();
  std::string out = ply_header(
      "ascii", "element face " + std::to_string(faces.size()) + "\nproperty list uchar int vertex_indices\n");
  for (int j = 0; j < kH; ++j)
    for (int i = 0; i < kW; ++i) out += std::to_string(i) + " " + std::to_string(j) + " 0 0.5\n";
  for (const auto& f : faces)
    out += "3 " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " + std::to_string(f[2]) + "\n";
  return out;
}

// A triangle by its corners' positions, rotated to start at the smallest: equal
// for the same triangle with the same winding, whatever the vertex numbering.
using TriangleKey = std::array<float, 9>;
TriangleKey key(const vec3& a, const vec3& b, const vec3& c) {
  std::array<std::array<float, 3>, 3> corners = {{{a.x, a.y, a.z}, {b.x, b.y, b.z}, {c.x, c.y, c.z}}};
  const auto first = std::min_element(corners.begin(), corners.end()) - corners.begin();
  std::rotate(corners.begin(), corners.begin() + first, corners.end());
  TriangleKey k;
  for (int i = 0; i < 9; ++i) k[i] = corners[i / 3][i % 3];
  return k;
}

std::multiset<TriangleKey> triangles_of(const Mesh& mesh) {
  std::multiset<TriangleKey> out;
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t)
    out.insert(key(mesh.positions[mesh.indices[3 * t]], mesh.positions[mesh.indices[3 * t + 1]],
                   mesh.positions[mesh.indices[3 * t + 2]]));
  return out;
}

TEST(PlyTristrips, LoadToTheFaceListsTrianglesWoundTheSameWay) {
  const fs::path faces = temp_path("grid_faces.ply");
  write_file(faces, face_list_ply());
  const Result<Mesh> expected = load_mesh(faces);
  ASSERT_TRUE(expected.ok()) << expected.error().message;
  ASSERT_EQ(expected->triangle_count(), std::size_t(2 * (kW - 1) * (kH - 1)));

  for (const bool binary : {false, true}) {
    SCOPED_TRACE(binary ? "binary little-endian" : "ascii");
    const fs::path path = temp_path(binary ? "grid_strips_le.ply" : "grid_strips.ply");
    write_file(path, tristrips_ply(binary, grid_strips()));
    MeshLoadReport report;
    const Result<Mesh> mesh = load_mesh(path, {}, {}, &report);
    ASSERT_TRUE(mesh.ok()) << mesh.error().message;
    EXPECT_EQ(report.removed_degenerate, 0u) << "a joining triangle was emitted";
    EXPECT_EQ(triangles_of(*mesh), triangles_of(*expected));
    // Winding against the known normal: every triangle faces +z, so the flips were right.
    for (std::size_t t = 0; t < mesh->triangle_count(); ++t) {
      const vec3 a = mesh->positions[mesh->indices[3 * t]], b = mesh->positions[mesh->indices[3 * t + 1]],
                 c = mesh->positions[mesh->indices[3 * t + 2]];
      EXPECT_GT(glm::cross(b - a, c - a).z, 0.0f) << "triangle " << t;
    }
    EXPECT_TRUE(report.topology.non_manifold_edges == 0 && report.topology.boundary_edges == 2 * (kW - 1 + kH - 1));

    // Streamed: the same triangles, none with a repeated index, and no count declared for strips.
    RecordingSink sink;
    ASSERT_TRUE(stream_polygons(path, sink).ok());
    EXPECT_EQ(sink.declared_vertices, std::uint64_t(kW * kH));
    EXPECT_EQ(sink.declared_polygons, 0u);
    ASSERT_EQ(sink.polygons.size(), grid_faces().size());
    std::multiset<TriangleKey> streamed;
    for (const auto& p : sink.polygons) {
      ASSERT_EQ(p.size(), 3u);
      EXPECT_TRUE(p[0] != p[1] && p[1] != p[2] && p[0] != p[2]);
      streamed.insert(key(sink.vertices[p[0]].position, sink.vertices[p[1]].position, sink.vertices[p[2]].position));
    }
    EXPECT_EQ(streamed, triangles_of(*expected));
  }
}

TEST(PlyTristrips, AnIndexOutOfRangeNamesTheFileAndTheStrip) {
  std::vector<std::vector<int>> strips = grid_strips();
  strips[1][6] = 99;
  for (const bool binary : {false, true}) {
    const fs::path path = temp_path(binary ? "bad_strip_le.ply" : "bad_strip.ply");
    write_file(path, tristrips_ply(binary, strips));
    const std::string expected = path.string() + ": tristrips 1 refers to vertex 99, but there are 20 vertices";
    const Result<Mesh> mesh = load_mesh(path);
    ASSERT_FALSE(mesh.ok());
    EXPECT_EQ(mesh.error().message, expected);
    RecordingSink sink;
    const Result<void> streamed = stream_polygons(path, sink);
    ASSERT_FALSE(streamed.ok());
    EXPECT_EQ(streamed.error().message, expected);
  }
  // Any negative index other than -1 is out of range too, not a restart.
  strips[1][6] = -2;
  const fs::path path = temp_path("negative_strip.ply");
  write_file(path, tristrips_ply(false, strips));
  const Result<Mesh> mesh = load_mesh(path);
  ASSERT_FALSE(mesh.ok());
  EXPECT_NE(mesh.error().message.find("tristrips 1 refers to vertex -2"), std::string::npos) << mesh.error().message;
}

TEST(PlyTristrips, ACutFileIsNamedTruncated) {
  const std::string bytes = tristrips_ply(true, grid_strips());
  const fs::path path = temp_path("cut_strips.ply");
  write_file(path, bytes.substr(0, bytes.size() - 10));
  const Result<Mesh> mesh = load_mesh(path);
  ASSERT_FALSE(mesh.ok());
  EXPECT_NE(mesh.error().message.find("cut_strips.ply: truncated: the header declares 20 vertices and 2 tristrips, "
                                      "but the data ends at tristrips 1"),
            std::string::npos)
      << mesh.error().message;
}

// --- the stream is what load_mesh reads ---------------------------------------------

// load_mesh's mesh before welding against the stream fan-triangulated: corner by
// corner the same position, and the same uv where the stream carries one.
void expect_stream_matches_load(const fs::path& path, std::size_t polygons, bool corner_uvs) {
  SCOPED_TRACE(path.filename().string());
  MeshLoadOptions raw;
  raw.weld = raw.remove_degenerate = raw.repair = false;
  const Result<Mesh> mesh = load_mesh(path, raw);
  ASSERT_TRUE(mesh.ok()) << mesh.error().message;
  RecordingSink sink;
  const Result<void> streamed = stream_polygons(path, sink);
  ASSERT_TRUE(streamed.ok()) << streamed.error().message;
  ASSERT_EQ(sink.polygons.size(), polygons);

  std::size_t corner = 0;
  for (std::size_t p = 0; p < sink.polygons.size(); ++p) {
    const std::vector<std::uint32_t>& face = sink.polygons[p];
    for (std::size_t i = 1; i + 1 < face.size(); ++i) {
      for (const std::size_t c : {std::size_t{0}, i, i + 1}) {
        ASSERT_LT(corner, mesh->indices.size());
        const std::uint32_t v = mesh->indices[corner++];
        EXPECT_EQ(mesh->positions[v], sink.vertices[face[c]].position) << "polygon " << p << " corner " << c;
        if (corner_uvs) {
          ASSERT_EQ(sink.uvs[p].size(), face.size());
          EXPECT_EQ(mesh->uvs[v], sink.uvs[p][c]) << "polygon " << p << " corner " << c;
        }
      }
    }
  }
  EXPECT_EQ(corner, mesh->indices.size());
  // Without seams to split, the vertices are the file's, in its order, attributes included.
  if (!corner_uvs) {
    ASSERT_EQ(mesh->vertex_count(), sink.vertices.size());
    for (std::size_t v = 0; v < sink.vertices.size(); ++v) {
      const StreamVertex& s = sink.vertices[v];
      EXPECT_EQ(mesh->positions[v], s.position);
      if (s.attributes & StreamVertex::kHasNormal) {
        EXPECT_LT(glm::length(mesh->normals[v] - glm::normalize(s.normal)), 1e-6f);
      }
      if (s.attributes & StreamVertex::kHasUv) {
        EXPECT_EQ(mesh->uvs[v], s.uv);
      }
      if (s.attributes & StreamVertex::kHasColor) {
        EXPECT_EQ(mesh->colors[v], s.color);
      }
    }
  }
}

TEST(PolygonStream, DeliversWhatLoadMeshReadsInEveryFormat) {
  // PLY: a triangle, a quad and a pentagon with normals, uvs and 8-bit colours, an
  // extra element between; binary big-endian is core/ply.hpp's, tested there.
  const fs::path ply = temp_path("mixed.ply");
  std::string text =
      "ply\nformat ascii 1.0\nelement vertex 7\nproperty float x\nproperty float y\nproperty float z\n"
      "property float nx\nproperty float ny\nproperty float nz\nproperty float s\nproperty float t\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\nelement material 1\nproperty int id\n"
      "element face 3\nproperty uchar flags\nproperty list uchar int vertex_indices\nend_header\n";
  for (int v = 0; v < 7; ++v)
    text += std::to_string(v) + " " + std::to_string(v * v % 5) + " 0 0 0 2 " + std::to_string(v / 8.0) + " 0.25 " +
            std::to_string(30 * v) + " 128 255\n";
  text += "7\n0 3 0 1 2\n1 4 0 2 3 4\n2 5 0 4 5 6 1\n";
  write_file(ply, text);
  expect_stream_matches_load(ply, 3, false);
  RecordingSink sink;
  ASSERT_TRUE(stream_polygons(ply, sink).ok());
  EXPECT_EQ(sink.declared_vertices, 7u);
  EXPECT_EQ(sink.declared_polygons, 3u);
  EXPECT_EQ(sink.vertices[3].attributes, StreamVertex::kHasNormal | StreamVertex::kHasUv | StreamVertex::kHasColor);
  EXPECT_EQ(sink.vertices[3].uv, vec2(3 / 8.0f, 0.75f));     // t flipped
  EXPECT_NEAR(sink.vertices[3].color.y, 0.2158605f, 1e-6f);  // 128 through the sRGB curve
  EXPECT_EQ(sink.polygons[2], (std::vector<std::uint32_t>{0, 4, 5, 6, 1}));

  // OBJ: corner uvs (a seam load_mesh splits), corner normals, colours, a relative index.
  const fs::path obj = temp_path("seam.obj");
  write_file(obj,
             "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 1 1 0 0 0 1\nv 0 1 0 1 1 1\nv 2 1 0 1 1 0\n"
             "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0.5\nvn 0 0 1\nvn 0 0.6 0.8\n"
             "f 1/1/1 2/2/1 3/3/1\nf 1/5/2 3/4/2 4/1/2\nf 2/2/1 5/5/1 -3/3/1\n");
  expect_stream_matches_load(obj, 3, true);
  RecordingSink obj_sink;
  ASSERT_TRUE(stream_polygons(obj, obj_sink).ok());
  EXPECT_EQ(obj_sink.declared_vertices, 0u);
  EXPECT_EQ(obj_sink.polygons[2], (std::vector<std::uint32_t>{1, 4, 2}));
  EXPECT_EQ(obj_sink.uvs[1], (std::vector<vec2>{{0.5f, 0.5f}, {0.0f, 0.0f}, {0.0f, 1.0f}}));
  EXPECT_EQ(obj_sink.normals[1], (std::vector<vec3>(3, vec3(0, 0.6f, 0.8f))));
  EXPECT_EQ(obj_sink.vertices[1].attributes, StreamVertex::kHasColor);

  // OBJ without texture coordinates: the vertices are the file's.
  const fs::path plain = temp_path("plain.obj");
  write_file(plain, "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\nf 1 3 2\n");
  expect_stream_matches_load(plain, 2, false);

  // OFF: colours in 0-255 and a face of one corner, skipped with a warning on both sides.
  const fs::path off = temp_path("mixed.off");
  write_file(off,
             "COFF\n5 3 0\n0 0 0 255 0 0\n1 0 0 0 255 0\n1 1 0 0 0 255\n0 1 0 9 9 9\n2 2 0 1 1 1\n"
             "4 0 1 2 3\n1 4\n3 2 4 3\n");
  expect_stream_matches_load(off, 2, false);
  std::vector<std::string> warnings;
  Reporter reporter;
  reporter.log = [&](LogLevel level, std::string_view line) {
    if (level == LogLevel::kWarning) warnings.emplace_back(line);
  };
  RecordingSink off_sink;
  ASSERT_TRUE(stream_polygons(off, off_sink, {}, reporter).ok());
  EXPECT_EQ(warnings, (std::vector<std::string>{off.string() + ": skipped 1 faces with fewer than 3 corners"}));
  EXPECT_EQ(off_sink.declared_polygons, 3u);
}

TEST(PolygonStream, IndicesOutOfRangeAreNamedAsLoadMeshNamesThem) {
  const fs::path off = temp_path("bad.off");
  write_file(off, "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
  const fs::path ply = temp_path("bad.ply");
  write_file(ply,
             "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
             "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n");
  const fs::path obj = temp_path("bad.obj");
  write_file(obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\nv 1 1 0\n");
  const std::pair<fs::path, std::string> cases[] = {
      {off, "face 0 refers to vertex 7, but there are 3 vertices"},
      {ply, "face 0 refers to vertex -1, but there are 3 vertices"},
      {obj, "line 4: f 1 2 4: corner 3 '4': refers to vertex 4, and 3 are defined so far"},
  };
  for (const auto& [path, problem] : cases) {
    RecordingSink sink;
    const Result<void> streamed = stream_polygons(path, sink);
    ASSERT_FALSE(streamed.ok()) << path;
    EXPECT_EQ(streamed.error().message, path.string() + ": " + problem);
    EXPECT_TRUE(sink.polygons.empty());
    const Result<Mesh> mesh = load_mesh(path);
    ASSERT_FALSE(mesh.ok()) << path;
    EXPECT_EQ(mesh.error().message, streamed.error().message);
  }
}

// Fails on its `fail_at`th polygon with its own error.
struct FailingSink : RecordingSink {
  std::size_t fail_at = 2;
  Result<void> polygon(std::span<const std::uint32_t> corners, std::span<const vec2> corner_uvs,
                       std::span<const vec3> corner_normals) override {
    if (polygons.size() == fail_at) return make_error("the sink", "disk full");
    return RecordingSink::polygon(corners, corner_uvs, corner_normals);
  }
};

TEST(PolygonStream, ASinkErrorStopsTheStreamAndIsReturned) {
  const fs::path ply = temp_path("many.ply"), obj = temp_path("many.obj"), off = temp_path("many.off"),
                 strips = temp_path("many_strips.ply"), gltf = temp_path("many.gltf");
  std::string ply_text =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 5\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n";
  std::string obj_text = "v 0 0 0\nv 1 0 0\nv 0 1 0\n", off_text = "OFF\n3 5 0\n0 0 0\n1 0 0\n0 1 0\n";
  for (int f = 0; f < 5; ++f) {
    ply_text += "3 0 1 2\n";
    obj_text += "f 1 2 3\n";
    off_text += "3 0 1 2\n";
  }
  write_file(ply, ply_text);
  write_file(obj, obj_text);
  write_file(off, off_text);
  write_file(strips, tristrips_ply(false, grid_strips()));
  // glTF: two triangles, positions and u8 indices in a data URI.
  write_file(
      gltf,
      R"({"asset": {"version": "2.0"}, "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
  "buffers": [{"byteLength": 54, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAACAPwAAgD8AAAAAAAAAAAAAgD8AAAAAAAECAAID"}],
  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 48, "byteLength": 6}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
                {"bufferView": 1, "componentType": 5121, "count": 6, "type": "SCALAR"}]})");
  for (const fs::path& path : {ply, obj, off, strips, gltf}) {
    FailingSink sink;
    sink.fail_at = path == gltf ? 1 : 2;
    const Result<void> streamed = stream_polygons(path, sink);
    ASSERT_FALSE(streamed.ok()) << path;
    EXPECT_EQ(streamed.error().message, "the sink: disk full") << path;
    EXPECT_EQ(sink.polygons.size(), sink.fail_at) << path << ": the stream went on after the error";
  }
  // And the same glTF, streamed whole: its vertices and triangles.
  RecordingSink sink;
  const Result<void> streamed = stream_polygons(gltf, sink);
  ASSERT_TRUE(streamed.ok()) << streamed.error().message;
  EXPECT_EQ(sink.declared_vertices, 4u);
  EXPECT_EQ(sink.declared_polygons, 2u);
  ASSERT_EQ(sink.vertices.size(), 4u);
  EXPECT_EQ(sink.vertices[3].position, vec3(0, 1, 0));
  EXPECT_EQ(sink.vertices[3].attributes, 0);
  EXPECT_EQ(sink.polygons, (std::vector<std::vector<std::uint32_t>>{{0, 1, 2}, {0, 2, 3}}));
}

// --- glTF over a memory budget -------------------------------------------------------

TEST(PolygonStream, GltfOverTheMemoryBudgetIsRefusedBeforeReading) {
  // A quad whose buffer is an external file, padded to 100 kB: what tinygltf would hold.
  std::string bin;
  for (float v : {0.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 1.0f, 1.0f, 0.0f, 0.0f, 1.0f, 0.0f}) append_raw(bin, v);
  for (std::uint8_t i : {0, 1, 2, 0, 2, 3}) append_raw(bin, i);
  bin.resize(100000, '\0');
  write_file(temp_path("big_quad.bin"), bin);
  const fs::path path = temp_path("big.gltf");
  write_file(
      path,
      R"({"asset": {"version": "2.0"}, "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
  "buffers": [{"byteLength": 100000, "uri": "big_quad.bin"}],
  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 48, "byteLength": 6}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
                {"bufferView": 1, "componentType": 5121, "count": 6, "type": "SCALAR"}]})");
  const std::uintmax_t json = fs::file_size(path);

  // A budget the JSON alone fits but not with its buffer: refused, naming the file, before any call.
  PolygonStreamOptions options;
  options.max_memory_bytes = 5 * json + 1000;
  RecordingSink refused;
  const Result<void> over = stream_polygons(path, refused, options);
  ASSERT_FALSE(over.ok());
  const std::string& message = over.error().message;
  EXPECT_EQ(
      message.rfind(
          path.string() + ": reading it needs about " + std::to_string((5 * (json + 100000) + 500) / 1000) + " kB ", 0),
      0u)
      << message;
  EXPECT_NE(message.find("in memory (tinygltf holds the whole file), over the budget of"), std::string::npos)
      << message;
  EXPECT_NE(message.find("convert it to PLY to pack it out of core"), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos);
  EXPECT_EQ(refused.begins, 0);

  // Within the budget, or with none: streamed.
  for (const std::uint64_t budget : {std::uint64_t{0}, std::uint64_t{10} * 1000 * 1000}) {
    options.max_memory_bytes = budget;
    RecordingSink sink;
    const Result<void> streamed = stream_polygons(path, sink, options);
    ASSERT_TRUE(streamed.ok()) << streamed.error().message;
    EXPECT_EQ(sink.polygons, (std::vector<std::vector<std::uint32_t>>{{0, 1, 2}, {0, 2, 3}}));
  }
}

TEST(PolygonStream, WhatCannotBeStreamedIsNamed) {
  RecordingSink sink;
  const fs::path missing = temp_path("missing.ply");
  const Result<void> none = stream_polygons(missing, sink);
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.error().message, missing.string() + ": no such file");
  const fs::path xyz = temp_path("points.xyz");
  write_file(xyz, "0 0 0\n");
  const Result<void> unknown = stream_polygons(xyz, sink);
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message.find(".ply .obj .off .gltf .glb"), std::string::npos);
  // Faces before the vertices they name: refused, not read against no vertices.
  const fs::path backwards = temp_path("backwards.ply");
  write_file(backwards,
             "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int vertex_indices\nelement vertex 3\n"
             "property float x\nproperty float y\nproperty float z\nend_header\n3 0 1 2\n0 0 0\n1 0 0\n0 1 0\n");
  const Result<void> ordered = stream_polygons(backwards, sink);
  ASSERT_FALSE(ordered.ok());
  EXPECT_NE(ordered.error().message.find("backwards.ply: the face element comes before the vertex element"),
            std::string::npos)
      << ordered.error().message;
}

}  // namespace
}  // namespace ictinus
