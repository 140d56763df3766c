// pipeline: the out-of-core package build (out_of_core.hpp), in its four stages:
// scan (streaming, through core's PLY parser), partition (kd split of a centroid grid), build
// (pb_geometry per block, cut vertices locked) and finish (CBH, meta, TOC).
#include <ictinus/core/memory.hpp>
#include <ictinus/core/mesh_io.hpp>
#include <ictinus/core/mesh_ops.hpp>
#include <ictinus/core/output_file.hpp>
#include <ictinus/core/ply.hpp>
#include <ictinus/pb_geometry/build.hpp>
#include <ictinus/pipeline/out_of_core.hpp>
#include <ictinus/pipeline/package_io.hpp>

#include <ictinus/cbh/build.hpp>

#define XXH_INLINE_ALL  // header-only: no library to link
#include <xxhash.h>

#include <sys/resource.h>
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
#include <limits>
#include <memory>
#include <numeric>
#include <string>
#include <unordered_map>

namespace ictinus::pipeline {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

constexpr std::uint32_t kNoBlock = 0xffffffffu;
constexpr std::uint32_t kCut = 0xfffffffeu;  // a vertex used by two or more blocks

// Bytes of memory one block triangle costs while pb_geometry builds it (the block
// mesh, the decimation state, every LOD's buffers): 200 to 230 measured on the
// procedural Parthenon (blocks of 0.6M to 5M triangles); the margin is for meshes
// that simplify less evenly.
constexpr std::uint64_t kBlockBytesPerTriangle = 280;
// Bytes per vertex of the tables kept over the whole build: position, normal
// accumulator, block tag, weld map (and 8 for UVs where the file has them).
constexpr std::uint64_t kVertexBytes = 12 + 12 + 4 + 4;
// ... and held only while the vertices are welded (attribute hash, sort order).
constexpr std::uint64_t kWeldBytesPerVertex = 8 + 4;
// Centroid grid: cells along the longest axis of the bounds.
constexpr int kGridResolution = 128;
// Triangles per run of the block spill file.
constexpr std::size_t kRunTriangles = 4096;

// ---- scan: vertices, welding, faces ---------------------------------------------

struct VertexTable {
  std::vector<vec3> positions;
  std::vector<vec2> uvs;  // empty without UVs in the file
  Aabb bounds;
};

// Position bits, UV bits and the hash of every other attribute: welding key.
struct WeldKey {
  std::array<std::uint32_t, 5> bits;
  std::uint64_t attributes;
  auto operator<=>(const WeldKey&) const = default;
};

// A file of u32 triangles, written and read back in big buffered pieces.
class SpillFile {
 public:
  ~SpillFile() { close(); }
  bool open(const std::filesystem::path& path, const char* mode) {
    file_ = std::fopen(path.c_str(), mode);
    if (file_) std::setvbuf(file_, nullptr, _IOFBF, 1 << 20);
    return file_ != nullptr;
  }
  void close() {
    if (file_) std::fclose(file_);
    file_ = nullptr;
  }
  bool write(const std::uint32_t* data, std::size_t count) {
    return std::fwrite(data, sizeof(std::uint32_t), count, file_) == count;
  }
  bool read(std::uint32_t* data, std::size_t count) {
    return std::fread(data, sizeof(std::uint32_t), count, file_) == count;
  }
  bool seek(std::uint64_t byte) { return ::fseeko(file_, static_cast<off_t>(byte), SEEK_SET) == 0; }
  bool flush() { return std::fflush(file_) == 0; }

 private:
  std::FILE* file_ = nullptr;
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

vec3 centroid(const VertexTable& v, const std::uint32_t* t) {
  return (v.positions[t[0]] + v.positions[t[1]] + v.positions[t[2]]) / 3.0f;
}

// The same test as core's remove_degenerate_triangles: a repeated index or zero area (in double).
bool degenerate(const VertexTable& v, std::uint32_t a, std::uint32_t b, std::uint32_t c) {
  if (a == b || b == c || c == a) return true;
  const glm::dvec3 u = glm::dvec3(v.positions[b]) - glm::dvec3(v.positions[a]);
  const glm::dvec3 w = glm::dvec3(v.positions[c]) - glm::dvec3(v.positions[a]);
  return glm::length(glm::cross(u, w)) == 0.0;
}

struct ScanResult {
  VertexTable vertices;
  std::vector<std::uint32_t> grid_counts;
  std::uint64_t triangles = 0;
  std::size_t welded = 0, degenerate = 0, unique_vertices = 0;
};

// Pass 1: vertices into memory (welded), faces to `spill` (3 x u32 per triangle)
// and counted on the centroid grid.
Result<ScanResult> scan(const std::filesystem::path& input, SpillFile& spill, const OutOfCoreOptions& options,
                        std::uint64_t baseline, const Reporter& reporter, std::unique_ptr<CentroidGrid>& grid) {
  const std::string name = input.string();
  auto opened = ply::Reader::open(input);
  if (!opened) return opened.error();
  ply::Reader& reader = *opened;
  ScanResult result;
  VertexTable& table = result.vertices;
  bool have_vertices = false, have_faces = false;
  std::vector<std::uint32_t> weld;  // vertex -> its representative
  std::vector<std::uint32_t> polygon;
  std::vector<double> values;
  std::uint64_t face_index = 0;

  while (const ply::Element* next = reader.next_element()) {
    const ply::Element& element = *next;
    if (element.name == "vertex") {
      if (have_vertices) return make_error(name, "two vertex elements");
      if (element.count >= kCut) return make_error(name, std::to_string(element.count) + " vertices: too many");
      const std::uint64_t needed = baseline + element.count * (kVertexBytes + kWeldBytesPerVertex);
      if (needed > options.max_memory_bytes)
        return make_error(name, std::to_string(element.count) + " vertices: the vertex table alone needs " +
                                    std::to_string(needed >> 20) + " MB, over the budget of " +
                                    std::to_string(options.max_memory_bytes >> 20) + " MB");
      int xyz[3] = {-1, -1, -1}, uv[2] = {-1, -1};
      for (std::size_t p = 0; p < element.properties.size(); ++p) {
        const ply::Property& prop = element.properties[p];
        if (prop.list) continue;
        const std::string& n = prop.name;
        if (n == "x") xyz[0] = int(p);
        if (n == "y") xyz[1] = int(p);
        if (n == "z") xyz[2] = int(p);
        if (n == "s" || n == "u" || n == "texture_u" || n == "texture_s") uv[0] = int(p);
        if (n == "t" || n == "v" || n == "texture_v" || n == "texture_t") uv[1] = int(p);
      }
      if (xyz[0] < 0 || xyz[1] < 0 || xyz[2] < 0) return make_error(name, "the vertex element has no x, y, z");
      const bool has_uvs = uv[0] >= 0 && uv[1] >= 0;
      table.positions.resize(element.count);
      if (has_uvs) table.uvs.resize(element.count);
      std::vector<std::uint64_t> attribute_hash(element.count);
      for (std::uint64_t v = 0; reader.next_record(); ++v) {
        values.clear();
        // Every value goes into the weld hash; of a list, its count.
        for (const ply::Property& prop : element.properties) {
          double value = 0.0;
          if (prop.list) {
            std::uint32_t count = 0;
            if (!reader.count(prop, count)) return reader.error();
            for (std::uint32_t i = 0; i < count; ++i)
              if (!reader.value(prop.type, value)) return reader.error();
            values.push_back(double(count));
            continue;
          }
          if (!reader.value(prop.type, value)) return reader.error();
          values.push_back(value);
        }
        const vec3 position =
            options.frame.point(vec3(float(values[std::size_t(xyz[0])]), float(values[std::size_t(xyz[1])]),
                                     float(values[std::size_t(xyz[2])])));
        if (!std::isfinite(position.x) || !std::isfinite(position.y) || !std::isfinite(position.z))
          return make_error(name, "vertex " + std::to_string(v) + " has a non-finite coordinate");
        table.positions[v] = position;
        table.bounds.expand(position);
        if (has_uvs)  // PLY's t runs up the image; Mesh's v = 0 is the top row (as core's reader and writer)
          table.uvs[v] = vec2(float(values[std::size_t(uv[0])]), 1.0f - float(values[std::size_t(uv[1])]));
        for (int a : xyz) values[std::size_t(a)] = 0.0;
        if (has_uvs)
          for (int a : uv) values[std::size_t(a)] = 0.0;
        attribute_hash[v] = XXH64(values.data(), values.size() * sizeof(double), 0);
        if ((v & 0xffff) == 0) reporter.report("scanning", 0.5f * float(v) / float(element.count));
      }
      // Weld bit-identical vertices (position, UV and every other attribute), as load_mesh does.
      std::vector<std::uint32_t> order(element.count);
      std::iota(order.begin(), order.end(), 0u);
      auto key = [&](std::uint32_t v) {
        WeldKey k{};
        for (int a = 0; a < 3; ++a) k.bits[std::size_t(a)] = std::bit_cast<std::uint32_t>(table.positions[v][a]);
        if (has_uvs) k.bits[3] = std::bit_cast<std::uint32_t>(table.uvs[v].x);
        if (has_uvs) k.bits[4] = std::bit_cast<std::uint32_t>(table.uvs[v].y);
        k.attributes = attribute_hash[v];
        return k;
      };
      std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
        const WeldKey ka = key(a), kb = key(b);
        return ka < kb || (ka == kb && a < b);
      });
      weld.resize(element.count);
      for (std::size_t i = 0; i < order.size();) {
        std::size_t j = i;
        const WeldKey k = key(order[i]);
        while (j < order.size() && key(order[j]) == k) weld[order[j++]] = order[i];
        ++result.unique_vertices;
        i = j;
      }
      result.welded = element.count - result.unique_vertices;
      have_vertices = true;
      grid = std::make_unique<CentroidGrid>(table.bounds);
      result.grid_counts.assign(grid->size(), 0);
    } else if (element.name == "face") {
      if (!have_vertices) return make_error(name, "faces before vertices: not supported by the streaming reader");
      int indices = -1;
      for (std::size_t p = 0; p < element.properties.size(); ++p)
        if (element.properties[p].list &&
            (element.properties[p].name == "vertex_indices" || element.properties[p].name == "vertex_index"))
          indices = int(p);
      if (indices < 0) return make_error(name, "the face element has no vertex_indices list");
      const auto vertex_count = table.positions.size();
      std::vector<std::uint32_t> buffer;
      buffer.reserve(3 * kRunTriangles);
      for (face_index = 0; reader.next_record(); ++face_index) {
        for (std::size_t p = 0; p < element.properties.size(); ++p) {
          const ply::Property& prop = element.properties[p];
          if (int(p) != indices) {
            if (!reader.skip(prop)) return reader.error();
            continue;
          }
          std::uint32_t count = 0;
          if (!reader.count(prop, count)) return reader.error();
          polygon.clear();
          for (std::uint32_t i = 0; i < count; ++i) {
            double value = 0.0;
            if (!reader.value(prop.type, value)) return reader.error();
            if (!(value >= 0.0) || value >= double(vertex_count))
              return make_error(name, "face " + std::to_string(face_index) + " of " + std::to_string(element.count) +
                                          " has vertex index " + std::to_string(std::llround(value)) + " of " +
                                          std::to_string(vertex_count));
            polygon.push_back(weld[std::size_t(value)]);
          }
        }
        for (std::size_t k = 1; k + 1 < polygon.size(); ++k) {
          const std::uint32_t a = polygon[0], b = polygon[k], c = polygon[k + 1];
          if (degenerate(table, a, b, c)) {
            ++result.degenerate;
            continue;
          }
          const std::uint32_t tri[3] = {a, b, c};
          ++result.grid_counts[grid->cell_of(centroid(table, tri))];
          buffer.insert(buffer.end(), tri, tri + 3);
          ++result.triangles;
        }
        if (polygon.size() < 3) ++result.degenerate;
        if (buffer.size() >= 3 * kRunTriangles) {
          if (!spill.write(buffer.data(), buffer.size()))
            return make_error(name, "cannot write the spill file (disk full?)");
          buffer.clear();
        }
        if ((face_index & 0xffff) == 0)
          reporter.report("scanning", 0.5f + 0.5f * float(face_index) / float(element.count));
      }
      if (!spill.write(buffer.data(), buffer.size()) || !spill.flush())
        return make_error(name, "cannot write the spill file (disk full?)");
      have_faces = true;
      break;  // elements after the faces are not needed
    } else {
      // Another element (edges, materials): read past it.
      if (!reader.skip_records()) return reader.error();
    }
  }
  if (reader.failed()) return reader.error();
  if (!have_vertices) return make_error(name, "no vertex element");
  if (!have_faces) return make_error(name, "no face element");
  if (result.triangles == 0) return make_error(name, "no triangles");
  reporter.report("scanning", 1.0f);
  return result;
}

// ---- partition: kd split of the centroid grid -------------------------------------

struct Partition {
  std::vector<std::uint32_t> cell_block;  // per grid cell
  std::uint32_t blocks = 0;
};

struct Partitioner {
  const CentroidGrid& grid;
  const std::vector<std::uint32_t>& counts;
  Partition& out;
  std::uint64_t max_triangles;  // per block, unless one cell holds more

  // Splits the cell box [lo, hi) holding `count` triangles into `leaves` blocks,
  // along its longest (world) axis that has more than one cell, at the slice that
  // best balances the triangles in proportion to the leaves on either side. Cells
  // are not split, so a side may come out over `max_triangles`: it is split again.
  void split(std::array<int, 3> lo, std::array<int, 3> hi, std::uint64_t count, std::uint64_t leaves) {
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
          for (int x = lo[0]; x < hi[0]; ++x) out.cell_block[grid.index(x, y, z)] = out.blocks;
      ++out.blocks;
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
    split(lo, mid_hi, best_sum, left_leaves);
    split(mid_lo, hi, count - best_sum, leaves - left_leaves);
  }
};

// ---- build: one block --------------------------------------------------------------

// A block's triangles as a local mesh: its vertices (global ids in `globals`),
// repaired to the manifold the build needs (repair_manifold: a vertex whose
// triangles in this block form several fans, a cut vertex among them, gets one copy
// per fan; duplicate triangles go). Copies share the position, so they stay welded
// in the package, and a copy of a cut vertex is locked like it.
struct BlockMesh {
  Mesh mesh;
  std::vector<std::uint32_t> globals;  // per local vertex
  std::vector<std::uint32_t> locked;   // local ids of cut vertices
  ManifoldRepair repaired;
};

BlockMesh block_mesh(const std::vector<std::uint32_t>& triangles, const VertexTable& table,
                     const std::vector<std::uint32_t>& tag) {
  BlockMesh b;
  b.globals = triangles;
  std::sort(b.globals.begin(), b.globals.end());
  b.globals.erase(std::unique(b.globals.begin(), b.globals.end()), b.globals.end());
  Mesh& m = b.mesh;
  m.indices.resize(triangles.size());
  for (std::size_t i = 0; i < triangles.size(); ++i)
    m.indices[i] =
        std::uint32_t(std::lower_bound(b.globals.begin(), b.globals.end(), triangles[i]) - b.globals.begin());
  m.positions.resize(b.globals.size());
  for (std::size_t v = 0; v < b.globals.size(); ++v) m.positions[v] = table.positions[b.globals[v]];
  if (!table.uvs.empty()) {
    m.uvs.resize(b.globals.size());
    for (std::size_t v = 0; v < b.globals.size(); ++v) m.uvs[v] = table.uvs[b.globals[v]];
  }
  std::vector<std::uint32_t> copied_from;
  b.repaired = repair_manifold(m, &copied_from);
  for (std::uint32_t source : copied_from) b.globals.push_back(b.globals[source]);
  for (std::uint32_t v = 0; v < b.globals.size(); ++v)
    if (tag[b.globals[v]] == kCut) b.locked.push_back(v);
  return b;
}

struct PositionKey {
  std::array<std::uint32_t, 3> bits;
  bool operator==(const PositionKey&) const = default;
};
struct PositionHash {
  std::size_t operator()(const PositionKey& k) const { return XXH64(k.bits.data(), sizeof k.bits, 0); }
};
PositionKey position_key(const vec3& p) {
  return {{std::bit_cast<std::uint32_t>(p.x), std::bit_cast<std::uint32_t>(p.y), std::bit_cast<std::uint32_t>(p.z)}};
}

}  // namespace

bool can_pack_out_of_core(const std::filesystem::path& input) {
  std::string ext = input.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext == ".ply";
}

std::uint64_t estimate_in_core_bytes(std::size_t triangles) {
  return std::uint64_t{235} * triangles + (std::uint64_t{16} << 20);
}

namespace {
std::uint64_t current_resident_bytes() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::strtoull(line.c_str() + 6, nullptr, 10) * 1024;
  return 0;
}
}  // namespace

Result<OutOfCoreReport> pack_out_of_core(const std::filesystem::path& input, const std::filesystem::path& output,
                                         const OutOfCoreOptions& options, const Reporter& reporter) {
  const Clock::time_point start = Clock::now();
  const std::string name = input.string();
  const pb_geometry::BuildOptions& build = options.build;
  if (build.chart_uvs || !build.vertex_ambient.empty() || !build.locked_vertices.empty())
    return make_error("options", "the out-of-core build takes no chart UVs, vertex ambient or locked vertices");
  if (build.lod_count < 1 || build.lod_count > 16)
    return make_error("options", "lod_count " + std::to_string(build.lod_count) + " is outside [1, 16]");
  if (build.cluster_triangles < 16)
    return make_error("options", "cluster_triangles " + std::to_string(build.cluster_triangles) + " is below 16");

  std::error_code ec;
  const std::filesystem::path temp_root =
      options.temp_directory.empty() ? std::filesystem::temp_directory_path(ec) : options.temp_directory;
  auto temp = ScratchDirectory::create(temp_root, "ictinus-pack-work");
  if (!temp) return temp.error();

  OutOfCoreReport report;
  const std::uint64_t baseline = current_resident_bytes();

  // 1. Scan.
  const std::filesystem::path triangles_path = temp->path() / "triangles.bin";
  SpillFile spill;
  if (!spill.open(triangles_path, "wb")) return make_error(triangles_path.string(), "cannot be written");
  std::unique_ptr<CentroidGrid> grid;
  auto scanned = scan(input, spill, options, baseline, reporter, grid);
  if (!scanned) return scanned.error();
  spill.close();
  VertexTable& table = scanned->vertices;
  report.input_vertices = scanned->unique_vertices;
  report.input_triangles = scanned->triangles;
  report.welded_vertices = scanned->welded;
  report.removed_degenerate = scanned->degenerate;
  report.scan_seconds = seconds_since(start);

  // 2. Partition. The vertex tables stay; what is left of the budget is for one block.
  Clock::time_point stage = Clock::now();
  const std::uint64_t kept = baseline + table.positions.size() * (kVertexBytes + (table.uvs.empty() ? 0 : 8)) +
                             grid->size() * 8 + (std::uint64_t{16} << 20);
  std::size_t block_triangles = options.block_triangles;
  const std::size_t smallest = 2 * std::size_t(build.cluster_triangles);
  if (block_triangles == 0) {
    const std::uint64_t left = options.max_memory_bytes > kept ? options.max_memory_bytes - kept : 0;
    block_triangles = std::size_t(left / kBlockBytesPerTriangle);
    if (block_triangles < smallest)
      return make_error(name, "a memory budget of " + std::to_string(options.max_memory_bytes >> 20) +
                                  " MB is too small: the vertex tables take " + std::to_string(kept >> 20) +
                                  " MB and a block of " + std::to_string(smallest) + " triangles needs " +
                                  std::to_string((smallest * kBlockBytesPerTriangle) >> 20) + " MB more");
  }
  report.block_triangles = block_triangles;
  Partition partition;
  partition.cell_block.assign(grid->size(), 0);
  {
    const std::uint64_t leaves =
        std::max<std::uint64_t>(1, (report.input_triangles + block_triangles - 1) / block_triangles);
    Partitioner p{*grid, scanned->grid_counts, partition, block_triangles};
    p.split({0, 0, 0}, grid->cells, report.input_triangles, leaves);
  }
  std::vector<std::uint32_t>().swap(scanned->grid_counts);

  // Sort the triangles into per-block runs; tag the vertices; accumulate the whole
  // input's area-weighted normals (the cut vertices' normals at every LOD).
  std::vector<std::uint32_t> tag(table.positions.size(), kNoBlock);
  std::vector<vec3> normals(table.positions.size(), vec3(0.0f));
  struct Run {
    std::uint64_t offset;
    std::uint32_t triangles;
  };
  std::vector<std::vector<Run>> runs(partition.blocks);
  std::vector<std::size_t> block_sizes(partition.blocks, 0);
  const std::filesystem::path blocks_path = temp->path() / "blocks.bin";
  {
    SpillFile in, out;
    if (!in.open(triangles_path, "rb")) return make_error(triangles_path.string(), "cannot be read back");
    if (!out.open(blocks_path, "wb")) return make_error(blocks_path.string(), "cannot be written");
    std::vector<std::vector<std::uint32_t>> pending(partition.blocks);
    std::uint64_t offset = 0;
    auto flush = [&](std::uint32_t b) {
      if (pending[b].empty()) return true;
      runs[b].push_back({offset, std::uint32_t(pending[b].size() / 3)});
      offset += pending[b].size() * sizeof(std::uint32_t);
      const bool ok = out.write(pending[b].data(), pending[b].size());
      pending[b].clear();
      return ok;
    };
    std::vector<std::uint32_t> chunk(3 * kRunTriangles);
    for (std::uint64_t done = 0; done < report.input_triangles;) {
      const std::size_t n = std::size_t(std::min<std::uint64_t>(kRunTriangles, report.input_triangles - done));
      if (!in.read(chunk.data(), 3 * n)) return make_error(triangles_path.string(), "cannot be read back");
      for (std::size_t t = 0; t < n; ++t) {
        const std::uint32_t* tri = &chunk[3 * t];
        const std::uint32_t b = partition.cell_block[grid->cell_of(centroid(table, tri))];
        const vec3& p0 = table.positions[tri[0]];
        const vec3 face = glm::cross(table.positions[tri[1]] - p0, table.positions[tri[2]] - p0);
        for (int k = 0; k < 3; ++k) {
          std::uint32_t& vt = tag[tri[k]];
          vt = vt == kNoBlock || vt == b ? b : kCut;
          normals[tri[k]] += face;
        }
        pending[b].insert(pending[b].end(), tri, tri + 3);
        ++block_sizes[b];
        if (pending[b].size() >= 3 * kRunTriangles && !flush(b))
          return make_error(blocks_path.string(), "cannot be written (disk full?)");
      }
      done += n;
      reporter.report("partitioning", float(done) / float(report.input_triangles));
    }
    for (std::uint32_t b = 0; b < partition.blocks; ++b)
      if (!flush(b)) return make_error(blocks_path.string(), "cannot be written (disk full?)");
    if (!out.flush()) return make_error(blocks_path.string(), "cannot be written (disk full?)");
    report.spill_bytes = 2 * offset;
  }
  std::filesystem::remove(triangles_path, ec);
  for (std::size_t v = 0; v < tag.size(); ++v) {
    report.cut_vertices += tag[v] == kCut;
    const float length = glm::length(normals[v]);
    normals[v] = length > 0.0f ? normals[v] / length : vec3(0.0f, 0.0f, 1.0f);
  }
  for (std::size_t s : block_sizes) {
    report.blocks += s > 0;
    report.largest_block = std::max(report.largest_block, s);
  }
  report.partition_seconds = seconds_since(stage);
  reporter.info(name + ": " + std::to_string(report.input_triangles) + " triangles in " +
                std::to_string(report.blocks) + " blocks of at most " + std::to_string(block_triangles) + " (largest " +
                std::to_string(report.largest_block) + "), " + std::to_string(report.cut_vertices) + " cut vertices");

  // 3. Build block by block, appending clusters to the package.
  stage = Clock::now();
  streaming::PackageLayout layout;
  layout.bounds = table.bounds;
  layout.lod_count = build.lod_count;
  layout.has_uvs = !table.uvs.empty();
  layout.source_frame = options.frame;
  auto writer = MeshPackageWriter::create(output, layout, options.write);
  if (!writer) return writer.error();
  pb_geometry::ProgressiveMesh coarsest;  // every cluster's coarsest LOD, for the CBH
  coarsest.lod_count = build.lod_count;
  coarsest.bounds = table.bounds;
  coarsest.has_uvs = layout.has_uvs;
  report.lod_triangles.assign(std::size_t(build.lod_count), 0);
  SpillFile blocks;
  if (!blocks.open(blocks_path, "rb")) return make_error(blocks_path.string(), "cannot be read back");
  std::size_t built_blocks = 0;
  for (std::uint32_t b = 0; b < partition.blocks; ++b) {
    if (block_sizes[b] == 0) continue;
    const std::string block_name = name + ": block " + std::to_string(b);
    std::vector<std::uint32_t> triangles(3 * block_sizes[b]);
    std::size_t at = 0;
    for (const Run& run : runs[b]) {
      if (!blocks.seek(run.offset) || !blocks.read(triangles.data() + at, 3 * std::size_t(run.triangles)))
        return make_error(blocks_path.string(), "cannot be read back");
      at += 3 * std::size_t(run.triangles);
    }
    BlockMesh block = block_mesh(triangles, table, tag);
    std::vector<std::uint32_t>().swap(triangles);
    report.repaired.duplicate_triangles += block.repaired.duplicate_triangles;
    report.repaired.split_vertices += block.repaired.split_vertices;
    report.repaired.detached_triangles += block.repaired.detached_triangles;
    pb_geometry::BuildOptions block_options = build;
    block_options.locked_vertices = block.locked;
    Reporter block_reporter;
    block_reporter.log = reporter.log;
    const float done = float(built_blocks), total = float(report.blocks);
    if (reporter.progress)
      block_reporter.progress = [&reporter, done, total](std::string_view stage_name, float fraction) {
        if (stage_name == "simplifying") reporter.report("building blocks", (done + fraction) / total);
      };
    auto pm = pb_geometry::build_progressive_mesh(block.mesh, block_options, block_reporter);
    if (!pm) return make_error(block_name, pm.error().message);
    const std::size_t block_triangle_count = block.mesh.triangle_count();
    block.mesh = Mesh{};
    // One normal for a cut vertex on both sides of the cut, at every LOD: the whole
    // input's. Survivors keep their positions, so the cut vertices are found by them.
    std::unordered_map<PositionKey, vec3, PositionHash> cut_normals;
    for (std::uint32_t v : block.locked)
      cut_normals.emplace(position_key(table.positions[block.globals[v]]), normals[block.globals[v]]);
    for (pb_geometry::Cluster& cluster : pm->clusters)
      for (pb_geometry::ClusterLod& lod : cluster.lods)
        for (auto* buffer : {&lod.fine, &lod.coarse})
          for (pb_geometry::PbVertex& vertex : *buffer)
            if (auto it = cut_normals.find(position_key(vertex.position)); it != cut_normals.end())
              vertex.normal = it->second;
    for (pb_geometry::Cluster& cluster : pm->clusters) {
      if (auto added = writer->add_cluster(cluster); !added) return added.error();
      for (std::size_t l = 0; l < cluster.lods.size(); ++l)
        report.lod_triangles[l] += cluster.lods[l].indices.size() / 3;
      pb_geometry::Cluster& kept_cluster = coarsest.clusters.emplace_back();
      kept_cluster.bounds = cluster.bounds;
      kept_cluster.lods.resize(cluster.lods.size());
      kept_cluster.lods.back() = std::move(cluster.lods.back());
      coarsest.max_cluster_radius = std::max(coarsest.max_cluster_radius, cluster.bounds.radius);
    }
    ++built_blocks;
    reporter.info(block_name + ": " + std::to_string(block_triangle_count) + " triangles, " +
                  std::to_string(block.locked.size()) + " locked, " + std::to_string(pm->clusters.size()) +
                  " clusters");
    reporter.report("building blocks", float(built_blocks) / total);
  }
  blocks.close();
  report.build_seconds = seconds_since(stage);
  if (report.repaired.total() > 0) reporter.warn(name + ": " + describe(report.repaired));

  // 4. Finish: the CBH over the coarsest LODs, then the meta chunk and the TOC.
  stage = Clock::now();
  reporter.report("finishing", 0.0f);
  auto coarse = cbh::build_coarse_buffer(coarsest);
  if (!coarse) return make_error(name, coarse.error().message);
  auto written = writer->finish(*coarse);
  if (!written) return written.error();
  reporter.report("finishing", 1.0f);
  report.clusters = coarsest.clusters.size();
  report.max_cluster_radius = coarsest.max_cluster_radius;
  report.package = *written;
  report.finish_seconds = seconds_since(stage);
  report.total_seconds = seconds_since(start);
  report.peak_memory_bytes = peak_resident_bytes();
  return report;
}

}  // namespace ictinus::pipeline
