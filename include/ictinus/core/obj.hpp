// ictinus/core/obj.hpp: the SDK's one Wavefront OBJ parser. Tier core_io.
//
// It streams, like core/ply.hpp: open a file, then read its records one by one
// (vertex, texture coordinate, normal, face), holding nothing but the current
// line and three counters, so an out-of-core pass can scan a file larger than
// memory; load_mesh's OBJ reader uses it too.
//
// It is strict, where readers commonly skip what they cannot parse and renumber
// what follows: every number must parse whole and be finite ("v 1e999 0 0", "v
// nan 1 0", "v abc 1 0" and "f 1 3 4x" are errors), and a face corner must name a
// vertex, texture coordinate or normal already defined (negative indices count
// back from the last one). Errors name the file and the line ("scan.obj: line 12:
// v nan 1 0: coordinate 1 is not a finite number"); after one the reader stays
// failed. What a mesh does not need (groups, objects, smoothing groups, materials,
// lines, points, free-form geometry) is read past; a line ending in '\' continues
// on the next.
#pragma once

#include <ictinus/core/result.hpp>

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

namespace ictinus::obj {

enum class Kind : std::uint8_t { kVertex, kTexcoord, kNormal, kFace };

// One face corner: 0-based indices into the file's vertices, texture coordinates
// and normals in definition order; kNone where the corner has none.
struct Corner {
  static constexpr std::int64_t kNone = -1;
  std::int64_t vertex = kNone, texcoord = kNone, normal = kNone;
};

struct Record {
  Kind kind = Kind::kVertex;
  // kVertex: x y z, then r g b [a] where the file has vertex colours (values = 6
  // or 7; a 4th value alone is the rational weight w, read and dropped: values = 3).
  // kTexcoord: u v (a third, w, dropped). kNormal: x y z.
  std::array<double, 7> value{};
  int values = 0;
  std::vector<Corner> corners;  // kFace: 3 or more
};

class Reader {
 public:
  // Opens `path`; errors are named by the path.
  static Result<Reader> open(const std::filesystem::path& path);

  Reader(Reader&&) noexcept;
  Reader& operator=(Reader&&) noexcept;
  ~Reader();

  // The next record into `out`; false at the end of the file or on an error
  // (failed() says which).
  bool next(Record& out);

  std::uint64_t line() const;  // 1-based line of the last record read
  std::uint64_t vertices() const;
  std::uint64_t texcoords() const;
  std::uint64_t normals() const;
  std::uint64_t faces() const;

  bool failed() const;
  const Error& error() const;

 private:
  struct State;
  explicit Reader(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

}  // namespace ictinus::obj
