// pipeline: the out-of-core pack (out_of_core.hpp) in its three steps over a work
// folder: plan (scan through core's polygon stream, partition by a kd split of a
// centroid grid, one file per cell), cell (pb_geometry on one cell, its cut vertices
// locked, into a partial package) and merge (the partial packages' chunks copied,
// the CBH, meta and TOC); and pack_out_of_core, the three with local processes.
//
// The work folder:
//   plan.json          the job list: options, layout, per cell its size and digest
//   cell-NNNNN.mesh    a cell's input: its vertices, triangles, cut vertices and their normals
//   cell-NNNNN.ipb     its partial package (a package of its clusters, with its own CBH)
//   cell-NNNNN.coarse  its clusters' coarsest LODs, as built (the merge's CBH input)
//   cell-NNNNN.json    its report, written last: the cell is done when it is there
#include <ictinus/cbh/build.hpp>
#include <ictinus/core/bytes.hpp>
#include <ictinus/core/memory.hpp>
#include <ictinus/core/mesh_ops.hpp>
#include <ictinus/core/output_file.hpp>
#include <ictinus/core/polygon_stream.hpp>
#include <ictinus/pb_geometry/build.hpp>
#include <ictinus/pb_texture/bake.hpp>
#include <ictinus/pb_texture/charts.hpp>
#include <ictinus/pb_texture/pack.hpp>
#include <ictinus/pipeline/out_of_core.hpp>
#include <ictinus/pipeline/package_io.hpp>

#include "spill.hpp"

#include <nlohmann/json.hpp>

#define XXH_INLINE_ALL  // header-only: no library to link
#include <xxhash.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <memory>
#include <numeric>
#include <optional>
#include <string>
#include <thread>
#include <tuple>
#include <unordered_map>

namespace ictinus::pipeline {
namespace {

using Clock = std::chrono::steady_clock;
using json = nlohmann::json;
double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

constexpr std::uint32_t kNoCell = 0xffffffffu;
constexpr std::uint32_t kCut = 0xfffffffeu;  // a vertex used by two or more cells

// Bytes of memory one cell triangle costs while pb_geometry builds it (the cell
// mesh, the decimation state, every LOD's buffers): 200 to 230 measured on the
// procedural Parthenon (cells of 0.6M to 5M triangles); the margin is for meshes
// that simplify less evenly.
constexpr std::uint64_t kCellBytesPerTriangle = 280;
// What a process holds before its cell: code, libraries, buffers.
constexpr std::uint64_t kProcessBytes = std::uint64_t{40} << 20;
// Cells are at most this big whatever the budget (a larger budget runs more of them
// at once): small enough to spread over many jobs, large enough that their cuts
// stay a small part of them.
constexpr std::size_t kDefaultCellTriangles = 1'000'000;
// Bytes per triangle of an AO caster's scene (the cell's triangles and its halo's):
// the scene mesh handed to Embree, Embree's own copy and BVH, the rays' results.
// 177 measured on the 200k Parthenon in 6 cells (a cell of 49k triangles and a
// 7.4k halo: 22.8 -> 32.4 MB peak with --bent-normals 64 --ao-distance 2).
constexpr std::uint64_t kAoBytesPerTriangle = 200;
// What the ambient stream adds to a cell's build (every LOD's vertices carry it):
// 69 measured (one cell of the 200k Parthenon, 57.4 -> 70.5 MB).
constexpr std::uint64_t kAmbientBytesPerTriangle = 80;
// What a cell needs to build, with `halo` triangles of other cells beside its own in
// its AO casters' scene (`bent`: bent normals; `ao_texture`: AO textures). The bent
// normals' caster is freed before the build, so it costs only where it is larger;
// the AO textures' lives beside the built cell while its textures bake.
std::uint64_t cell_bytes(std::uint64_t triangles, std::uint64_t halo = 0, bool bent = false, bool ao_texture = false) {
  const std::uint64_t build = triangles * (kCellBytesPerTriangle + (bent ? kAmbientBytesPerTriangle : 0));
  const std::uint64_t caster = (triangles + halo) * kAoBytesPerTriangle;
  return kProcessBytes + (ao_texture ? build + caster : bent ? std::max(build, caster) : build);
}
// Centroid grid: cells along the longest axis of the bounds.
constexpr int kGridResolution = 128;
// Records per chunk of a spill file's bucket.
constexpr std::size_t kRunTriangles = 4096;

// The work folder's formats. A plan or cell file of another version is refused.
constexpr int kPlanVersion = 4;
constexpr std::uint64_t kCellMeshMagic = 0x34485345'4D4C4C43ull;  // "CLLMESH4", little-endian
constexpr std::uint64_t kCoarseMagic = 0x32455352'414F4343ull;    // "CCOARSE2"
constexpr std::uint64_t kChartsMagic = 0x31535452'4148434Cull;    // "LCHARTS1"
constexpr std::uint64_t kSeamsMagic = 0x32534D41'45534C43ull;     // "CLSEAMS2"

std::string hex(std::uint64_t v) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(v));
  return text;
}

std::filesystem::path cell_file(const std::filesystem::path& work, std::uint32_t cell, const char* extension) {
  char stem[32];
  std::snprintf(stem, sizeof stem, "cell-%05u", cell);
  return work / (std::string(stem) + extension);
}

// The file's bytes and, after them, their XXH64: read back whole, checked.
Result<void> write_checked(const std::filesystem::path& path, ByteWriter& w) {
  w.put(std::uint64_t(XXH64(w.bytes.data(), w.bytes.size(), 0)));
  return write_file(path, std::string_view(reinterpret_cast<const char*>(w.bytes.data()), w.bytes.size()));
}
Result<std::vector<std::byte>> read_checked(const std::filesystem::path& path, std::uint64_t magic) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return make_error(path.string(), "cannot be read");
  const auto size = std::size_t(in.tellg());
  std::vector<std::byte> bytes(size);
  in.seekg(0);
  in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(size));
  if (!in) return make_error(path.string(), "cannot be read");
  std::uint64_t head = 0, tail = 0;
  if (size < 16) return make_error(path.string(), "truncated");
  std::memcpy(&head, bytes.data(), 8);
  std::memcpy(&tail, bytes.data() + size - 8, 8);
  if (head != magic) return make_error(path.string(), "not a cell file of this version");
  if (tail != XXH64(bytes.data(), size - 8, 0)) return make_error(path.string(), "checksum mismatch (damaged)");
  bytes.resize(size - 8);
  return bytes;
}

Result<json> read_json(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) return make_error(path.string(), "cannot be read");
  json j = json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return make_error(path.string(), "is not valid JSON (damaged?)");
  return j;
}

// ---- plan: scan ----------------------------------------------------------------
//
// No table over the whole scan is held (spill.hpp): the scan spills its vertices
// in id order and its corners bucketed by vertex-id range; welding sorts hashed
// buckets of vertex keys; each triangle's welded ids and positions come from a
// pass per id range that sends them on bucketed by triangle range, where the
// triangles are put together again in file order. Memory: a range's table, set by
// the budget.

// A vertex as the scan spills it, at its id: the file's vertices, then the corners
// with a UV of their own (OBJ "f v/vt"), each a vertex of its own.
struct VertexRecord {
  std::uint64_t hash = 0;  // of the attributes other than position and UV: part of the welding key
  vec3 position{0.0f};
  vec2 uv{0.0f};
  vec4 color{1.0f};
  float unused = 0.0f;
};
static_assert(sizeof(VertexRecord) == 48);

// A corner vertex's id (the `index`th corner with a UV of its own) before the
// file's vertex count is known; it becomes vertices + index.
constexpr std::uint32_t kCornerBit = 0x80000000u;

// A triangle corner: the vertex it names and its slot, 3 * triangle + corner.
struct Corner {
  std::uint32_t vertex, slot_low, slot_high;
  std::uint64_t slot() const { return std::uint64_t(slot_high) << 32 | slot_low; }
};
// A corner with a UV of its own: a copy of `parent` with that UV.
struct CornerVertex {
  std::uint32_t parent, index;
  vec2 uv;
};
struct ResolvedCorner {
  std::uint32_t index, unused;
  VertexRecord record;
};
// Welding: position and UV bits and the attributes' hash, then the id.
struct WeldRecord {
  std::array<std::uint32_t, 5> bits;
  std::uint32_t id;
  std::uint64_t hash;
  auto key() const { return std::tie(bits, hash, id); }
};
struct IdPair {
  std::uint32_t id, other;
};
// A corner with its welded vertex and position, at its offset in its triangle range.
struct ResolvedSlot {
  std::uint32_t offset, vertex;
  vec3 position;
};
// A triangle of welded ids, its centroid's grid cell and its (area-weighted) normal.
struct Triangle {
  std::array<std::uint32_t, 3> v;
  std::uint32_t grid;
  vec3 face;
};
// A welded vertex's use by a triangle of a cell, with the face normal of that use.
struct Use {
  std::uint32_t vertex, cell, triangle;
  vec3 face;
};
// A triangle given to another cell than its centroid's (the plan's ears, below).
struct Move {
  std::uint32_t triangle, from, to;
};
// Walks a list of moves sorted by triangle beside records that come in triangle
// order: the move of each (find: its index, or none), its cell (operator()).
struct MovedCells {
  const std::vector<Move>& moves;
  std::size_t next = 0;
  std::size_t find(std::uint32_t triangle) {
    while (next < moves.size() && moves[next].triangle < triangle) ++next;
    return next < moves.size() && moves[next].triangle == triangle ? next : moves.size();
  }
  std::uint32_t operator()(std::uint32_t triangle, std::uint32_t cell) {
    const std::size_t k = find(triangle);
    return k < moves.size() ? moves[k].to : cell;
  }
};
// A welded vertex of a cell, as the cell's file needs it.
struct CellVertex {
  std::uint32_t id, cut;
  vec3 position;
  vec2 uv;
  vec4 color;
  vec3 normal;  // over the whole input, for a cut vertex
};

// The ranges the passes work in: vertex ids in ranges of 2^shift, triangle slots in
// ranges of `slots` (a multiple of 3), each range's table within `table_bytes`.
struct Ranges {
  std::uint64_t table_bytes;
  int shift;
  std::uint64_t slots;
  explicit Ranges(std::uint64_t max_memory)
      : table_bytes(std::clamp<std::uint64_t>(max_memory / 4, std::uint64_t{64} << 10, std::uint64_t{1} << 30)),
        shift(std::bit_width(table_bytes / (sizeof(VertexRecord) + 16)) - 1),
        slots(3 * (table_bytes / sizeof(ResolvedSlot) / 3)) {}
  std::uint64_t vertex_size() const { return std::uint64_t{1} << shift; }
  std::size_t vertex_ranges(std::uint64_t vertices) const {
    return std::size_t((vertices + vertex_size() - 1) >> shift);
  }
  std::size_t range_count(std::uint64_t vertices, std::size_t r) const {
    return std::size_t(std::min(vertex_size(), vertices - (std::uint64_t(r) << shift)));
  }
};

// The grid the triangle centroids are counted on.
struct CentroidGrid {
  Aabb bounds;
  std::array<int, 3> cells{1, 1, 1};

  explicit CentroidGrid(const Aabb& b) : bounds(b) {
    const vec3 extent = b.extent();
    const float longest = std::max({extent.x, extent.y, extent.z});
    for (int a = 0; a < 3; ++a)
      cells[a] =
          longest > 0.0f ? std::clamp(int(std::ceil(kGridResolution * extent[a] / longest)), 1, kGridResolution) : 1;
  }
  std::size_t size() const { return std::size_t(cells[0]) * cells[1] * cells[2]; }
  std::size_t index(int x, int y, int z) const { return (std::size_t(z) * cells[1] + y) * cells[0] + x; }
  std::size_t cell_of(const vec3& p) const {
    std::array<int, 3> c{};
    const vec3 extent = bounds.extent();
    for (int a = 0; a < 3; ++a)
      c[a] =
          extent[a] > 0.0f ? std::clamp(int((p[a] - bounds.min[a]) / extent[a] * float(cells[a])), 0, cells[a] - 1) : 0;
    return index(c[0], c[1], c[2]);
  }
};

// The same test as core's remove_degenerate_triangles: zero area (in double), which
// a repeated index (or a repeated position) gives too.
bool degenerate(const vec3& a, const vec3& b, const vec3& c) {
  return glm::length(glm::cross(glm::dvec3(b) - glm::dvec3(a), glm::dvec3(c) - glm::dvec3(a))) == 0.0;
}

// The scan: the stream's vertices (in the SDK's frame) spilled in id order, its
// polygons fan-triangulated into corners bucketed by vertex range, as they come
// (welding needs every vertex first: OBJ may define vertices after faces). A corner
// with a UV of its own (OBJ "f v/vt") is a vertex of its own, a copy of v with vt.
class ScanSink final : public PolygonSink {
 public:
  ScanSink(std::string name, const OutOfCoreOptions& options, const Ranges& ranges, spill::File& vertices,
           spill::Buckets<Corner>& corners, spill::Buckets<Corner>& corner_corners,
           spill::Buckets<CornerVertex>& corner_vertices, const Reporter& reporter)
      : name_(std::move(name)),
        options_(options),
        ranges_(ranges),
        vertices_(vertices),
        corners_(corners),
        corner_corners_(corner_corners),
        corner_vertices_(corner_vertices),
        reporter_(reporter) {
    pending_.reserve(kRunTriangles);
  }

  Aabb bounds;
  std::uint64_t vertices = 0, corner_vertices = 0, triangles = 0;  // triangles: fanned, with degenerate ones
  bool has_uvs = false, has_colors = false;

  Result<void> begin(std::uint64_t vertices, std::uint64_t polygons) override {
    declared_polygons_ = polygons;
    if (vertices >= kCornerBit) return make_error(name_, std::to_string(vertices) + " vertices: too many");
    return {};
  }

  Result<void> vertex(const StreamVertex& v) override {
    const std::uint64_t id = vertices++;
    if (id + 1 >= kCornerBit)
      return make_error(name_, "more than " + std::to_string(kCornerBit - 1) + " vertices: too many");
    VertexRecord r;
    r.position = options_.frame.point(v.position);
    const vec3& p = r.position;
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      return make_error(name_, "vertex " + std::to_string(id) + " has a non-finite coordinate");
    bounds.expand(p);
    if (v.attributes & StreamVertex::kHasUv) r.uv = v.uv, has_uvs = true;
    if (options_.textures && (v.attributes & StreamVertex::kHasColor)) r.color = v.color, has_colors = true;
    // Welded only with a vertex whose other attributes are the same bits, as load_mesh welds.
    std::array<float, 8> rest{};
    if (v.attributes & StreamVertex::kHasNormal) std::memcpy(rest.data(), &v.normal, sizeof(vec3));
    if (v.attributes & StreamVertex::kHasColor) std::memcpy(rest.data() + 3, &v.color, sizeof(vec4));
    rest[7] = float(v.attributes & (StreamVertex::kHasNormal | StreamVertex::kHasColor));
    r.hash = XXH64(rest.data(), sizeof rest, 0);
    pending_.push_back(r);
    return pending_.size() >= kRunTriangles ? flush() : Result<void>{};
  }

  // Corner normals are not kept: every LOD's normals are computed from its geometry.
  Result<void> polygon(std::span<const std::uint32_t> corners, std::span<const vec2> corner_uvs,
                       std::span<const vec3>) override {
    ids_.assign(corners.begin(), corners.end());
    for (std::size_t i = 0; i < corner_uvs.size(); ++i) {
      const auto index = std::uint32_t(corner_vertices++);
      if (corner_vertices + vertices >= kCornerBit) return make_error(name_, "too many corners with a UV of their own");
      if (auto r = corner_vertices_.push(ids_[i] >> ranges_.shift, {ids_[i], index, corner_uvs[i]}); !r) return r;
      ids_[i] = kCornerBit | index;
      has_uvs = true;
    }
    for (std::size_t k = 1; k + 1 < ids_.size(); ++k) {
      const std::uint32_t tri[3] = {ids_[0], ids_[k], ids_[k + 1]};
      for (int c = 0; c < 3; ++c) {
        const std::uint64_t slot = 3 * triangles + std::uint64_t(c);
        const Corner corner{tri[c] & ~kCornerBit, std::uint32_t(slot), std::uint32_t(slot >> 32)};
        auto& to = tri[c] & kCornerBit ? corner_corners_ : corners_;
        if (auto r = to.push(corner.vertex >> ranges_.shift, corner); !r) return r;
      }
      ++triangles;
    }
    if ((++polygons_ & 0xffff) == 0 && declared_polygons_ > 0)
      reporter_.report("scanning", std::min(1.0f, float(polygons_) / float(declared_polygons_)));
    return {};
  }

  Result<void> flush() {
    auto written = vertices_.append(pending_.data(), pending_.size());
    pending_.clear();
    return written;
  }

 private:
  std::string name_;
  const OutOfCoreOptions& options_;
  const Ranges& ranges_;
  spill::File& vertices_;
  spill::Buckets<Corner>&corners_, &corner_corners_;
  spill::Buckets<CornerVertex>& corner_vertices_;
  const Reporter& reporter_;
  std::vector<VertexRecord> pending_;
  std::vector<std::uint32_t> ids_;
  std::uint64_t declared_polygons_ = 0, polygons_ = 0;
};

Result<void> read_vertices(spill::File& file, std::uint64_t first, std::size_t count, std::vector<VertexRecord>& out) {
  out.resize(count);
  return file.read(first * sizeof(VertexRecord), out.data(), count);
}

// Corner vertices: each its parent's record with its own UV, appended after the
// file's vertices in index order (a pass per parent range, one per index range).
Result<void> resolve_corner_vertices(spill::File& vertices, std::uint64_t file_vertices, std::uint64_t count,
                                     spill::Buckets<CornerVertex>& corner_vertices, const Ranges& ranges,
                                     const std::filesystem::path& temp) {
  spill::Buckets<ResolvedCorner> resolved;
  if (auto r = resolved.open(temp / "corner-vertices.bin", kRunTriangles); !r) return r;
  std::vector<VertexRecord> table;
  for (std::size_t r = 0; r < ranges.vertex_ranges(file_vertices); ++r) {
    if (corner_vertices.size(r) == 0) continue;
    const std::uint64_t base = std::uint64_t(r) << ranges.shift;
    if (auto read = read_vertices(vertices, base, ranges.range_count(file_vertices, r), table); !read) return read;
    Result<void> pushed;
    auto each = corner_vertices.for_each(r, [&](const CornerVertex& c) {
      ResolvedCorner out{c.index, 0, table[c.parent - base]};
      out.record.uv = c.uv;
      if (pushed) pushed = resolved.push(c.index >> ranges.shift, out);
    });
    if (!each) return each;
    if (!pushed) return pushed;
  }
  if (auto f = resolved.flush(); !f) return f;
  for (std::size_t r = 0; r < ranges.vertex_ranges(count); ++r) {
    const std::uint64_t base = std::uint64_t(r) << ranges.shift;
    table.assign(ranges.range_count(count, r), VertexRecord{});
    auto each = resolved.for_each(r, [&](const ResolvedCorner& c) { table[c.index - base] = c.record; });
    if (!each) return each;
    if (auto a = vertices.append(table.data(), table.size()); !a) return a;
  }
  return {};
}

// Welds bit-identical vertices (position, UV and every other attribute), as
// load_mesh does: per vertex its representative, the lowest id of its class, into
// `representatives` (one u32 per id, in id order). Counts the classes and the file
// vertices merged into another.
Result<void> weld(spill::File& vertices, std::uint64_t count, std::uint64_t file_vertices, const Ranges& ranges,
                  const std::filesystem::path& temp, spill::File& representatives, std::size_t& unique,
                  std::size_t& welded) {
  const std::size_t hashed = std::size_t(
      std::max<std::uint64_t>(1, (count * sizeof(WeldRecord) + ranges.table_bytes - 1) / ranges.table_bytes));
  spill::Buckets<WeldRecord> keys;
  if (auto r = keys.open(temp / "weld.bin", kRunTriangles); !r) return r;
  std::vector<VertexRecord> table;
  for (std::size_t r = 0; r < ranges.vertex_ranges(count); ++r) {
    const std::uint64_t base = std::uint64_t(r) << ranges.shift;
    if (auto read = read_vertices(vertices, base, ranges.range_count(count, r), table); !read) return read;
    for (std::size_t i = 0; i < table.size(); ++i) {
      WeldRecord k{};
      for (int a = 0; a < 3; ++a) k.bits[std::size_t(a)] = std::bit_cast<std::uint32_t>(table[i].position[a]);
      k.bits[3] = std::bit_cast<std::uint32_t>(table[i].uv.x);
      k.bits[4] = std::bit_cast<std::uint32_t>(table[i].uv.y);
      k.hash = table[i].hash;
      k.id = std::uint32_t(base + i);
      const std::uint64_t h = XXH64(&k, offsetof(WeldRecord, id), k.hash);
      if (auto pushed = keys.push(std::size_t(h % hashed), k); !pushed) return pushed;
    }
  }
  if (auto f = keys.flush(); !f) return f;
  spill::Buckets<IdPair> pairs;
  if (auto r = pairs.open(temp / "welded.bin", kRunTriangles); !r) return r;
  std::vector<WeldRecord> bucket;
  unique = welded = 0;
  for (std::size_t b = 0; b < hashed; ++b) {
    if (auto read = keys.read(b, bucket); !read) return read;
    std::sort(bucket.begin(), bucket.end(), [](const WeldRecord& x, const WeldRecord& y) { return x.key() < y.key(); });
    for (std::size_t i = 0; i < bucket.size();) {
      std::size_t j = i;
      bool file = false;
      for (; j < bucket.size() && bucket[j].bits == bucket[i].bits && bucket[j].hash == bucket[i].hash; ++j) {
        if (bucket[j].id < file_vertices) welded += file ? 1 : 0, file = true;
        if (auto pushed = pairs.push(bucket[j].id >> ranges.shift, {bucket[j].id, bucket[i].id}); !pushed)
          return pushed;
      }
      ++unique;
      i = j;
    }
  }
  keys.close();
  if (auto f = pairs.flush(); !f) return f;
  std::vector<std::uint32_t> reps;
  for (std::size_t r = 0; r < ranges.vertex_ranges(count); ++r) {
    const std::uint64_t base = std::uint64_t(r) << ranges.shift;
    reps.assign(ranges.range_count(count, r), 0);
    auto each = pairs.for_each(r, [&](const IdPair& p) { reps[p.id - base] = p.other; });
    if (!each) return each;
    if (auto a = representatives.append(reps.data(), reps.size()); !a) return a;
  }
  return {};
}

// Every corner's welded vertex and position, into buckets by triangle range: a pass
// per vertex range of `corners` (whose ids start at `first`).
Result<void> dereference(spill::Buckets<Corner>& corners, std::uint64_t first, std::uint64_t count,
                         spill::File& vertices, spill::File& representatives, const Ranges& ranges,
                         spill::Buckets<ResolvedSlot>& out) {
  std::vector<VertexRecord> table;
  std::vector<std::uint32_t> reps;
  for (std::size_t r = 0; r < ranges.vertex_ranges(count); ++r) {
    if (corners.size(r) == 0) continue;
    const std::uint64_t base = std::uint64_t(r) << ranges.shift;
    const std::size_t n = ranges.range_count(count, r);
    if (auto read = read_vertices(vertices, first + base, n, table); !read) return read;
    reps.resize(n);
    if (auto read = representatives.read((first + base) * sizeof(std::uint32_t), reps.data(), n); !read) return read;
    Result<void> pushed;
    auto each = corners.for_each(r, [&](const Corner& c) {
      const std::size_t i = c.vertex - base;
      const std::uint64_t slot = c.slot();
      if (pushed)
        pushed = out.push(std::size_t(slot / ranges.slots),
                          {std::uint32_t(slot % ranges.slots), reps[i], table[i].position});
    });
    if (!each) return each;
    if (!pushed) return pushed;
  }
  return {};
}

// ---- partition: kd split of the centroid grid -------------------------------------

// The kd split's tree: a node splits into two, or is a leaf, a cell (a partition
// cell, numbered in split order). Children come after their parent.
struct KdNode {
  std::uint32_t children[2] = {0, 0};  // both 0: a leaf
  std::uint32_t cell = kNoCell;
};

struct Partition {
  std::vector<std::uint32_t> cell_of_grid;  // per grid cell
  std::uint32_t cells = 0;
  std::vector<KdNode> nodes;  // the root first
};

struct Partitioner {
  const CentroidGrid& grid;
  const std::vector<std::uint32_t>& counts;
  Partition& out;
  std::uint64_t max_triangles;  // per cell, unless one grid cell holds more

  // Splits the grid box [lo, hi) holding `count` triangles into `leaves` cells,
  // along its longest (world) axis that has more than one grid cell, at the slice
  // that best balances the triangles in proportion to the leaves on either side.
  // Grid cells are not split, so a side may come out over `max_triangles`: it is
  // split again.
  void split(std::array<int, 3> lo, std::array<int, 3> hi, std::uint64_t count, std::uint64_t leaves) {
    const auto node = std::uint32_t(out.nodes.size());
    out.nodes.emplace_back();
    if (leaves <= 1 && count > max_triangles) leaves = 2;
    std::array<int, 3> axes{0, 1, 2};
    const vec3 cell = grid.bounds.extent() / vec3(float(grid.cells[0]), float(grid.cells[1]), float(grid.cells[2]));
    std::sort(axes.begin(), axes.end(),
              [&](int a, int b) { return float(hi[a] - lo[a]) * cell[a] > float(hi[b] - lo[b]) * cell[b]; });
    int axis = -1;
    for (int a : axes)
      if (hi[a] - lo[a] > 1) {
        axis = a;
        break;
      }
    if (leaves <= 1 || count == 0 || axis < 0) {
      for (int z = lo[2]; z < hi[2]; ++z)
        for (int y = lo[1]; y < hi[1]; ++y)
          for (int x = lo[0]; x < hi[0]; ++x) out.cell_of_grid[grid.index(x, y, z)] = out.cells;
      out.nodes[node].cell = out.cells++;
      return;
    }
    std::vector<std::uint64_t> slices(std::size_t(hi[axis] - lo[axis]), 0);
    for (int z = lo[2]; z < hi[2]; ++z)
      for (int y = lo[1]; y < hi[1]; ++y)
        for (int x = lo[0]; x < hi[0]; ++x) {
          const int c[3] = {x, y, z};
          slices[std::size_t(c[axis] - lo[axis])] += counts[grid.index(x, y, z)];
        }
    const double target = double(count) * double(leaves / 2) / double(leaves);
    std::uint64_t sum = 0, best_sum = 0;
    int best = 1;
    double best_gap = std::numeric_limits<double>::max();
    for (std::size_t k = 1; k < slices.size(); ++k) {
      sum += slices[k - 1];
      const double gap = std::abs(double(sum) - target);
      if (gap < best_gap) best_gap = gap, best = int(k), best_sum = sum;
    }
    std::uint64_t left_leaves = std::uint64_t(std::llround(double(leaves) * double(best_sum) / double(count)));
    left_leaves = std::clamp<std::uint64_t>(left_leaves, 1, leaves - 1);
    std::array<int, 3> mid_hi = hi, mid_lo = lo;
    mid_hi[axis] = lo[axis] + best;
    mid_lo[axis] = lo[axis] + best;
    out.nodes[node].children[0] = std::uint32_t(out.nodes.size());
    split(lo, mid_hi, best_sum, left_leaves);
    out.nodes[node].children[1] = std::uint32_t(out.nodes.size());
    split(mid_lo, hi, count - best_sum, leaves - left_leaves);
  }
};

// ---- plan: the seam schedule ----------------------------------------------------------

// A cut vertex's corner in one triangle: the triangle's other two vertices in
// winding order, and the cell that holds it.
struct Wedge {
  std::uint32_t vertex, next, prev, cell;
  bool operator<(const Wedge& o) const {
    return std::tie(vertex, next, prev, cell) < std::tie(o.vertex, o.next, o.prev, o.cell);
  }
};

// When a cut vertex stops being locked: it collapses into `into`, a neighbour
// along its seam, at the start of simplification step `step` (LOD step -> step + 1).
struct SeamCollapse {
  std::uint32_t vertex, into;
  std::uint32_t step;
  std::uint32_t cells[2];  // the two cells of its seam, both of which make it
};
static_assert(sizeof(SeamCollapse) == 20);

// Seams that simplify. A cut vertex is locked in both cells, so both keep it; but
// a vertex that both cells collapse at the same step into the same neighbour along
// the seam leaves both sides with the same seam, step after step: no crack, and
// the seam thins as the surface does. The plan decides, from the seam alone, so
// both cells know: each seam is a chain of cut vertices between fixed ends (where
// it meets another seam or the mesh border, or a vertex whose triangles are not
// one fan); at each step every other inner vertex of what is left of the chain
// collapses into its nearer neighbour (a curve: half its vertices per step, as
// the surface keeps a quarter). A collapse a cell's simplifier cannot make is
// listed (CellReport::refused); settling the seams then fixes that vertex, and the
// chain is scheduled again as two chains that end there (settle_round).
struct SeamChain {
  std::uint32_t cells[2];      // the two cells along it, ascending
  std::uint32_t first, count;  // its vertices in SeamChains::vertices, end to end
};
struct SeamVertex {
  std::uint32_t vertex;
  std::uint32_t stable;  // 1: one closed fan, each cell's part of it one piece: a collapse may end here
  vec3 position;
};
static_assert(sizeof(SeamChain) == 16 && sizeof(SeamVertex) == 20);
struct SeamChains {
  std::vector<SeamChain> chains;
  std::vector<SeamVertex> vertices;
};

// The cut vertices' positions, by id: all the seam chains need of the geometry.
struct CutPositions {
  std::vector<std::uint32_t> ids;  // ascending
  std::vector<vec3> positions;
  const vec3& operator[](std::uint32_t v) const {
    return positions[std::size_t(std::lower_bound(ids.begin(), ids.end(), v) - ids.begin())];
  }
};

SeamChains seam_chains(std::vector<Wedge>& wedges, const CutPositions& positions) {
  std::sort(wedges.begin(), wedges.end());
  struct Cut {
    bool inner = false;   // on exactly one seam between two cells, inside the mesh: may collapse
    bool stable = false;  // one closed fan, each cell's part of it in one piece: a collapse may end here
    std::uint32_t seam[2] = {kNoCell, kNoCell};
    std::uint32_t cells[2] = {kNoCell, kNoCell};
  };
  std::unordered_map<std::uint32_t, Cut> cuts;
  for (std::size_t i = 0; i < wedges.size();) {
    std::size_t j = i;
    while (j < wedges.size() && wedges[j].vertex == wedges[i].vertex) ++j;
    Cut& cut = cuts[wedges[i].vertex];
    // The fan: each wedge's successor is the wedge whose `next` is its `prev`.
    std::unordered_map<std::uint32_t, std::size_t> by_next;
    bool manifold = true;
    for (std::size_t k = i; k < j; ++k) manifold &= by_next.emplace(wedges[k].next, k).second;
    std::size_t walked = 0, k = i, runs = 0, seams = 0;
    std::vector<std::uint32_t> cells;
    while (manifold && walked < j - i) {
      auto it = by_next.find(wedges[k].prev);
      if (it == by_next.end()) {
        manifold = false;  // open: the mesh border
        break;
      }
      const std::size_t after = it->second;
      if (wedges[after].cell != wedges[k].cell) {
        ++runs;
        if (seams < 2) cut.seam[seams] = wedges[k].prev;
        ++seams;
      }
      if (std::find(cells.begin(), cells.end(), wedges[k].cell) == cells.end()) cells.push_back(wedges[k].cell);
      k = after;
      ++walked;
    }
    manifold &= walked == j - i && k == i;  // one cycle through every wedge
    cut.stable = manifold && runs == cells.size();
    cut.inner = cut.stable && cells.size() == 2 && seams == 2;
    if (cut.inner) cut.cells[0] = std::min(cells[0], cells[1]), cut.cells[1] = std::max(cells[0], cells[1]);
    i = j;
  }
  // Chains of inner vertices between fixed ends (or closed loops, cut at their lowest id).
  SeamChains out;
  std::unordered_map<std::uint32_t, bool> visited;
  std::vector<std::uint32_t> chain, left;
  std::vector<std::uint32_t> inner;
  for (const auto& [v, cut] : cuts)
    if (cut.inner) inner.push_back(v);
  std::sort(inner.begin(), inner.end());  // deterministic
  auto walk = [&](std::uint32_t from, std::uint32_t to, std::vector<std::uint32_t>& into) {
    // From inner vertex `from` towards its neighbour `to`, to the first vertex that is not inner (or back to the
    // start).
    std::uint32_t previous = from, current = to;
    while (true) {
      into.push_back(current);
      const auto it = cuts.find(current);
      if (it == cuts.end() || !it->second.inner || current == from) return;
      visited[current] = true;
      const std::uint32_t* n = it->second.seam;
      const std::uint32_t next = n[0] == previous ? n[1] : n[0];
      previous = current, current = next;
    }
  };
  for (std::uint32_t start : inner) {
    if (visited[start]) continue;
    visited[start] = true;
    const Cut& cut = cuts[start];
    left.clear(), chain.clear();
    walk(start, cut.seam[0], left);
    if (left.back() == start) {  // a closed loop: cut it at its lowest vertex
      left.pop_back();
      chain = {start};
      chain.insert(chain.end(), left.begin(), left.end());
      std::rotate(chain.begin(), std::min_element(chain.begin(), chain.end()), chain.end());
      chain.push_back(chain.front());
    } else {
      chain.assign(left.rbegin(), left.rend());
      chain.push_back(start);
      walk(start, cut.seam[1], chain);
    }
    out.chains.push_back(
        {{cut.cells[0], cut.cells[1]}, std::uint32_t(out.vertices.size()), std::uint32_t(chain.size())});
    for (std::uint32_t v : chain) {
      const auto it = cuts.find(v);
      out.vertices.push_back({v, std::uint32_t(it != cuts.end() && it->second.stable), positions[v]});
    }
  }
  return out;
}

// The schedule of every chain, each cut at its `fixed` vertices (sorted: collapses
// a cell refused) into chains that end there. Sorted by vertex.
std::vector<SeamCollapse> seam_schedule(const SeamChains& seams, std::span<const std::uint32_t> fixed, int steps) {
  std::vector<SeamCollapse> schedule;
  std::vector<const SeamVertex*> chain, kept;
  // Every other inner vertex per step; the ends stay.
  auto halve = [&](const SeamChain& seam) {
    for (int step = 0; step < steps && chain.size() > 2; ++step) {
      kept = {chain.front()};
      for (std::size_t i = 1; i + 1 < chain.size(); ++i) {
        const SeamVertex &v = *chain[i], &a = *chain[i - 1], &b = *chain[i + 1];
        if (i % 2 == 0 || (!a.stable && !b.stable)) {
          kept.push_back(&v);
          continue;
        }
        const float da = glm::distance(v.position, a.position), db = glm::distance(v.position, b.position);
        const std::uint32_t into = !b.stable || (a.stable && da <= db) ? a.vertex : b.vertex;
        schedule.push_back({v.vertex, into, std::uint32_t(step), {seam.cells[0], seam.cells[1]}});
      }
      kept.push_back(chain.back());
      chain.swap(kept);
    }
  };
  for (const SeamChain& seam : seams.chains) {
    chain.clear();
    for (std::uint32_t i = 0; i < seam.count; ++i) {
      const SeamVertex& v = seams.vertices[seam.first + i];
      chain.push_back(&v);
      if (i + 1 == seam.count || (i > 0 && std::binary_search(fixed.begin(), fixed.end(), v.vertex))) {
        halve(seam);
        chain = {&v};
      }
    }
  }
  std::sort(schedule.begin(), schedule.end(),
            [](const SeamCollapse& a, const SeamCollapse& b) { return a.vertex < b.vertex; });
  return schedule;
}

// ---- the job list -------------------------------------------------------------------

json report_json(const PlanReport& r) {
  return {{"input_vertices", r.input_vertices},
          {"input_triangles", r.input_triangles},
          {"welded_vertices", r.welded_vertices},
          {"removed_degenerate", r.removed_degenerate},
          {"cells", r.cells},
          {"cell_triangles", r.cell_triangles},
          {"largest_cell", r.largest_cell},
          {"cut_vertices", r.cut_vertices},
          {"moved_ears", r.moved_ears},
          {"seam_collapses", r.seam_collapses},
          {"halo_triangles", r.halo_triangles},
          {"largest_halo", r.largest_halo},
          {"scan_seconds", r.scan_seconds},
          {"partition_seconds", r.partition_seconds},
          {"total_seconds", r.total_seconds},
          {"spill_bytes", r.spill_bytes},
          {"cell_file_bytes", r.cell_file_bytes},
          {"peak_memory_bytes", r.peak_memory_bytes}};
}

PlanReport plan_report(const json& j) {
  PlanReport r;
  r.input_vertices = j.at("input_vertices");
  r.input_triangles = j.at("input_triangles");
  r.welded_vertices = j.at("welded_vertices");
  r.removed_degenerate = j.at("removed_degenerate");
  r.cells = j.at("cells");
  r.cell_triangles = j.at("cell_triangles");
  r.largest_cell = j.at("largest_cell");
  r.cut_vertices = j.at("cut_vertices");
  r.moved_ears = j.at("moved_ears");
  r.seam_collapses = j.at("seam_collapses");
  r.halo_triangles = j.at("halo_triangles");
  r.largest_halo = j.at("largest_halo");
  r.scan_seconds = j.at("scan_seconds");
  r.partition_seconds = j.at("partition_seconds");
  r.total_seconds = j.at("total_seconds");
  r.spill_bytes = j.at("spill_bytes");
  r.cell_file_bytes = j.at("cell_file_bytes");
  r.peak_memory_bytes = j.at("peak_memory_bytes");
  return r;
}

json repaired_json(const ManifoldRepair& r) {
  return {{"duplicate_triangles", r.duplicate_triangles},
          {"split_vertices", r.split_vertices},
          {"detached_triangles", r.detached_triangles}};
}

// What a cell needs of the plan, read once.
struct PlanFile {
  Plan plan;
  json document;
  streaming::PackageLayout layout;
  streaming::WriteOptions write;
  pb_geometry::BuildOptions build;  // without threads or locked vertices
  std::vector<std::uint64_t> cell_hashes;
  std::vector<std::uint64_t> cell_sizes, cell_halos;  // per cell: its triangles, its halo's
  // With AO (bent normals or AO textures): the casters' options (max_distance > 0;
  // bias_diagonal the whole scan's), bent normals' rays per vertex, AO textures' per texel.
  bool ao = false;
  shlight::AoBakeOptions ambient{.rays_per_vertex = 0};
  int ao_texture_rays = 0;
  // With textures: the charts' and the bake's options (the texel budget the whole scan's).
  bool textures = false;
  pb_texture::ChartOptions charts;
  pb_texture::MaterialSource material = pb_texture::MaterialSource::kMarble;
  SeamChains seams;                       // WORK/seams.bin
  std::vector<std::uint32_t> exceptions;  // WORK/exceptions.json: seam vertices fixed since, sorted
  std::vector<SeamCollapse> schedule;     // the seams' collapses given the exceptions, by vertex
  // Every chain's inner vertices, sorted: (vertex, chain).
  std::vector<std::pair<std::uint32_t, std::uint32_t>> inner;
  const SeamChain* chain_of(std::uint32_t v) const {
    auto it = std::lower_bound(inner.begin(), inner.end(), std::pair<std::uint32_t, std::uint32_t>{v, 0});
    return it != inner.end() && it->first == v ? &seams.chains[it->second] : nullptr;
  }
};

// The digest of a sorted list of vertex ids.
std::string ids_digest(const std::vector<std::uint32_t>& ids) {
  return hex(XXH64(ids.data(), ids.size() * sizeof(std::uint32_t), 0));
}

// The fixed vertices of one cell's seams (sorted): with the plan, what its schedule depends on.
std::vector<std::uint32_t> cell_exceptions(const PlanFile& plan, std::uint32_t cell) {
  std::vector<std::uint32_t> out;
  for (std::uint32_t v : plan.exceptions) {
    const SeamChain* chain = plan.chain_of(v);
    if (chain && (chain->cells[0] == cell || chain->cells[1] == cell)) out.push_back(v);
  }
  return out;
}

Result<void> write_exceptions(const std::filesystem::path& work, const PlanFile& plan) {
  const json j = {{"plan", plan.plan.id}, {"vertices", plan.exceptions}};
  return write_file(work / "exceptions.json", j.dump() + "\n");
}

// The plan's digest: of everything in it but the digest.
std::string plan_digest(json document) {
  document.erase("id");
  const std::string text = document.dump();
  return hex(XXH64(text.data(), text.size(), 0));
}

Result<PlanFile> read_plan_file(const std::filesystem::path& work) {
  const std::filesystem::path path = work / "plan.json";
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    return make_error(work.string(),
                      "no plan.json: not a work folder of ictinus-pack plan (or its plan did not finish)");
  auto document = read_json(path);
  if (!document) return document.error();
  json& j = *document;
  if (j.value("format", "") != "ictinus-pack plan") return make_error(path.string(), "is not a plan of ictinus-pack");
  if (!j.contains("version") || !j["version"].is_number_integer() || j["version"] != kPlanVersion)
    return make_error(path.string(),
                      "is a plan of format version " + (j.contains("version") ? j["version"].dump() : "?") +
                          "; this ictinus-pack reads version " + std::to_string(kPlanVersion) + ": plan again");
  PlanFile f;
  try {
    if (j.at("id") != plan_digest(j))
      return make_error(path.string(), "digest mismatch (edited or damaged): plan again");
    f.plan.input = j.at("input").get<std::string>();
    f.plan.id = j.at("id");
    f.plan.report = plan_report(j.at("report"));
    const json& cells = j.at("cells");
    f.plan.cells = std::uint32_t(cells.size());
    for (const json& c : cells) {
      f.cell_hashes.push_back(std::stoull(c.at("hash").get<std::string>(), nullptr, 16));
      f.cell_sizes.push_back(c.at("triangles"));
      f.cell_halos.push_back(c.at("halo"));
    }
    const json& layout = j.at("layout");
    const std::vector<float> b = layout.at("bounds");
    if (b.size() != 6) return make_error(path.string(), "bounds: not 6 numbers (damaged)");
    f.layout.bounds.min = vec3(b[0], b[1], b[2]);
    f.layout.bounds.max = vec3(b[3], b[4], b[5]);
    f.layout.lod_count = layout.at("lod_count");
    f.layout.has_uvs = layout.at("has_uvs");
    const int up = layout.at("up");
    if (up < 0 || up > 5) return make_error(path.string(), "up axis " + std::to_string(up) + " (damaged)");
    f.layout.source_frame.up = Axis(up);
    f.layout.source_frame.meters_per_unit = layout.at("meters_per_unit");
    const json& write = j.at("write");
    f.write.zstd_level = write.at("zstd_level");
    f.write.meshopt_codecs = write.at("meshopt_codecs");
    f.write.quantize = write.at("quantize");
    f.write.texel_prediction = write.at("texel_prediction");
    if (const json& t = j.at("textures"); !t.is_null()) {
      f.textures = true;
      const int material = t.at("material");
      if (material < 0 || material > int(pb_texture::MaterialSource::kBaseColorTexture))
        return make_error(path.string(), "material " + std::to_string(material) + " (damaged)");
      f.material = pb_texture::MaterialSource(material);
      f.charts.texture.texel_budget = t.at("texel_budget");
      f.charts.texture.max_size = t.at("max_size");
      f.charts.several_charts_per_cluster = t.at("several_charts");
      f.charts.stretch_passes = t.at("stretch_passes");
      f.charts.hierarchical = t.at("hierarchical");
      f.charts.max_stretch = t.at("max_stretch");
      f.charts.max_split_rounds = t.at("max_split_rounds");
      f.charts.seed = t.at("seed");
    }
    if (const json& a = j.at("ambient"); !a.is_null()) {
      f.ao = true;
      f.ambient.rays_per_vertex = a.at("bent_normal_rays");
      f.ao_texture_rays = a.at("ao_texture_rays");
      f.ambient.seed = a.at("seed");
      f.ambient.max_distance = a.at("max_distance");
      f.ambient.bias = a.at("bias");
      f.ambient.bias_diagonal = f.layout.bounds.diagonal();
      if (f.ambient.rays_per_vertex < 0 || f.ao_texture_rays < 0 || !(f.ambient.max_distance > 0.0f))
        return make_error(path.string(), "ambient: rays or reach out of range (damaged)");
    }
    const json& build = j.at("build");
    f.build.lod_count = f.layout.lod_count;
    f.build.cluster_triangles = build.at("cluster_triangles");
    f.build.max_cluster_radius = build.at("max_cluster_radius");
  } catch (const json::exception& e) {
    return make_error(path.string(), std::string("damaged: ") + e.what());
  }
  f.document = std::move(j);
  // The seams, and the vertices on them fixed since (none until a merge settles the seams).
  auto seams = read_checked(work / "seams.bin", kSeamsMagic);
  if (!seams) return seams.error();
  if (hex(XXH64(seams->data(), seams->size(), 0)) != f.document.value("seams", ""))
    return make_error((work / "seams.bin").string(), "belongs to another plan: plan again");
  ByteReader r{*seams};
  std::uint64_t magic = 0, chains = 0, vertices = 0;
  bool whole = r.get(magic) && r.get(chains) && r.get(vertices) && r.get_all(f.seams.chains, std::size_t(chains)) &&
               r.get_all(f.seams.vertices, std::size_t(vertices)) && r.done();
  for (std::uint32_t c = 0; whole && c < f.seams.chains.size(); ++c) {
    const SeamChain& chain = f.seams.chains[c];
    whole = chain.count >= 2 && chain.first <= vertices && chain.count <= vertices - chain.first &&
            chain.cells[0] < f.plan.cells && chain.cells[1] < f.plan.cells;
    for (std::uint32_t i = 1; whole && i + 1 < chain.count; ++i)
      f.inner.emplace_back(f.seams.vertices[chain.first + i].vertex, c);
  }
  if (!whole) return make_error((work / "seams.bin").string(), "damaged: plan again");
  std::sort(f.inner.begin(), f.inner.end());
  const std::filesystem::path exceptions = work / "exceptions.json";
  if (std::filesystem::exists(exceptions, ec)) {
    auto e = read_json(exceptions);
    if (!e) return e.error();
    try {
      if (e->at("plan") != f.plan.id) return make_error(exceptions.string(), "belongs to another plan: plan again");
      f.exceptions = e->at("vertices").get<std::vector<std::uint32_t>>();
      std::sort(f.exceptions.begin(), f.exceptions.end());
    } catch (const json::exception& x) {
      return make_error(exceptions.string(), std::string("damaged: ") + x.what());
    }
  }
  f.schedule = seam_schedule(f.seams, f.exceptions, f.layout.lod_count - 1);
  return f;
}

std::uint64_t current_resident_bytes() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::strtoull(line.c_str() + 6, nullptr, 10) * 1024;
  return 0;
}

Result<void> check_build_options(const pb_geometry::BuildOptions& build) {
  if (build.chart_uvs || !build.vertex_ambient.empty() || !build.locked_vertices.empty())
    return make_error("options", "the out-of-core build takes no chart UVs, vertex ambient or locked vertices");
  if (build.lod_count < 1 || build.lod_count > 16)
    return make_error("options", "lod_count " + std::to_string(build.lod_count) + " is outside [1, 16]");
  if (build.cluster_triangles < 16)
    return make_error("options", "cluster_triangles " + std::to_string(build.cluster_triangles) + " is below 16");
  return {};
}

}  // namespace

bool can_pack_out_of_core(const std::filesystem::path& input) {
  std::string ext = input.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext == ".ply" || ext == ".obj" || ext == ".off" || ext == ".gltf" || ext == ".glb";
}

std::uint64_t estimate_in_core_bytes(std::size_t triangles) {
  return std::uint64_t{235} * triangles + (std::uint64_t{16} << 20);
}

Result<PlanReport> plan_cells(const std::filesystem::path& input, const std::filesystem::path& work,
                              const OutOfCoreOptions& options, const Reporter& reporter) {
  const Clock::time_point start = Clock::now();
  const std::string name = input.string();
  if (auto ok = check_build_options(options.build); !ok) return ok.error();
  if (options.textures && options.material == pb_texture::MaterialSource::kBaseColorTexture)
    return make_error("options", "out of core, textures bake from vertex colours or marble, not a base-colour texture");
  if (options.bent_normals.rays_per_vertex < 0 || options.ao_texture_rays < 0)
    return make_error("options", "ray counts must be >= 0");
  if (options.ao_texture_rays > 0 && !options.textures)
    return make_error("options", "ao_texture_rays needs textures (it bakes into their atlas)");
  const bool bent = options.bent_normals.rays_per_vertex > 0, ao_texture = options.ao_texture_rays > 0;
  const float reach = options.bent_normals.max_distance;
  if ((bent || ao_texture) && !(reach > 0.0f && std::isfinite(reach)))
    return make_error("options",
                      "out of core, bent normals and AO textures need the rays' reach bounded (max_distance > 0; "
                      "ictinus-pack --ao-distance METRES): a cell casts against its own triangles and those of "
                      "other cells within that reach");
  // Every triangle of another cell that a ray of the cell's could hit goes into its halo.
  const bool halo = (bent || ao_texture) && options.ao_halo;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(input, ec)) return make_error(name, "no such file");
  std::filesystem::create_directories(work, ec);
  if (ec) return make_error(work.string(), "cannot create the work folder: " + ec.message());
  // A previous plan's job list goes first: its cells no longer match.
  std::filesystem::remove(work / "plan.json", ec);
  auto temp = ScratchDirectory::create(options.temp_directory.empty() ? work : options.temp_directory, "spill");
  if (!temp) return temp.error();
  PlanReport report;

  // The cells' size, from the budget unless given.
  std::size_t cell_triangles = options.cell_triangles;
  const std::size_t smallest = 2 * std::size_t(options.build.cluster_triangles);
  if (cell_triangles == 0) {
    const std::uint64_t budget = options.max_memory_bytes;
    // Sized without their halos (not known yet); the jobs that run at once are counted with them.
    const std::uint64_t per_triangle = cell_bytes(1, 0, bent, ao_texture) - kProcessBytes;
    cell_triangles = std::min<std::size_t>(
        kDefaultCellTriangles, budget > kProcessBytes ? std::size_t((budget - kProcessBytes) / per_triangle) : 0);
    if (cell_triangles < smallest)
      return make_error(name, "a memory budget of " + std::to_string(budget >> 20) + " MB is too small: a cell of " +
                                  std::to_string(smallest) + " triangles needs " +
                                  std::to_string(cell_bytes(smallest, 0, bent, ao_texture) >> 20) + " MB");
  }
  report.cell_triangles = cell_triangles;
  const Ranges ranges(options.max_memory_bytes);
  const std::filesystem::path& spill_folder = temp->path();
  auto note_spill = [&](std::uint64_t bytes) { report.spill_bytes = std::max(report.spill_bytes, bytes); };

  // 1. Scan: vertices and corners to spill files.
  spill::File vertices;
  spill::Buckets<Corner> corners, corner_corners;
  spill::Buckets<CornerVertex> corner_vertices;
  for (auto r :
       {vertices.open(spill_folder / "vertices.bin"), corners.open(spill_folder / "corners.bin", kRunTriangles),
        corner_corners.open(spill_folder / "corner-corners.bin", kRunTriangles),
        corner_vertices.open(spill_folder / "corner-uvs.bin", kRunTriangles)})
    if (!r) return r.error();
  ScanSink scan(name, options, ranges, vertices, corners, corner_corners, corner_vertices, reporter);
  PolygonStreamOptions stream;
  stream.max_memory_bytes = options.max_memory_bytes;
  if (auto streamed = stream_polygons(input, scan, stream, reporter); !streamed) return streamed.error();
  for (auto r : {scan.flush(), corners.flush(), corner_corners.flush(), corner_vertices.flush()})
    if (!r) return r.error();
  if (scan.triangles == 0) return make_error(name, "no triangles");
  if (options.textures && options.material == pb_texture::MaterialSource::kVertexColors && !scan.has_colors)
    return make_error(name, "has no vertex colours to bake textures from");
  reporter.report("scanning", 1.0f);
  note_spill(vertices.size() + corners.bytes() + corner_corners.bytes() + corner_vertices.bytes());

  // 2. Weld, over the file's vertices and then the corner vertices.
  const std::uint64_t all_vertices = scan.vertices + scan.corner_vertices;
  if (scan.corner_vertices > 0)
    if (auto r = resolve_corner_vertices(vertices, scan.vertices, scan.corner_vertices, corner_vertices, ranges,
                                         spill_folder);
        !r)
      return r.error();
  corner_vertices.close();
  spill::File representatives;
  if (auto r = representatives.open(spill_folder / "representatives.bin"); !r) return r.error();
  std::size_t unique = 0;
  if (auto r = weld(vertices, all_vertices, scan.vertices, ranges, spill_folder, representatives, unique,
                    report.welded_vertices);
      !r)
    return r.error();
  reporter.report("welding", 1.0f);

  // 3. Dereference: per triangle its welded ids and positions, put together in file
  // order, degenerate ones dropped, counted on the centroid grid.
  const CentroidGrid grid(scan.bounds);
  std::vector<std::uint32_t> counts(grid.size(), 0);
  spill::File triangles_file;
  using TrianglePositions = std::array<vec3, 3>;
  spill::File positions_file;  // with a halo: beside triangles_file, each triangle's corners
  if (halo)
    if (auto r = positions_file.open(spill_folder / "triangle-positions.bin"); !r) return r.error();
  {
    spill::Buckets<ResolvedSlot> slots;
    if (auto r = slots.open(spill_folder / "slots.bin", kRunTriangles); !r) return r.error();
    if (auto r = dereference(corners, 0, scan.vertices, vertices, representatives, ranges, slots); !r) return r.error();
    if (auto r =
            dereference(corner_corners, scan.vertices, scan.corner_vertices, vertices, representatives, ranges, slots);
        !r)
      return r.error();
    if (auto r = slots.flush(); !r) return r.error();
    note_spill(vertices.size() + corners.bytes() + corner_corners.bytes() + representatives.size() + slots.bytes());
    corners.close(), corner_corners.close();
    if (auto r = triangles_file.open(spill_folder / "triangles.bin"); !r) return r.error();
    struct Slot {
      std::uint32_t vertex;
      vec3 position;
    };
    std::vector<Slot> range;
    std::vector<Triangle> out;
    std::vector<TrianglePositions> out_positions;
    out.reserve(kRunTriangles);
    const std::uint64_t total_slots = 3 * scan.triangles;
    for (std::size_t s = 0; std::uint64_t(s) * ranges.slots < total_slots; ++s) {
      range.resize(std::size_t(std::min(ranges.slots, total_slots - std::uint64_t(s) * ranges.slots)));
      if (auto r = slots.for_each(s, [&](const ResolvedSlot& c) { range[c.offset] = {c.vertex, c.position}; }); !r)
        return r.error();
      for (std::size_t t = 0; t < range.size(); t += 3) {
        const vec3 &p0 = range[t].position, &p1 = range[t + 1].position, &p2 = range[t + 2].position;
        if (degenerate(p0, p1, p2)) {
          ++report.removed_degenerate;
          continue;
        }
        const std::uint32_t grid_cell = std::uint32_t(grid.cell_of((p0 + p1 + p2) / 3.0f));
        ++counts[grid_cell];
        out.push_back(
            {{range[t].vertex, range[t + 1].vertex, range[t + 2].vertex}, grid_cell, glm::cross(p1 - p0, p2 - p0)});
        if (halo) out_positions.push_back({p0, p1, p2});
        if (out.size() == kRunTriangles) {
          if (auto r = triangles_file.append(out.data(), out.size()); !r) return r.error();
          if (halo)
            if (auto r = positions_file.append(out_positions.data(), out_positions.size()); !r) return r.error();
          out.clear(), out_positions.clear();
        }
      }
      reporter.report("dereferencing", float(std::uint64_t(s + 1) * ranges.slots) / float(total_slots));
    }
    if (auto r = triangles_file.append(out.data(), out.size()); !r) return r.error();
    if (halo)
      if (auto r = positions_file.append(out_positions.data(), out_positions.size()); !r) return r.error();
    note_spill(vertices.size() + representatives.size() + slots.bytes() + triangles_file.size() +
               positions_file.size());
  }
  representatives.close();
  report.input_triangles = triangles_file.size() / sizeof(Triangle);
  if (report.input_triangles == 0) return make_error(name, "no triangles");
  if (report.input_triangles >= kCut)
    return make_error(name, std::to_string(report.input_triangles) + " triangles: too many");
  report.scan_seconds = seconds_since(start);

  // 4. Partition.
  Clock::time_point stage = Clock::now();
  Partition partition;
  partition.cell_of_grid.assign(grid.size(), 0);
  {
    const std::uint64_t leaves =
        std::max<std::uint64_t>(1, (report.input_triangles + cell_triangles - 1) / cell_triangles);
    Partitioner p{grid, counts, partition, cell_triangles};
    p.split({0, 0, 0}, grid.cells, report.input_triangles, leaves);
  }
  std::vector<std::uint32_t>().swap(counts);

  // Every corner's use of its vertex (with the face's area-weighted normal) into
  // buckets by vertex range.
  spill::Buckets<Use> uses;
  std::vector<std::size_t> sizes(partition.cells, 0);
  if (auto r = uses.open(spill_folder / "uses.bin", kRunTriangles); !r) return r.error();
  const std::uint64_t total_triangles = report.input_triangles;
  std::vector<Triangle> chunk;
  std::vector<TrianglePositions> chunk_positions;
  // Triangles [done, done + chunk) and, with a halo, their corners.
  auto read_chunk = [&](std::uint64_t done) -> Result<void> {
    chunk.resize(std::size_t(std::min<std::uint64_t>(kRunTriangles, total_triangles - done)));
    if (auto r = triangles_file.read(done * sizeof(Triangle), chunk.data(), chunk.size()); !r) return r;
    if (!halo) return {};
    chunk_positions.resize(chunk.size());
    return positions_file.read(done * sizeof(TrianglePositions), chunk_positions.data(), chunk_positions.size());
  };
  for (std::uint64_t done = 0; done < total_triangles;) {
    if (auto r = read_chunk(done); !r) return r.error();
    for (std::size_t i = 0; i < chunk.size(); ++i) {
      const Triangle& t = chunk[i];
      const std::uint32_t c = partition.cell_of_grid[t.grid];
      for (std::uint32_t v : t.v)
        if (auto r = uses.push(v >> ranges.shift, {v, c, std::uint32_t(done + i), t.face}); !r) return r.error();
      ++sizes[c];
    }
    done += chunk.size();
    if ((done & 0xfffff) < kRunTriangles) reporter.report("partitioning", float(done) / float(total_triangles));
  }
  if (auto r = uses.flush(); !r) return r.error();

  // Cuts without ears. A cut along grid planes is jagged: many a triangle has two
  // edges on it, the tip between them used by no other triangle of its cell. Such a
  // tip is a corner of whatever chart holds the ear (a chart's outline turns at
  // every ear, whose triangle is then flat in UV), and a cut vertex for nothing.
  // Where all the tip's other triangles are in one other cell, the ear moves there
  // (the tip leaves the cut; that cell already has the ear's other two vertices),
  // while that cell has room. Where two ears of a zigzag face each other (each
  // one's tip a vertex of the other), moving both would only swap them and split
  // the cells' triangles round those vertices in two: a round moves the ears of
  // lower cells only, the next those of higher ones (after which a move seldom
  // makes another ear).
  std::vector<Move> moves;  // by triangle
  for (int round = 0; round < 2; ++round) {
    struct Fan {  // a vertex's first two cells, their triangles' count and one triangle of each
      std::uint32_t cell[2], count[2], triangle[2];
    };
    constexpr std::uint32_t kMany = kNoCell - 1;
    std::vector<Fan> fans;
    std::vector<Move> ears;
    for (std::size_t r = 0; r < ranges.vertex_ranges(all_vertices); ++r) {
      if (uses.size(r) == 0) continue;
      const std::uint64_t base = std::uint64_t(r) << ranges.shift;
      fans.assign(ranges.range_count(all_vertices, r), Fan{{kNoCell, kNoCell}, {0, 0}, {0, 0}});
      MovedCells cell_of{moves};
      auto each = uses.for_each(r, [&](const Use& u) {
        Fan& f = fans[std::size_t(u.vertex - base)];
        const std::uint32_t c = cell_of(u.triangle, u.cell);
        for (int k = 0; k < 2; ++k) {
          if (f.cell[k] == kNoCell) f.cell[k] = c, f.triangle[k] = u.triangle;
          if (f.cell[k] == c) return void(++f.count[k]);
        }
        f.cell[1] = kMany;  // a third cell
      });
      if (!each) return each.error();
      for (const Fan& f : fans)
        if (f.cell[1] != kNoCell && f.cell[1] != kMany)
          for (int k = 0; k < 2; ++k)
            if (f.count[k] == 1 && f.count[1 - k] >= 2 && (f.cell[k] < f.cell[1 - k]) == (round % 2 == 0))
              ears.push_back({f.triangle[k], f.cell[k], f.cell[1 - k]});
    }
    // One move per triangle (the first tip's, by cell).
    std::sort(ears.begin(), ears.end(),
              [](const Move& a, const Move& b) { return std::tie(a.triangle, a.to) < std::tie(b.triangle, b.to); });
    ears.erase(
        std::unique(ears.begin(), ears.end(), [](const Move& a, const Move& b) { return a.triangle == b.triangle; }),
        ears.end());
    // In triangle order, while the cell has room.
    std::vector<Move> made;
    for (std::size_t i = 0; i < ears.size(); ++i) {
      const Move& e = ears[i];
      if (sizes[e.to] >= cell_triangles) continue;
      --sizes[e.from], ++sizes[e.to];
      made.push_back(e);
    }
    if (made.empty()) break;
    // Into the moves so far: a triangle moved twice keeps this round's move (std::merge
    // puts the first range's first among equals; past the round only `to` is read).
    const auto by_triangle = [](const Move& x, const Move& y) { return x.triangle < y.triangle; };
    std::vector<Move> merged;
    std::merge(made.begin(), made.end(), moves.begin(), moves.end(), std::back_inserter(merged), by_triangle);
    merged.erase(std::unique(merged.begin(), merged.end(),
                             [](const Move& x, const Move& y) { return x.triangle == y.triangle; }),
                 merged.end());
    moves.swap(merged);
  }
  report.moved_ears = moves.size();

  // The triangles into per-cell buckets, each in its cell after the moves.
  spill::Buckets<std::array<std::uint32_t, 3>> cell_triangles_spill;
  std::vector<Aabb> cell_boxes(partition.cells);  // with a halo: the box of each cell's triangles
  if (auto r = cell_triangles_spill.open(spill_folder / "cell-triangles.bin", kRunTriangles); !r) return r.error();
  {
    MovedCells cell_of{moves};
    for (std::uint64_t done = 0; done < total_triangles;) {
      if (auto r = read_chunk(done); !r) return r.error();
      for (std::size_t i = 0; i < chunk.size(); ++i) {
        const std::uint32_t c = cell_of(std::uint32_t(done + i), partition.cell_of_grid[chunk[i].grid]);
        if (auto r = cell_triangles_spill.push(c, chunk[i].v); !r) return r.error();
        if (halo)
          for (const vec3& p : chunk_positions[i]) cell_boxes[c].expand(p);
      }
      done += chunk.size();
    }
  }
  if (auto r = cell_triangles_spill.flush(); !r) return r.error();
  note_spill(vertices.size() + triangles_file.size() + positions_file.size() + cell_triangles_spill.bytes() +
             uses.bytes());

  // The halos: each triangle's corners into the halo of every other cell whose box,
  // grown by the rays' reach, its box overlaps (a superset of what a ray of that
  // reach from the cell can hit). Candidate cells come from the kd tree, each node
  // boxed by its cells' boxes: a triangle visits the nodes its grown box overlaps.
  spill::Buckets<TrianglePositions> halos;
  if (halo) {
    std::vector<Aabb> node_boxes(partition.nodes.size());
    for (std::size_t n = partition.nodes.size(); n-- > 0;) {  // children after their parent
      const KdNode& node = partition.nodes[n];
      if (node.cell != kNoCell)
        node_boxes[n] = cell_boxes[node.cell];
      else
        for (std::uint32_t child : node.children) node_boxes[n].expand(node_boxes[child]);
    }
    auto overlaps = [](const Aabb& a, const Aabb& b) {
      return !a.empty() && !b.empty() && glm::all(glm::lessThanEqual(a.min, b.max)) &&
             glm::all(glm::lessThanEqual(b.min, a.max));
    };
    if (auto r = halos.open(spill_folder / "halos.bin",
                            std::clamp<std::size_t>(std::size_t(ranges.table_bytes / sizeof(TrianglePositions) /
                                                                std::max<std::size_t>(1, partition.cells)),
                                                    64, kRunTriangles));
        !r)
      return r.error();
    // A ray leaves the surface `bias` of the diagonal off it (AoCaster) and goes `reach`
    // further; a float's rounding more.
    const float grow = reach + (std::abs(options.bent_normals.bias) + 1e-6f) * scan.bounds.diagonal();
    std::vector<std::uint32_t> stack;
    MovedCells cell_of{moves};
    for (std::uint64_t done = 0; done < total_triangles;) {
      if (auto r = read_chunk(done); !r) return r.error();
      for (std::size_t i = 0; i < chunk.size(); ++i) {
        const std::uint32_t own = cell_of(std::uint32_t(done + i), partition.cell_of_grid[chunk[i].grid]);
        Aabb reached;
        for (const vec3& p : chunk_positions[i]) reached.expand(p);
        reached.min -= vec3(grow), reached.max += vec3(grow);
        stack.assign(1, 0u);
        while (!stack.empty()) {
          const std::uint32_t n = stack.back();
          stack.pop_back();
          if (!overlaps(node_boxes[n], reached)) continue;
          const KdNode& node = partition.nodes[n];
          if (node.cell == kNoCell)
            stack.insert(stack.end(), {node.children[1], node.children[0]});
          else if (node.cell != own)
            if (auto r = halos.push(node.cell, chunk_positions[i]); !r) return r.error();
        }
      }
      done += chunk.size();
      if ((done & 0xfffff) < kRunTriangles) reporter.report("halos", float(done) / float(total_triangles));
    }
    if (auto r = halos.flush(); !r) return r.error();
    note_spill(vertices.size() + triangles_file.size() + positions_file.size() + cell_triangles_spill.bytes() +
               uses.bytes() + halos.bytes());
  }
  triangles_file.close();
  positions_file.close();

  // Per vertex range: which cells use each vertex (a cut vertex is used by two or
  // more), its normal over the whole input (summed in triangle order), and its record
  // into the buckets of the cells that use it, in id order.
  spill::Buckets<CellVertex> cell_vertices;
  if (auto r = cell_vertices.open(spill_folder / "cell-vertices.bin",
                                  std::clamp<std::size_t>(std::size_t(ranges.table_bytes / sizeof(CellVertex) /
                                                                      std::max<std::size_t>(1, partition.cells)),
                                                          64, kRunTriangles));
      !r)
    return r.error();
  CutPositions cut_positions;
  {
    std::vector<VertexRecord> table;
    std::vector<std::uint32_t> first;
    std::vector<vec3> normals;
    std::vector<IdPair> more;  // (vertex in range, another cell)
    for (std::size_t r = 0; r < ranges.vertex_ranges(all_vertices); ++r) {
      if (uses.size(r) == 0) continue;
      const std::uint64_t base = std::uint64_t(r) << ranges.shift;
      const std::size_t n = ranges.range_count(all_vertices, r);
      if (auto read = read_vertices(vertices, base, n, table); !read) return read.error();
      first.assign(n, kNoCell);
      normals.assign(n, vec3(0.0f));
      more.clear();
      MovedCells cell_of{moves};
      auto each = uses.for_each(r, [&](const Use& u) {
        const auto i = std::uint32_t(u.vertex - base);
        const std::uint32_t c = cell_of(u.triangle, u.cell);
        normals[i] += u.face;
        if (first[i] == kNoCell)
          first[i] = c;
        else if (first[i] != c)
          more.push_back({i, c});
      });
      if (!each) return each.error();
      std::sort(more.begin(), more.end(),
                [](IdPair a, IdPair b) { return std::tie(a.id, a.other) < std::tie(b.id, b.other); });
      more.erase(
          std::unique(more.begin(), more.end(), [](IdPair a, IdPair b) { return a.id == b.id && a.other == b.other; }),
          more.end());
      auto next = more.begin();
      for (std::uint32_t i = 0; i < n; ++i) {
        if (first[i] == kNoCell) continue;
        ++report.input_vertices;
        const bool cut = next != more.end() && next->id == i;
        CellVertex cv{std::uint32_t(base + i), cut ? 1u : 0u, table[i].position, table[i].uv,
                      table[i].color,          vec3(0.0f)};
        if (cut) {
          const float length = glm::length(normals[i]);
          cv.normal = length > 0.0f ? normals[i] / length : vec3(0.0f, 0.0f, 1.0f);
          ++report.cut_vertices;
          cut_positions.ids.push_back(cv.id);
          cut_positions.positions.push_back(cv.position);
        }
        if (auto p = cell_vertices.push(first[i], cv); !p) return p.error();
        for (; next != more.end() && next->id == i; ++next)
          if (auto p = cell_vertices.push(next->other, cv); !p) return p.error();
      }
    }
    if (auto f = cell_vertices.flush(); !f) return f.error();
  }
  note_spill(vertices.size() + cell_triangles_spill.bytes() + uses.bytes() + cell_vertices.bytes());
  uses.close();
  vertices.close();
  report.partition_seconds = seconds_since(stage);

  // A cell's triangles (welded ids) and vertices (ascending ids), by partition cell.
  std::vector<std::uint32_t> triangles;
  std::vector<CellVertex> cell;
  auto read_cell = [&](std::uint32_t c) -> Result<void> {
    triangles.clear();
    triangles.reserve(3 * sizes[c]);
    if (auto r = cell_triangles_spill.for_each(
            c, [&](const std::array<std::uint32_t, 3>& t) { triangles.insert(triangles.end(), t.begin(), t.end()); });
        !r)
      return r;
    return cell_vertices.read(c, cell);
  };
  auto local = [&](std::uint32_t g) {
    return std::uint32_t(
        std::lower_bound(cell.begin(), cell.end(), g, [](const CellVertex& v, std::uint32_t id) { return v.id < id; }) -
        cell.begin());
  };

  // 5. The seams' schedule, from every cut vertex's corners in every cell.
  // Non-empty cells are numbered 0, 1, ... in the files.
  std::vector<std::uint32_t> cell_id(partition.cells, kNoCell);
  std::uint32_t cell_count = 0;
  for (std::uint32_t c = 0; c < partition.cells; ++c)
    if (sizes[c] > 0) cell_id[c] = cell_count++;
  SeamChains seams;
  if (options.seams_simplify) {
    std::vector<Wedge> wedges;
    for (std::uint32_t c = 0; c < partition.cells; ++c) {
      if (sizes[c] == 0) continue;
      if (auto r = read_cell(c); !r) return r.error();
      for (std::size_t t = 0; t < triangles.size(); t += 3)
        for (int k = 0; k < 3; ++k)
          if (cell[local(triangles[t + std::size_t(k)])].cut)
            wedges.push_back({triangles[t + std::size_t(k)], triangles[t + std::size_t(k + 1) % 3],
                              triangles[t + std::size_t(k + 2) % 3], cell_id[c]});
    }
    seams = seam_chains(wedges, cut_positions);
  }
  report.seam_collapses = seam_schedule(seams, {}, options.build.lod_count - 1).size();
  std::string seams_digest;
  {
    ByteWriter w;
    w.put(kSeamsMagic);
    w.put(std::uint64_t(seams.chains.size()));
    w.put(std::uint64_t(seams.vertices.size()));
    w.put_all(std::span<const SeamChain>(seams.chains));
    w.put_all(std::span<const SeamVertex>(seams.vertices));
    seams_digest = hex(XXH64(w.bytes.data(), w.bytes.size(), 0));
    if (auto written = write_checked(work / "seams.bin", w); !written) return written.error();
  }
  std::filesystem::remove(work / "exceptions.json", ec);  // a previous plan's

  // 6. One file per non-empty cell: its vertices (sorted by global id), triangles in
  // local ids, the vertices' global ids, its cut vertices with their normals, its
  // halo's triangles (positions). Cells are numbered 0, 1, ...
  json cells = json::array();
  std::vector<TrianglePositions> halo_triangles;
  for (std::uint32_t c = 0; c < partition.cells; ++c) {
    if (sizes[c] == 0) continue;
    const auto id = std::uint32_t(cells.size());
    if (auto r = read_cell(c); !r) return r.error();
    ByteWriter w;
    w.put(kCellMeshMagic);
    w.put(id);
    w.put(std::uint32_t(cell.size()));
    w.put(std::uint32_t(sizes[c]));
    w.put(std::uint32_t((scan.has_uvs ? 1 : 0) | (scan.has_colors ? 2 : 0)));
    for (const CellVertex& v : cell) w.put(v.position);
    if (scan.has_uvs)
      for (const CellVertex& v : cell) w.put(v.uv);
    if (scan.has_colors)
      for (const CellVertex& v : cell) w.put(v.color);
    for (std::uint32_t& v : triangles) v = local(v);
    w.put_all(std::span<const std::uint32_t>(triangles));
    for (const CellVertex& v : cell) w.put(v.id);
    std::vector<std::uint32_t> locked;
    for (std::uint32_t l = 0; l < cell.size(); ++l)
      if (cell[l].cut) locked.push_back(l);
    w.put(std::uint32_t(locked.size()));
    w.put_all(std::span<const std::uint32_t>(locked));
    for (std::uint32_t l : locked) w.put(cell[l].normal);
    if (auto r = halos.read(c, halo_triangles); !r) return r.error();
    w.put(std::uint32_t(halo_triangles.size()));
    w.put_all(std::span<const TrianglePositions>(halo_triangles));
    report.halo_triangles += halo_triangles.size();
    report.largest_halo = std::max(report.largest_halo, halo_triangles.size());
    const std::uint64_t digest = XXH64(w.bytes.data(), w.bytes.size(), 0);
    report.cell_file_bytes += w.bytes.size() + 8;
    if (auto written = write_checked(cell_file(work, id, ".mesh"), w); !written) return written.error();
    cells.push_back({{"triangles", sizes[c]},
                     {"vertices", cell.size()},
                     {"locked", locked.size()},
                     {"halo", halo_triangles.size()},
                     {"hash", hex(digest)}});
    report.largest_cell = std::max(report.largest_cell, sizes[c]);
    reporter.report("writing cells", float(c + 1) / float(partition.cells));
  }
  report.cells = cells.size();
  report.total_seconds = seconds_since(start);
  report.peak_memory_bytes = peak_resident_bytes();
  reporter.info(name + ": " + std::to_string(report.input_triangles) + " triangles in " + std::to_string(report.cells) +
                " cells of at most " + std::to_string(cell_triangles) + " (largest " +
                std::to_string(report.largest_cell) + "), " + std::to_string(report.cut_vertices) + " cut vertices" +
                (halo ? ", halos of " + std::to_string(report.halo_triangles) + " triangles in all (largest " +
                            std::to_string(report.largest_halo) + ")"
                      : std::string()));

  // What the cells bake from, decided here for all of them.
  json textures_json = nullptr;
  if (options.textures) {
    pb_texture::MaterialSource material = options.material;
    if (material == pb_texture::MaterialSource::kAuto)
      material = !scan.has_colors ? pb_texture::MaterialSource::kMarble : pb_texture::MaterialSource::kVertexColors;
    const pb_texture::ChartOptions& c = options.charts;
    textures_json = {{"material", int(material)},
                     {"texel_budget", c.texture.texel_budget},
                     {"max_size", c.texture.max_size},
                     {"several_charts", c.several_charts_per_cluster},
                     {"stretch_passes", c.stretch_passes},
                     {"hierarchical", c.hierarchical},
                     {"max_stretch", c.max_stretch},
                     {"max_split_rounds", c.max_split_rounds},
                     {"seed", c.seed}};
  }
  json ambient_json = nullptr;
  if (bent || ao_texture) {
    const shlight::AoBakeOptions& a = options.bent_normals;
    ambient_json = {{"bent_normal_rays", a.rays_per_vertex},
                    {"ao_texture_rays", options.ao_texture_rays},
                    {"seed", a.seed},
                    {"max_distance", a.max_distance},
                    {"bias", a.bias},
                    {"halo", halo}};
  }

  // 5. The job list, last: a work folder with a plan.json has all its cells.
  const Aabb& b = scan.bounds;
  json plan = {{"format", "ictinus-pack plan"},
               {"version", kPlanVersion},
               {"input", std::filesystem::absolute(input, ec).string()},
               {"layout",
                {{"bounds", {b.min.x, b.min.y, b.min.z, b.max.x, b.max.y, b.max.z}},
                 {"lod_count", options.build.lod_count},
                 {"has_uvs", scan.has_uvs || options.textures},
                 {"up", int(options.frame.up)},
                 {"meters_per_unit", options.frame.meters_per_unit}}},
               {"build",
                {{"cluster_triangles", options.build.cluster_triangles},
                 {"max_cluster_radius", options.build.max_cluster_radius}}},
               {"textures", textures_json},
               {"ambient", ambient_json},
               {"write",
                {{"zstd_level", options.write.zstd_level},
                 {"meshopt_codecs", options.write.meshopt_codecs},
                 {"quantize", options.write.quantize},
                 {"texel_prediction", options.write.texel_prediction}}},
               {"max_memory_bytes", options.max_memory_bytes},
               {"report", report_json(report)},
               {"seams", seams_digest},
               {"cells", std::move(cells)}};
  plan["id"] = plan_digest(plan);
  if (auto written = write_file(work / "plan.json", plan.dump(1) + "\n"); !written) return written.error();
  return report;
}

Result<Plan> read_plan(const std::filesystem::path& work) {
  auto file = read_plan_file(work);
  if (!file) return file.error();
  return std::move(file->plan);
}

namespace {

// A cell's input, read back from its file.
struct CellMesh {
  Mesh mesh;
  std::vector<std::uint32_t> globals;     // per vertex, its id in the plan
  std::vector<std::uint32_t> locked;      // local ids of cut vertices
  std::vector<vec3> locked_normals;       // beside `locked`: the whole input's normal
  std::vector<std::array<vec3, 3>> halo;  // other cells' triangles within the rays' reach
};

Result<CellMesh> read_cell_mesh(const std::filesystem::path& path, std::uint32_t cell, std::uint64_t digest) {
  auto bytes = read_checked(path, kCellMeshMagic);
  if (!bytes) return bytes.error();
  if (XXH64(bytes->data(), bytes->size(), 0) != digest)
    return make_error(path.string(), "belongs to another plan: plan again");
  ByteReader r{*bytes};
  std::uint64_t magic = 0;
  std::uint32_t id = 0, vertices = 0, triangles = 0, flags = 0, locked = 0;
  CellMesh c;
  Mesh& m = c.mesh;
  const bool ok = r.get(magic) && r.get(id) && r.get(vertices) && r.get(triangles) && r.get(flags) && id == cell &&
                  r.get_all(m.positions, vertices) && (!(flags & 1) || r.get_all(m.uvs, vertices)) &&
                  (!(flags & 2) || r.get_all(m.colors, vertices)) && r.get_all(m.indices, 3 * std::size_t(triangles)) &&
                  r.get_all(c.globals, vertices) && r.get(locked) && r.get_all(c.locked, locked) &&
                  r.get_all(c.locked_normals, locked);
  if (!ok) return make_error(path.string(), "damaged: plan again");
  std::uint32_t halo = 0;
  if (!r.get(halo) || !r.get_all(c.halo, halo) || !r.done()) return make_error(path.string(), "damaged: plan again");
  for (std::uint32_t v : m.indices)
    if (v >= vertices) return make_error(path.string(), "damaged (an index out of range): plan again");
  for (std::uint32_t v : c.locked)
    if (v >= vertices) return make_error(path.string(), "damaged (a locked vertex out of range): plan again");
  return c;
}

// A textured cell's charts (WORK/cell-NNNNN.charts), kept for when settling the
// seams builds the cell again: they depend on the cell's mesh and clustering only,
// not on the seams' schedule, and are half of a textured cell's time. Tagged with
// the plan and the clustering they were made for.
void put_vector(ByteWriter& w, std::span<const std::uint32_t> v) {
  w.put(std::uint64_t(v.size()));
  w.put_all(v);
}
template <class T>
bool get_vector(ByteReader& r, std::vector<T>& v) {
  std::uint64_t n = 0;
  return r.get(n) && r.get_all(v, std::size_t(n));
}

Result<void> write_charts(const std::filesystem::path& path, std::uint64_t plan, std::uint64_t clustering,
                          const pb_texture::ChartSet& set) {
  ByteWriter w;
  w.put(kChartsMagic);
  w.put(plan), w.put(clustering);
  w.put(std::uint64_t(set.charts.size()));
  for (const pb_texture::Chart& c : set.charts) {
    put_vector(w, c.triangles), put_vector(w, c.vertices), put_vector(w, c.boundary), put_vector(w, c.corners);
    w.put_all(std::span<const vec2>(c.uvs));
    w.put(c.area), w.put(c.stretch_initial), w.put(c.stretch), w.put(c.stretch_unsplit);
    w.put(std::int32_t(c.interior_vertices)), w.put(std::int32_t(c.levels)), w.put(std::uint8_t(c.split));
  }
  put_vector(w, set.triangle_chart), put_vector(w, set.chart_cluster);
  w.put(std::uint64_t(set.texture_sizes.size()));
  w.put_all(std::span<const int>(set.texture_sizes));
  w.put(std::int32_t(set.texture.lod_count)), w.put(std::uint8_t(set.texture.occlusion));
  w.put(set.texture.texel_budget), w.put(std::int32_t(set.texture.max_size));
  w.put(set.input_clusters), w.put(std::int32_t(set.split_rounds));
  return write_checked(path, w);
}

// The charts kept for `plan` and `clustering`, or none (not there, or for another).
std::optional<pb_texture::ChartSet> read_charts(const std::filesystem::path& path, std::uint64_t plan,
                                                std::uint64_t clustering) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return std::nullopt;
  auto bytes = read_checked(path, kChartsMagic);
  if (!bytes) return std::nullopt;
  ByteReader r{*bytes};
  std::uint64_t magic = 0, their_plan = 0, their_clustering = 0, charts = 0, sizes = 0;
  pb_texture::ChartSet set;
  if (!r.get(magic) || !r.get(their_plan) || !r.get(their_clustering) || their_plan != plan ||
      their_clustering != clustering || !r.get(charts))
    return std::nullopt;
  if (charts > bytes->size()) return std::nullopt;  // a chart takes more than a byte
  set.charts.resize(std::size_t(charts));
  for (pb_texture::Chart& c : set.charts) {
    std::int32_t interior = 0, levels = 0;
    std::uint8_t split = 0;
    if (!get_vector(r, c.triangles) || !get_vector(r, c.vertices) || !get_vector(r, c.boundary) ||
        !get_vector(r, c.corners) || !r.get_all(c.uvs, c.vertices.size()) || !r.get(c.area) ||
        !r.get(c.stretch_initial) || !r.get(c.stretch) || !r.get(c.stretch_unsplit) || !r.get(interior) ||
        !r.get(levels) || !r.get(split))
      return std::nullopt;
    c.interior_vertices = interior, c.levels = levels, c.split = split != 0;
  }
  std::int32_t lods = 0, max_size = 0, rounds = 0;
  std::uint8_t occlusion = 0;
  if (!get_vector(r, set.triangle_chart) || !get_vector(r, set.chart_cluster) || !r.get(sizes) ||
      !r.get_all(set.texture_sizes, std::size_t(sizes)) || !r.get(lods) || !r.get(occlusion) ||
      !r.get(set.texture.texel_budget) || !r.get(max_size) || !r.get(set.input_clusters) || !r.get(rounds) || !r.done())
    return std::nullopt;
  set.texture.lod_count = lods, set.texture.occlusion = occlusion != 0, set.texture.max_size = max_size;
  set.split_rounds = rounds;
  return set;
}

// The clusters' coarsest LODs as built (the CBH is built from these, exactly as
// the in-core pack builds it from its own).
void put_coarsest(ByteWriter& w, const pb_geometry::Cluster& cluster) {
  const pb_geometry::ClusterLod& l = cluster.lods.back();
  w.put(cluster.bounds);
  w.put(std::uint32_t(l.fine.size()));
  w.put_all(std::span<const pb_geometry::PbVertex>(l.fine));
  w.put_all(std::span<const pb_geometry::PbVertex>(l.coarse));
  w.put_all(std::span<const std::uint32_t>(l.parent));
  w.put(std::uint32_t(l.ambient.size()));
  w.put_all(std::span<const vec4>(l.ambient));
  w.put_all(std::span<const vec4>(l.ambient_coarse));
  w.put(std::uint32_t(l.indices.size()));
  w.put_all(std::span<const std::uint32_t>(l.indices));
  w.put(l.acmr);
  w.put(l.atvr);
}

bool get_coarsest(ByteReader& r, pb_geometry::Cluster& cluster, int lod_count) {
  cluster.lods.resize(std::size_t(lod_count));
  pb_geometry::ClusterLod& l = cluster.lods.back();
  std::uint32_t vertices = 0, ambient = 0, indices = 0;
  return r.get(cluster.bounds) && r.get(vertices) && r.get_all(l.fine, vertices) && r.get_all(l.coarse, vertices) &&
         r.get_all(l.parent, vertices) && r.get(ambient) && r.get_all(l.ambient, ambient) &&
         r.get_all(l.ambient_coarse, ambient) && r.get(indices) && r.get_all(l.indices, indices) && r.get(l.acmr) &&
         r.get(l.atvr);
}

json report_json(const CellReport& r) {
  return {{"cell", r.cell},
          {"triangles", r.triangles},
          {"vertices", r.vertices},
          {"locked_vertices", r.locked_vertices},
          {"seam_collapses", r.seam_collapses},
          {"halo_triangles", r.halo_triangles},
          {"repaired", repaired_json(r.repaired)},
          {"clusters", r.clusters},
          {"lod_triangles", r.lod_triangles},
          {"package_bytes", r.package_bytes},
          {"seconds", r.seconds},
          {"ao_seconds", r.ao_seconds},
          {"peak_memory_bytes", r.peak_memory_bytes},
          {"refused", r.refused},
          {"pinned", r.pinned}};
}

// A cell's report file: the report, what it was built from, and how it stands to
// the seam exceptions.
json cell_json(const CellReport& r, const std::string& plan_id, const std::string& exceptions) {
  json j = report_json(r);
  j["format"] = "ictinus-pack cell";
  j["version"] = kPlanVersion;
  j["plan"] = plan_id;
  j["exceptions"] = exceptions;
  return j;
}

// The cell's report if its result is complete and of this plan; else why not, and
// `stale` set when that is only seam vertices fixed since it was built.
Result<CellReport> finished_cell(const std::filesystem::path& work, const PlanFile& plan, std::uint32_t cell,
                                 bool* stale = nullptr) {
  const std::filesystem::path path = cell_file(work, cell, ".json");
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    return make_error(work.string(), "cell " + std::to_string(cell) + " is not built");
  auto document = read_json(path);
  if (!document) return document.error();
  const json& j = *document;
  CellReport r;
  try {
    if (j.at("format") != "ictinus-pack cell" || j.at("version") != kPlanVersion || j.at("plan") != plan.plan.id ||
        j.at("cell") != cell)
      return make_error(path.string(), "belongs to another plan");
    // Seam vertices fixed since it was built (settle_round): built again.
    if (j.at("exceptions") != ids_digest(cell_exceptions(plan, cell))) {
      if (stale) *stale = true;
      return make_error(path.string(), "was built before some of its seam vertices were fixed");
    }
    r.refused = j.at("refused").get<std::vector<std::uint32_t>>();
    r.pinned = j.at("pinned").get<std::vector<std::uint32_t>>();
    r.cell = cell;
    r.triangles = j.at("triangles");
    r.vertices = j.at("vertices");
    r.locked_vertices = j.at("locked_vertices");
    r.seam_collapses = j.at("seam_collapses");
    r.halo_triangles = j.at("halo_triangles");
    r.ao_seconds = j.at("ao_seconds");
    const json& repaired = j.at("repaired");
    r.repaired.duplicate_triangles = repaired.at("duplicate_triangles");
    r.repaired.split_vertices = repaired.at("split_vertices");
    r.repaired.detached_triangles = repaired.at("detached_triangles");
    r.clusters = j.at("clusters");
    r.lod_triangles = j.at("lod_triangles").get<std::vector<std::size_t>>();
    r.package_bytes = j.at("package_bytes");
    r.seconds = j.at("seconds");
    r.peak_memory_bytes = j.at("peak_memory_bytes");
  } catch (const json::exception& e) {
    return make_error(path.string(), std::string("damaged: ") + e.what());
  }
  const std::filesystem::path package = cell_file(work, cell, ".ipb");
  const std::uintmax_t bytes = std::filesystem::file_size(package, ec);
  if (ec || bytes != r.package_bytes)
    return make_error(package.string(), ec ? "is missing" : "is not the size its report says (damaged)");
  if (!std::filesystem::exists(cell_file(work, cell, ".coarse"), ec))
    return make_error(cell_file(work, cell, ".coarse").string(), "is missing");
  return r;
}

// An AO caster over the cell's triangles and its halo's (positions only: a ray
// needs no more of them).
Result<shlight::AoCaster> cell_caster(const CellMesh& cell, const shlight::AoBakeOptions& options) {
  Mesh scene;
  scene.positions.reserve(cell.mesh.vertex_count() + 3 * cell.halo.size());
  scene.positions = cell.mesh.positions;
  scene.indices.reserve(cell.mesh.indices.size() + 3 * cell.halo.size());
  scene.indices = cell.mesh.indices;
  for (const std::array<vec3, 3>& triangle : cell.halo)
    for (const vec3& p : triangle) {
      scene.indices.push_back(std::uint32_t(scene.positions.size()));
      scene.positions.push_back(p);
    }
  return shlight::AoCaster::create(scene, options);
}

std::string rebuild_hint(const std::filesystem::path& work, std::uint32_t cell) {
  return " (run: ictinus-pack cell " + work.string() + " " + std::to_string(cell) + ")";
}

Result<CellReport> build_cell(const std::filesystem::path& work, const PlanFile& plan, std::uint32_t cell, int threads,
                              const Reporter& reporter) {
  const Clock::time_point start = Clock::now();
  const std::string name = work.string() + ": cell " + std::to_string(cell);
  if (cell >= plan.plan.cells)
    return make_error(name, "the plan has " + std::to_string(plan.plan.cells) + " cells, 0 to " +
                                std::to_string(plan.plan.cells - 1));
  if (auto done = finished_cell(work, plan, cell)) {
    reporter.info(name + ": already built");
    return done;
  }
  auto read = read_cell_mesh(cell_file(work, cell, ".mesh"), cell, plan.cell_hashes[cell]);
  if (!read) return read.error();
  CellMesh& input = *read;
  CellReport report;
  report.cell = cell;
  report.triangles = input.mesh.triangle_count();
  report.vertices = input.mesh.vertex_count();

  // Repaired to the manifold the build needs (a vertex whose triangles in this cell
  // form several fans, a cut vertex among them, gets one copy per fan; duplicate
  // triangles go). Copies share the position, so they stay welded in the package,
  // and a copy of a cut vertex is locked like it.
  std::vector<std::uint32_t> copied_from;
  report.repaired = repair_manifold(input.mesh, &copied_from);
  std::vector<std::uint8_t> is_locked(input.mesh.vertex_count(), 0);
  for (std::uint32_t v : input.locked) is_locked[v] = 1;
  const std::size_t original = input.mesh.vertex_count() - copied_from.size();
  for (std::size_t k = 0; k < copied_from.size(); ++k) is_locked[original + k] = is_locked[copied_from[k]];
  std::vector<std::uint32_t> locked;
  for (std::uint32_t v = 0; v < is_locked.size(); ++v)
    if (is_locked[v]) locked.push_back(v);
  report.locked_vertices = locked.size();
  // A vertex the repair copied keeps its lock: the schedule is for vertices whose
  // triangles form one fan (the plan checks, over all cells), so this is only a
  // duplicate triangle's doing.
  std::vector<std::uint8_t> copied(input.mesh.vertex_count(), 0);
  for (std::uint32_t v : copied_from) copied[v] = 1;
  std::vector<std::uint32_t> global = input.globals;  // per vertex its id in the plan; a copy's, its original's
  for (std::uint32_t from : copied_from) global.push_back(global[from]);
  // This cell's part of the seams' schedule, in its own vertex ids: a locked vertex's,
  // found among the cell's vertices (in plan-id order, as the plan writes them).
  auto local_of = [&](std::uint32_t g) {
    const auto it = std::lower_bound(input.globals.begin(), input.globals.end(), g);
    const auto l = std::uint32_t(it - input.globals.begin());
    return it != input.globals.end() && *it == g && is_locked[l] ? l : kNoCell;
  };
  std::vector<pb_geometry::ScheduledCollapse> collapses;
  for (const SeamCollapse& c : plan.schedule) {
    if (c.cells[0] != cell && c.cells[1] != cell) continue;
    const std::uint32_t vertex = local_of(c.vertex), into = local_of(c.into);
    if (vertex == kNoCell || into == kNoCell)
      return make_error(name, "a seam vertex not in the cell (damaged): plan again");
    if (copied[vertex] || copied[into])
      report.refused.push_back(c.vertex);
    else
      collapses.push_back({vertex, into, int(c.step)});
  }

  pb_geometry::BuildOptions options = plan.build;
  options.threads = threads;
  options.locked_vertices = locked;
  options.scheduled_collapses = collapses;
  Reporter quiet;
  quiet.log = reporter.log;
  report.halo_triangles = input.halo.size();
  // Bent normals, as pack_mesh bakes them in core: area-weighted vertex normals (a
  // cut vertex's over the whole input, so both of its cells cast alike), the rays
  // seeded by the plan's vertex ids (a cut vertex gets the same rays in both cells),
  // cast against the cell and its halo, which hold every triangle within their reach.
  std::vector<vec4> ambient;
  if (plan.ambient.rays_per_vertex > 0) {
    const Clock::time_point ao_start = Clock::now();
    compute_vertex_normals(input.mesh);
    std::vector<vec3> normals = std::move(input.mesh.normals);
    input.mesh.normals.clear();  // the build computes every LOD's own
    for (std::size_t i = 0; i < input.locked.size(); ++i) normals[input.locked[i]] = input.locked_normals[i];
    for (std::size_t k = 0; k < copied_from.size(); ++k)
      if (is_locked[original + k]) normals[original + k] = normals[copied_from[k]];
    shlight::AoBakeOptions ao = plan.ambient;
    ao.threads = threads;
    auto caster = cell_caster(input, ao);
    if (!caster) return make_error(name, caster.error().message);
    std::vector<vec3> bent;
    auto occlusion = caster->occlusion(input.mesh.positions, normals, &bent, 0, quiet, global);
    if (!occlusion) return make_error(name, occlusion.error().message);
    ambient.resize(bent.size());
    for (std::size_t v = 0; v < ambient.size(); ++v) ambient[v] = vec4(bent[v], (*occlusion)[v]);
    options.vertex_ambient = ambient;
    report.ao_seconds += seconds_since(ao_start);
  }
  auto charts = std::make_shared<pb_texture::ChartSet>();
  const std::uint64_t plan_tag = XXH64(plan.plan.id.data(), plan.plan.id.size(), 0);
  std::uint64_t clustering = 0;
  bool charts_kept = false;
  if (plan.textures) {
    pb_texture::ChartOptions chart_options = plan.charts;
    chart_options.threads = threads;
    chart_options.texture.lod_count = plan.layout.lod_count;
    chart_options.texture.occlusion = plan.ao_texture_rays > 0;
    // Corners, which never collapse, kept off the seams' inner vertices where the
    // charts allow, so that they collapse as scheduled.
    for (std::uint32_t v = 0; v < is_locked.size(); ++v)
      if (is_locked[v] && plan.chain_of(global[v])) chart_options.avoid_corners.push_back(v);
    // The cell's share of the whole scan's texels, by triangles.
    chart_options.texture.texel_budget =
        std::max<std::int64_t>(1024, std::llround(double(plan.charts.texture.texel_budget) * double(report.triangles) /
                                                  double(std::max<std::size_t>(plan.plan.report.input_triangles, 1))));
    // The charts of an earlier build of this cell, if it had the same clustering.
    auto build_charts = pb_texture::chart_uv_provider(charts, chart_options, quiet);
    options.chart_uvs = [&, build_charts](const Mesh& mesh, std::span<const std::uint32_t> triangle_cluster,
                                          std::uint32_t cluster_count) -> Result<pb_geometry::ChartUvs> {
      clustering = XXH64(triangle_cluster.data(), triangle_cluster.size_bytes(), cluster_count);
      if (auto kept = read_charts(cell_file(work, cell, ".charts"), plan_tag, clustering)) {
        *charts = std::move(*kept);
        charts_kept = true;
        return pb_texture::to_chart_uvs(mesh, *charts);
      }
      return build_charts(mesh, triangle_cluster, cluster_count);
    };
  }
  pb_geometry::BuildReport build;
  auto pm = pb_geometry::build_progressive_mesh(input.mesh, options, quiet, &build);
  if (!pm) return make_error(name, pm.error().message);
  pb_texture::TextureSet baked;
  if (plan.textures) {
    // The cut vertices on a corner of its charts, but for the tips of one triangle:
    // none collapses along its seam here, whatever the schedule says.
    std::vector<std::uint8_t> faces(input.mesh.vertex_count(), 0);
    for (std::uint32_t v : input.mesh.indices) faces[v] = std::uint8_t(std::min(faces[v] + 1, 2));
    for (const pb_texture::Chart& chart : charts->charts)
      for (std::uint32_t v : chart.corners)
        if (is_locked[v] && faces[v] > 1) report.pinned.push_back(global[v]);
    std::sort(report.pinned.begin(), report.pinned.end());
    report.pinned.erase(std::unique(report.pinned.begin(), report.pinned.end()), report.pinned.end());
    if (!charts_kept)
      if (auto kept = write_charts(cell_file(work, cell, ".charts"), plan_tag, clustering, *charts); !kept)
        return kept.error();
    pb_texture::BakeOptions bake;
    bake.lod_count = plan.layout.lod_count;
    bake.threads = threads;
    bake.material = plan.material;
    bake.marble_bounds = plan.layout.bounds;  // the veins run on across cells
    std::optional<shlight::AoCaster> caster;  // outlives the bake that calls it
    double ao_seconds = 0.0;
    if (plan.ao_texture_rays > 0) {
      const Clock::time_point ao_start = Clock::now();
      shlight::AoBakeOptions ao = plan.ambient;
      ao.rays_per_vertex = plan.ao_texture_rays;
      ao.threads = threads;
      auto created = cell_caster(input, ao);
      if (!created) return make_error(name, created.error().message);
      caster.emplace(std::move(*created));
      ao_seconds += seconds_since(ao_start);
      bake.ambient_occlusion = [&caster, &ao_seconds](std::span<const vec3> points, std::span<const vec3> normals,
                                                      std::uint32_t first) {
        const Clock::time_point cast_start = Clock::now();
        auto cast = caster->occlusion(points, normals, nullptr, first);
        ao_seconds += seconds_since(cast_start);
        return cast;
      };
    }
    auto set = pb_texture::bake_textures(input.mesh, *charts, bake, quiet);
    report.ao_seconds += ao_seconds;
    if (!set) return make_error(name, set.error().message);
    baked = std::move(*set);
    charts.reset();
  }
  for (std::uint32_t v : build.refused_collapses) report.refused.push_back(global[v]);
  std::sort(report.refused.begin(), report.refused.end());
  report.seam_collapses = collapses.size() - build.refused_collapses.size();
  // One normal for a cut vertex on both sides of the cut, at every LOD: the whole
  // input's. Survivors keep their positions, so the cut vertices are found by them.
  auto key = [](const vec3& p) {
    return std::array<std::uint32_t, 3>{std::bit_cast<std::uint32_t>(p.x), std::bit_cast<std::uint32_t>(p.y),
                                        std::bit_cast<std::uint32_t>(p.z)};
  };
  struct KeyHash {
    std::size_t operator()(const std::array<std::uint32_t, 3>& k) const { return XXH64(k.data(), sizeof k, 0); }
  };
  std::unordered_map<std::array<std::uint32_t, 3>, vec3, KeyHash> cut_normals;
  for (std::size_t i = 0; i < input.locked.size(); ++i)
    cut_normals.emplace(key(input.mesh.positions[input.locked[i]]), input.locked_normals[i]);
  input.mesh = Mesh{};
  for (pb_geometry::Cluster& cluster : pm->clusters)
    for (pb_geometry::ClusterLod& lod : cluster.lods)
      for (auto* buffer : {&lod.fine, &lod.coarse})
        for (pb_geometry::PbVertex& vertex : *buffer)
          if (auto it = cut_normals.find(key(vertex.position)); it != cut_normals.end()) vertex.normal = it->second;

  // The partial package (with a CBH of its own, so it opens as any package), then
  // the coarsest LODs, then the report: written last, it says the cell is done.
  const std::filesystem::path package_path = cell_file(work, cell, ".ipb");
  auto writer = MeshPackageWriter::create(package_path, plan.layout, plan.write);
  if (!writer) return writer.error();
  report.lod_triangles.assign(std::size_t(plan.layout.lod_count), 0);
  ByteWriter coarse_file;
  coarse_file.put(kCoarseMagic);
  coarse_file.put(std::uint32_t(pm->clusters.size()));
  for (std::size_t k = 0; k < pm->clusters.size(); ++k) {
    pb_geometry::Cluster& cluster = pm->clusters[k];
    if (auto added = writer->add_cluster(cluster, plan.textures ? &baked.clusters[k] : nullptr); !added)
      return added.error();
    for (std::size_t l = 0; l < cluster.lods.size(); ++l) report.lod_triangles[l] += cluster.lods[l].indices.size() / 3;
    put_coarsest(coarse_file, cluster);
    for (std::size_t l = 0; l + 1 < cluster.lods.size(); ++l) cluster.lods[l] = pb_geometry::ClusterLod{};
  }
  report.clusters = pm->clusters.size();
  auto coarse = cbh::build_coarse_buffer(*pm);
  if (!coarse) return make_error(name, coarse.error().message);
  auto written = writer->finish(*coarse);
  if (!written) return written.error();
  report.package_bytes = written->file_bytes;
  if (auto saved = write_checked(cell_file(work, cell, ".coarse"), coarse_file); !saved) return saved.error();
  report.seconds = seconds_since(start);
  report.peak_memory_bytes = peak_resident_bytes();
  if (auto saved = write_file(cell_file(work, cell, ".json"),
                              cell_json(report, plan.plan.id, ids_digest(cell_exceptions(plan, cell))).dump(1) + "\n");
      !saved)
    return saved.error();
  reporter.info(name + ": " + std::to_string(report.triangles) + " triangles, " +
                std::to_string(report.locked_vertices) + " locked, " + std::to_string(report.clusters) + " clusters");
  return report;
}

// One settling round (settle_cells), `plan.exceptions` and `plan.schedule` kept up
// to date in memory. A seam where either cell refused a scheduled collapse gets its
// refused vertices, and the chart corners either cell pinned on it, fixed; it is
// scheduled again as chains that end there, and both its cells are built again. A
// round only fixes more vertices, so this ends.
Result<SettleReport> settle_round(const std::filesystem::path& work, PlanFile& plan, const Reporter& reporter) {
  SettleReport report;
  std::vector<std::vector<std::uint32_t>> refused(plan.plan.cells), pinned(plan.plan.cells);
  for (std::uint32_t c = 0; c < plan.plan.cells; ++c) {
    bool stale = false;
    auto done = finished_cell(work, plan, c, &stale);
    if (stale) {
      report.rebuild.push_back(c);
    } else if (!done) {
      return Error{done.error().message + rebuild_hint(work, c)};
    } else {
      refused[c] = std::move(done->refused);
      pinned[c] = std::move(done->pinned);
    }
  }
  report.exceptions = plan.exceptions.size();
  // A round stopped before its cells were built again (a driver killed, a rerun):
  // their refusals are only known once they are, so this round is theirs.
  if (!report.rebuild.empty()) return report;
  auto in = [](const std::vector<std::uint32_t>& sorted, std::uint32_t v) {
    return std::binary_search(sorted.begin(), sorted.end(), v);
  };
  std::vector<std::uint8_t> again(plan.seams.chains.size(), 0);
  for (const SeamCollapse& seam : plan.schedule) {
    const std::uint32_t a = seam.cells[0], b = seam.cells[1];
    if (in(refused[a], seam.vertex) || in(refused[b], seam.vertex))
      again[std::size_t(plan.chain_of(seam.vertex) - plan.seams.chains.data())] = 1;
  }
  std::vector<std::uint32_t> fixed;
  for (std::size_t k = 0; k < again.size(); ++k) {
    if (!again[k]) continue;
    const SeamChain& chain = plan.seams.chains[k];
    const std::uint32_t a = chain.cells[0], b = chain.cells[1];
    for (std::uint32_t i = 1; i + 1 < chain.count; ++i) {
      const std::uint32_t v = plan.seams.vertices[chain.first + i].vertex;
      if (!in(plan.exceptions, v) && (in(refused[a], v) || in(refused[b], v) || in(pinned[a], v) || in(pinned[b], v)))
        fixed.push_back(v);
    }
    report.rebuild.push_back(a), report.rebuild.push_back(b);
  }
  if (fixed.empty()) return SettleReport{.exceptions = plan.exceptions.size()};  // (a refusal is never fixed)
  plan.exceptions.insert(plan.exceptions.end(), fixed.begin(), fixed.end());
  std::sort(plan.exceptions.begin(), plan.exceptions.end());
  plan.schedule = seam_schedule(plan.seams, plan.exceptions, plan.layout.lod_count - 1);
  if (auto written = write_exceptions(work, plan); !written) return written.error();
  // The cells need nothing more: their exceptions digest no longer matches their
  // report, so build_cell builds them again (and finished_cell calls them stale).
  std::sort(report.rebuild.begin(), report.rebuild.end());
  report.rebuild.erase(std::unique(report.rebuild.begin(), report.rebuild.end()), report.rebuild.end());
  report.fixed = fixed.size();
  report.exceptions = plan.exceptions.size();
  reporter.info(work.string() + ": " + std::to_string(fixed.size()) +
                " seam vertices fixed where a cell refused their collapse, " + std::to_string(report.rebuild.size()) +
                " cells to build again");
  return report;
}

// Settles the seams: rounds of settle_round, the cells each lists built again by
// `rebuild`, until a round lists none. Returns the rounds taken.
using Rebuild = std::function<Result<void>(const std::vector<std::uint32_t>& cells)>;
Result<int> settle_seams(const std::filesystem::path& work, PlanFile& plan, const Rebuild& rebuild,
                         const Reporter& reporter) {
  for (int round = 0;; ++round) {
    auto settled = settle_round(work, plan, reporter);
    if (!settled) return settled.error();
    if (settled->rebuild.empty()) return round;
    if (auto rebuilt = rebuild(settled->rebuild); !rebuilt) return rebuilt.error();
  }
}

}  // namespace

Result<CellReport> build_cell(const std::filesystem::path& work, std::uint32_t cell, int threads,
                              const Reporter& reporter) {
  auto plan = read_plan_file(work);
  if (!plan) return plan.error();
  return build_cell(work, *plan, cell, threads, reporter);
}

Result<SettleReport> settle_cells(const std::filesystem::path& work, const Reporter& reporter) {
  auto plan = read_plan_file(work);
  if (!plan) return plan.error();
  return settle_round(work, *plan, reporter);
}

Result<OutOfCoreReport> merge_cells(const std::filesystem::path& work, const std::filesystem::path& output,
                                    const Reporter& reporter) {
  const Clock::time_point start = Clock::now();
  auto read = read_plan_file(work);
  if (!read) return read.error();
  PlanFile& plan = *read;
  OutOfCoreReport report;
  report.plan = plan.plan.report;
  const int lods = plan.layout.lod_count;
  report.lod_count = lods;
  report.quantized = plan.write.quantize;
  report.max_memory_bytes = plan.document.value("max_memory_bytes", std::uint64_t{0});
  // The seams first (the cells of the seams a settling schedules again are built again here,
  // one after another), then every cell is checked before anything is written.
  auto settled = settle_seams(
      work, plan,
      [&](const std::vector<std::uint32_t>& cells) -> Result<void> {
        for (std::uint32_t c : cells)
          if (auto built = build_cell(work, plan, c, 0, reporter); !built) return built.error();
        return {};
      },
      reporter);
  if (!settled) return settled.error();
  report.seam_rounds = *settled;
  report.seam_exceptions = plan.exceptions.size();
  for (std::uint32_t c = 0; c < plan.plan.cells; ++c) {
    auto done = finished_cell(work, plan, c);
    if (!done) return Error{done.error().message + rebuild_hint(work, c)};
    report.cells.push_back(std::move(*done));
  }
  auto writer = MeshPackageWriter::create(output, plan.layout, plan.write);
  if (!writer) return writer.error();
  pb_geometry::ProgressiveMesh coarsest;     // every cluster's coarsest LOD, for the CBH
  pb_texture::TextureSet coarsest_textures;  // with textures: each cluster's coarsest, for its atlas
  coarsest_textures.lod_count = lods;
  coarsest.lod_count = lods;
  coarsest.bounds = plan.layout.bounds;
  coarsest.has_uvs = plan.layout.has_uvs;
  report.lod_triangles.assign(std::size_t(lods), 0);
  for (std::uint32_t c = 0; c < plan.plan.cells; ++c) {
    const std::string hint = rebuild_hint(work, c);
    auto package = streaming::Package::open(cell_file(work, c, ".ipb"));
    if (!package) return Error{package.error().message + hint};
    auto coarse = read_checked(cell_file(work, c, ".coarse"), kCoarseMagic);
    if (!coarse) return Error{coarse.error().message + hint};
    ByteReader r{*coarse};
    std::uint64_t magic = 0;
    std::uint32_t clusters = 0;
    if (!r.get(magic) || !r.get(clusters) || clusters != package->info().clusters.size())
      return make_error(cell_file(work, c, ".coarse").string(), "does not match its partial package" + hint);
    for (std::uint32_t k = 0; k < clusters; ++k) {
      auto added = writer->add_stored_cluster(*package, k);
      if (!added) return Error{added.error().message + hint};
      pb_geometry::Cluster& cluster = coarsest.clusters.emplace_back();
      if (!get_coarsest(r, cluster, lods)) return make_error(cell_file(work, c, ".coarse").string(), "damaged" + hint);
      coarsest.max_cluster_radius = std::max(coarsest.max_cluster_radius, cluster.bounds.radius);
      const streaming::ClusterInfo& info = package->info().clusters[k];
      if (plan.textures) {  // the coarsest texture, for the CBH's atlas
        auto texture = package->read_texture(k, lods - 1);
        if (!texture) return Error{texture.error().message + hint};
        pb_texture::ClusterTexture& t = coarsest_textures.clusters.emplace_back();
        t.size = info.texture_size;
        t.albedo.resize(std::size_t(lods));
        t.normal.resize(std::size_t(lods));
        t.albedo.back() = std::move(texture->albedo);
        t.normal.back() = std::move(texture->normal);
      }
      pb_geometry::BuildReport::Cluster& rc = report.build.clusters.emplace_back();
      rc.id = *added;
      rc.radius = info.bounds.radius;
      for (int l = 0; l < lods; ++l) {
        const streaming::LodInfo& lod = info.lods[std::size_t(l)];
        rc.lods.push_back({lod.vertices, lod.indices / 3, lod.acmr, lod.atvr});
        report.lod_triangles[std::size_t(l)] += lod.indices / 3;
      }
    }
    if (!r.done()) return make_error(cell_file(work, c, ".coarse").string(), "damaged" + hint);
    const CellReport& cell = report.cells[c];
    report.repaired.duplicate_triangles += cell.repaired.duplicate_triangles;
    report.repaired.split_vertices += cell.repaired.split_vertices;
    report.repaired.detached_triangles += cell.repaired.detached_triangles;
    reporter.report("merging", float(c + 1) / float(plan.plan.cells));
  }
  if (report.repaired.total() > 0) reporter.warn(plan.plan.input.string() + ": " + describe(report.repaired));

  // The CBH over the coarsest LODs, then the meta chunk and the TOC.
  auto coarse = cbh::build_coarse_buffer(coarsest);
  if (!coarse) return make_error(plan.plan.input.string(), coarse.error().message);
  // With textures, the coarse UVs moved into the atlas of the coarsest textures, as pack_mesh does.
  pb_texture::CoarseAtlas atlas;
  if (plan.textures) {
    auto built = pb_texture::build_coarse_atlas(coarsest, coarsest_textures);
    if (!built) return make_error(plan.plan.input.string(), built.error().message);
    atlas = std::move(*built);
    if (auto r = pb_texture::rewrite_coarse_uvs(atlas, *coarse); !r)
      return make_error(plan.plan.input.string(), r.error().message);
  }
  auto written = plan.textures ? writer->finish(*coarse, &atlas.albedo, &atlas.normal) : writer->finish(*coarse);
  if (!written) return written.error();
  report.clusters = coarsest.clusters.size();
  report.max_cluster_radius = coarsest.max_cluster_radius;
  report.build.input_vertices = report.plan.input_vertices;
  report.build.input_triangles = report.plan.input_triangles;
  report.package = *written;
  report.merge_seconds = seconds_since(start);
  report.total_seconds = report.merge_seconds;
  report.peak_memory_bytes = peak_resident_bytes();
  return report;
}

namespace {

// Builds every cell of the plan: in this process with one job, else in up to `jobs`
// forked processes at once, each building one cell and passing its error back
// through a pipe. Returns the reports in cell order and the largest sum of
// resident memory while they ran (this process plus the peaks of the `jobs`
// largest cells: an upper bound, since the peaks need not coincide).
Result<std::vector<CellReport>> run_cells(const std::filesystem::path& work, const PlanFile& plan, int jobs,
                                          int threads, const Reporter& reporter, std::uint64_t& peak) {
  const std::uint32_t cells = plan.plan.cells;
  std::vector<CellReport> reports(cells);
  std::uint32_t done = 0;
  reporter.report("building cells", 0.0f);
  if (jobs <= 1 || cells <= 1) {
    for (std::uint32_t c = 0; c < cells; ++c) {
      auto built = build_cell(work, plan, c, threads, reporter);
      if (!built) return built.error();
      reports[c] = std::move(*built);
      reporter.report("building cells", float(++done) / float(cells));
    }
    peak = peak_resident_bytes();
    return reports;
  }
  struct Child {
    pid_t pid;
    std::uint32_t cell;
    int message;  // the read end of its pipe
  };
  std::vector<Child> running;
  std::vector<std::uint64_t> peaks;
  std::optional<Error> failure;
  const std::uint64_t here = current_resident_bytes();
  std::uint32_t next = 0;
  while ((next < cells && !failure) || !running.empty()) {
    while (running.size() < std::size_t(jobs) && next < cells && !failure) {
      int fds[2];
      if (::pipe(fds) != 0)
        return make_error(work.string(), std::string("cannot start a job: ") + std::strerror(errno));
      std::fflush(nullptr);  // nothing buffered is written twice
      const pid_t pid = ::fork();
      if (pid < 0) return make_error(work.string(), std::string("cannot start a job: ") + std::strerror(errno));
      if (pid == 0) {
        ::close(fds[0]);
        Reporter child;
        child.log = reporter.log;
        auto built = build_cell(work, plan, next, threads, child);
        if (!built) {
          const std::string& m = built.error().message;
          [[maybe_unused]] ssize_t n = ::write(fds[1], m.data(), m.size());
        }
        std::fflush(nullptr);
        ::_exit(built ? 0 : 1);
      }
      ::close(fds[1]);
      running.push_back({pid, next++, fds[0]});
    }
    int status = 0;
    rusage usage{};
    const pid_t pid = ::wait4(-1, &status, 0, &usage);
    if (pid < 0) {
      if (errno == EINTR) continue;
      return make_error(work.string(), std::string("waiting for the jobs: ") + std::strerror(errno));
    }
    auto it = std::find_if(running.begin(), running.end(), [&](const Child& c) { return c.pid == pid; });
    if (it == running.end()) continue;  // not one of ours
    std::string message;
    char buffer[512];
    for (ssize_t n; (n = ::read(it->message, buffer, sizeof buffer)) > 0;) message.append(buffer, std::size_t(n));
    ::close(it->message);
    const std::uint32_t cell = it->cell;
    running.erase(it);
    peaks.push_back(std::uint64_t(usage.ru_maxrss) * 1024);
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
      auto finished = finished_cell(work, plan, cell);
      if (!finished && !failure) failure = finished.error();
      if (finished) reports[cell] = std::move(*finished);
      reporter.report("building cells", float(++done) / float(cells));
    } else if (!failure) {
      failure = !message.empty()      ? Error{message}
                : WIFSIGNALED(status) ? Error{work.string() + ": cell " + std::to_string(cell) + ": killed by signal " +
                                              std::to_string(WTERMSIG(status))}
                                      : Error{work.string() + ": cell " + std::to_string(cell) + ": failed"};
    }
  }
  if (failure) return *failure;
  std::sort(peaks.rbegin(), peaks.rend());
  std::uint64_t sum = here;
  for (std::size_t k = 0; k < peaks.size() && k < std::size_t(jobs); ++k) sum += peaks[k];
  peak = std::max(peak_resident_bytes(), sum);
  return reports;
}

}  // namespace

Result<OutOfCoreReport> pack_out_of_core(const std::filesystem::path& input, const std::filesystem::path& output,
                                         const OutOfCoreOptions& options, const Reporter& reporter) {
  const Clock::time_point start = Clock::now();
  if (options.jobs < 1 || options.jobs > 1024)
    return make_error("options", "jobs " + std::to_string(options.jobs) + " is outside [1, 1024]");
  std::error_code ec;
  const std::filesystem::path temp_root =
      options.temp_directory.empty() ? std::filesystem::temp_directory_path(ec) : options.temp_directory;
  auto temp = ScratchDirectory::create(temp_root, "ictinus-pack-work");
  if (!temp) return temp.error();
  OutOfCoreOptions plan_options = options;
  plan_options.temp_directory.clear();
  auto planned = plan_cells(input, temp->path(), plan_options, reporter);
  if (!planned) return planned.error();
  auto plan = read_plan_file(temp->path());
  if (!plan) return plan.error();
  const Clock::time_point cells_start = Clock::now();
  // As many jobs at once as the budget holds of the largest cell (with AO, its halo counted).
  std::uint64_t largest = 0;
  for (std::uint32_t c = 0; c < plan->plan.cells; ++c)
    largest = std::max(largest, cell_bytes(plan->cell_sizes[c], plan->cell_halos[c], plan->ambient.rays_per_vertex > 0,
                                           plan->ao_texture_rays > 0));
  const auto fit = std::uint64_t(options.max_memory_bytes / largest);
  const int jobs = int(std::clamp<std::uint64_t>(fit, 1, std::uint64_t(options.jobs)));
  if (jobs < options.jobs && planned->cells > 1)
    reporter.warn(input.string() + ": " + std::to_string(options.jobs) + " jobs: a budget of " +
                  std::to_string(options.max_memory_bytes >> 20) + " MB holds " + std::to_string(jobs) +
                  " of its largest cell (" + std::to_string(largest >> 20) + " MB) at once; " + std::to_string(jobs) +
                  " jobs");
  const int threads =
      options.build.threads > 0 ? options.build.threads : std::max(1, int(std::thread::hardware_concurrency()) / jobs);
  std::uint64_t cells_peak = 0;
  auto cells = run_cells(temp->path(), *plan, jobs, threads, reporter, cells_peak);
  if (!cells) return cells.error();
  // The seams settled here, the cells built again by the jobs (the merge finds them settled).
  auto settled = settle_seams(
      temp->path(), *plan,
      [&](const std::vector<std::uint32_t>&) -> Result<void> {
        std::uint64_t peak = 0;
        auto rebuilt = run_cells(temp->path(), *plan, jobs, threads, reporter, peak);
        cells_peak = std::max(cells_peak, peak);
        if (!rebuilt) return rebuilt.error();
        return {};
      },
      reporter);
  if (!settled) return settled.error();
  const double cells_seconds = seconds_since(cells_start);
  auto merged = merge_cells(temp->path(), output, reporter);
  if (!merged) return merged.error();
  merged->jobs = jobs;
  merged->seam_rounds = *settled;
  merged->cells_seconds = cells_seconds;
  merged->total_seconds = seconds_since(start);
  merged->peak_memory_bytes = std::max({planned->peak_memory_bytes, cells_peak, merged->peak_memory_bytes});
  return merged;
}

std::string to_json(const PlanReport& report) { return report_json(report).dump(); }
std::string to_json(const CellReport& report) { return report_json(report).dump(); }

}  // namespace ictinus::pipeline
