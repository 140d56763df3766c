// ictinus/core/ply.hpp: the SDK's one PLY parser (Turk, "The PLY Polygon File Format", 1994).
// Tier core_io. It streams: open a file, read its header (elements, properties,
// format, comments), then walk the elements in file order and their records one
// by one, reading the properties a caller wants and skipping the others. Nothing
// but the current value is held, so an out-of-core pass can scan a file larger
// than memory; load_mesh's PLY reader and the out-of-core scan both use it.
//
// Reads fail with one Error naming the file and the place ("scan.ply: truncated
// in vertex 12 of 40"); after a failure the reader stays failed.
#pragma once

#include <ictinus/core/result.hpp>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace ictinus::ply {

enum class Type : std::uint8_t { kInt8, kUInt8, kInt16, kUInt16, kInt32, kUInt32, kFloat32, kFloat64 };
enum class Format : std::uint8_t { kAscii, kBinaryLittleEndian, kBinaryBigEndian };

struct Property {
  std::string name;
  Type type = Type::kFloat32;  // of the value, or of each item of a list
  bool list = false;
  Type count_type = Type::kUInt8;  // lists only: an integer type
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> properties;
};

struct Header {
  Format format = Format::kAscii;
  std::vector<Element> elements;
  std::vector<std::string> comments;  // "comment" and "obj_info" lines, without the keyword
};

class Reader {
 public:
  // Opens `path` and reads its header; errors are named by the path.
  static Result<Reader> open(const std::filesystem::path& path);

  Reader(Reader&&) noexcept;
  Reader& operator=(Reader&&) noexcept;
  ~Reader();

  const Header& header() const;

  // The next element in file order, after skipping the records of the current
  // one that were not read; nullptr after the last one, or when skipping failed
  // (then failed() says so).
  const Element* next_element();
  // Reads past the current element's records not read yet (an element the caller
  // does not need); false when that failed (failed() says why).
  bool skip_records();
  // Starts the current element's next record; false after its last one.
  bool next_record();
  std::uint64_t record() const;  // index of the current record in its element

  // The current record's properties, in the element's order, each by exactly one
  // call: value() for a scalar, count() and then value() per item for a list
  // (passing the property's item type), or skip() for either. Integers convert
  // exactly; ASCII floats parse as the target type (strtof for float, strtod for double).
  bool value(Type type, double& out);
  bool value(Type type, float& out);
  bool count(const Property& list, std::uint32_t& out);
  bool skip(const Property& property);

  // After a call returned false: why, and whether the file simply ended.
  bool failed() const;
  bool truncated() const;
  const Error& error() const;

 private:
  struct State;
  explicit Reader(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

}  // namespace ictinus::ply
