// The PLY parser of ply.hpp: a buffered file, the header, and a value reader for
// ASCII and binary little / big endian bodies.
#include <ictinus/core/ply.hpp>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>

namespace ictinus::ply {
namespace {

// A header longer than this is no header: a binary file without "end_header"
// must not be read whole into one line.
constexpr std::size_t kMaxHeaderBytes = std::size_t{1} << 20;

class InputFile {
 public:
  bool open(const std::filesystem::path& path) {
    file_ = std::fopen(path.c_str(), "rb");
    return file_ != nullptr;
  }
  ~InputFile() {
    if (file_) std::fclose(file_);
  }
  InputFile() = default;
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;

  bool read(void* out, std::size_t n) {
    auto* dst = static_cast<char*>(out);
    while (n > 0) {
      if (at_ == size_ && !fill()) return false;
      const std::size_t k = std::min(n, size_ - at_);
      std::memcpy(dst, buffer_.data() + at_, k);
      at_ += k, dst += k, n -= k;
    }
    return true;
  }
  // One line without its end (\n or \r\n), of at most `limit` bytes; false at the
  // end of the file, also after a last line with no end (a file cut inside its header).
  bool line(std::string& out, std::size_t limit) {
    out.clear();
    for (;;) {
      if (at_ == size_ && !fill()) return false;
      const char c = buffer_[at_++];
      if (c == '\n') break;
      if (out.size() == limit) return false;
      out.push_back(c);
    }
    if (!out.empty() && out.back() == '\r') out.pop_back();
    return true;
  }
  // The next whitespace-separated token; false at the end of the file.
  bool token(std::string& out) {
    out.clear();
    for (;;) {
      if (at_ == size_ && !fill()) return !out.empty();
      const char c = buffer_[at_];
      if (c == ' ' || c == '\n' || c == '\r' || c == '\t') {
        ++at_;
        if (!out.empty()) return true;
        continue;
      }
      out.push_back(c);
      ++at_;
    }
  }

 private:
  bool fill() {
    if (!file_) return false;
    size_ = std::fread(buffer_.data(), 1, buffer_.size(), file_);
    at_ = 0;
    return size_ > 0;
  }
  std::FILE* file_ = nullptr;
  std::vector<char> buffer_ = std::vector<char>(1 << 20);
  std::size_t at_ = 0, size_ = 0;
};

std::optional<Type> parse_type(std::string_view name) {
  if (name == "char" || name == "int8") return Type::kInt8;
  if (name == "uchar" || name == "uint8") return Type::kUInt8;
  if (name == "short" || name == "int16") return Type::kInt16;
  if (name == "ushort" || name == "uint16") return Type::kUInt16;
  if (name == "int" || name == "int32") return Type::kInt32;
  if (name == "uint" || name == "uint32") return Type::kUInt32;
  if (name == "float" || name == "float32") return Type::kFloat32;
  if (name == "double" || name == "float64") return Type::kFloat64;
  return std::nullopt;
}

std::size_t size_of(Type type) {
  switch (type) {
    case Type::kInt8:
    case Type::kUInt8:
      return 1;
    case Type::kInt16:
    case Type::kUInt16:
      return 2;
    case Type::kInt32:
    case Type::kUInt32:
    case Type::kFloat32:
      return 4;
    case Type::kFloat64:
      return 8;
  }
  return 0;
}

template <class T>
T load(const unsigned char* bytes) {
  T v;
  std::memcpy(&v, bytes, sizeof v);
  return v;
}

}  // namespace

struct Reader::State {
  std::string name;
  InputFile in;
  Header header;
  std::string token;
  std::size_t element = 0;     // index of the current element + 1; 0 before the first
  std::uint64_t records = 0;   // records of the current element started so far
  std::optional<Error> error;  // the first failure
  bool truncated = false;

  const Element& current() const { return header.elements[element - 1]; }
  std::string where() const {
    if (element == 0) return "the body";
    return current().name + " " + std::to_string(records == 0 ? 0 : records - 1) + " of " +
           std::to_string(current().count);
  }
  bool fail_truncated() {
    if (!error) error = make_error(name, "truncated in " + where());
    truncated = true;
    return false;
  }
  bool fail(const std::string& problem) {
    if (!error) error = make_error(name, where() + " " + problem);
    return false;
  }

  // One value as raw bytes in the machine's order; false where the file ends.
  bool bytes(Type type, unsigned char (&out)[8]) {
    const std::size_t n = size_of(type);
    if (!in.read(out, n)) return fail_truncated();
    if ((header.format == Format::kBinaryBigEndian) == (std::endian::native == std::endian::little))
      std::reverse(out, out + n);
    return true;
  }
  bool ascii_token() { return in.token(token) || fail_truncated(); }

  bool read_double(Type type, double& out) {
    if (error) return false;
    if (header.format == Format::kAscii) {
      if (!ascii_token()) return false;
      char* end = nullptr;
      out = std::strtod(token.c_str(), &end);
      return (end && *end == '\0') || fail("has an unreadable value '" + token + "'");
    }
    unsigned char b[8];
    if (!bytes(type, b)) return false;
    switch (type) {
      case Type::kInt8:
        out = double(std::int8_t(b[0]));
        break;
      case Type::kUInt8:
        out = double(b[0]);
        break;
      case Type::kInt16:
        out = double(load<std::int16_t>(b));
        break;
      case Type::kUInt16:
        out = double(load<std::uint16_t>(b));
        break;
      case Type::kInt32:
        out = double(load<std::int32_t>(b));
        break;
      case Type::kUInt32:
        out = double(load<std::uint32_t>(b));
        break;
      case Type::kFloat32:
        out = double(load<float>(b));
        break;
      case Type::kFloat64:
        out = load<double>(b);
        break;
    }
    return true;
  }
};

Result<Reader> Reader::open(const std::filesystem::path& path) {
  auto state = std::make_unique<State>();
  const std::string& name = state->name = path.string();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return make_error(name, "no such file");
  if (!state->in.open(path)) return make_error(name, std::string("cannot be opened: ") + std::strerror(errno));
  InputFile& in = state->in;
  Header& header = state->header;
  std::string line;
  if (!in.line(line, kMaxHeaderBytes) || line != "ply") return make_error(name, "not a PLY file (no 'ply' magic line)");
  bool format = false;
  std::size_t header_bytes = line.size();
  for (int number = 2;; ++number) {
    if (header_bytes > kMaxHeaderBytes || !in.line(line, kMaxHeaderBytes))
      return make_error(name, "truncated or not a PLY file: no end_header line");
    header_bytes += line.size() + 1;
    std::vector<std::string> words;
    for (std::size_t at = 0; at < line.size();) {
      const std::size_t begin = line.find_first_not_of(" \t", at);
      if (begin == std::string::npos) break;
      const std::size_t end = std::min(line.find_first_of(" \t", begin), line.size());
      words.push_back(line.substr(begin, end - begin));
      at = end;
    }
    const std::string where = "header line " + std::to_string(number);
    if (words.empty()) continue;
    if (words[0] == "comment" || words[0] == "obj_info") {
      const std::size_t text = line.find_first_not_of(" \t", line.find(words[0]) + words[0].size());
      header.comments.push_back(text == std::string::npos ? std::string() : line.substr(text));
      continue;
    }
    if (words[0] == "end_header") break;
    if (words[0] == "format" && words.size() >= 2) {
      if (words[1] == "ascii")
        header.format = Format::kAscii;
      else if (words[1] == "binary_little_endian")
        header.format = Format::kBinaryLittleEndian;
      else if (words[1] == "binary_big_endian")
        header.format = Format::kBinaryBigEndian;
      else
        return make_error(name, where + ": unknown format '" + words[1] + "'");
      format = true;
    } else if (words[0] == "element" && words.size() == 3) {
      char* end = nullptr;
      const unsigned long long count = std::strtoull(words[2].c_str(), &end, 10);
      if (!end || *end != '\0' || words[2][0] == '-')
        return make_error(name, where + ": element '" + words[1] + "' has count '" + words[2] +
                                    "', expected a whole number of records, 0 or more");
      header.elements.push_back({words[1], count, {}});
    } else if (words[0] == "property" && !header.elements.empty()) {
      std::optional<Type> type, count_type = Type::kUInt8;
      Property p;
      if (words.size() == 5 && words[1] == "list") {
        p.list = true;
        count_type = parse_type(words[2]);
        type = parse_type(words[3]);
        p.name = words[4];
        if (!count_type || *count_type == Type::kFloat32 || *count_type == Type::kFloat64)
          return make_error(name, where + ": bad list count type '" + words[2] + "'");
      } else if (words.size() == 3) {
        type = parse_type(words[1]);
        p.name = words[2];
      }
      if (!type) return make_error(name, where + ": bad property '" + line + "'");
      p.type = *type;
      p.count_type = *count_type;
      header.elements.back().properties.push_back(std::move(p));
    } else {
      return make_error(name, where + ": unexpected '" + line + "'");
    }
  }
  if (!format) return make_error(name, "PLY header without a format line");
  return Reader(std::move(state));
}

Reader::Reader(std::unique_ptr<State> state) : state_(std::move(state)) {}
Reader::Reader(Reader&&) noexcept = default;
Reader& Reader::operator=(Reader&&) noexcept = default;
Reader::~Reader() = default;

const Header& Reader::header() const { return state_->header; }

const Element* Reader::next_element() {
  State& s = *state_;
  if (s.error) return nullptr;
  if (s.element > 0 && !skip_records()) return nullptr;
  if (s.element == s.header.elements.size()) return nullptr;
  ++s.element;
  s.records = 0;
  return &s.current();
}

bool Reader::skip_records() {
  if (state_->element == 0) return !state_->error;
  const Element& element = state_->current();
  while (next_record())
    for (const Property& p : element.properties)
      if (!skip(p)) return false;
  return !state_->error;
}

bool Reader::next_record() {
  State& s = *state_;
  if (s.error || s.element == 0 || s.records == s.current().count) return false;
  ++s.records;
  return true;
}

std::uint64_t Reader::record() const { return state_->records == 0 ? 0 : state_->records - 1; }

bool Reader::value(Type type, double& out) { return state_->read_double(type, out); }

bool Reader::value(Type type, float& out) {
  State& s = *state_;
  if (s.error) return false;
  if (s.header.format != Format::kAscii || type == Type::kFloat64) {
    double wide = 0.0;
    if (!s.read_double(type, wide)) return false;
    out = static_cast<float>(wide);
    return true;
  }
  // strtof, not strtod then a cast: rounding twice can land on the other float.
  if (!s.ascii_token()) return false;
  char* end = nullptr;
  out = std::strtof(s.token.c_str(), &end);
  return (end && *end == '\0') || s.fail("has an unreadable value '" + s.token + "'");
}

bool Reader::count(const Property& list, std::uint32_t& out) {
  State& s = *state_;
  double n = 0.0;
  if (!s.read_double(list.count_type, n)) return false;
  if (!(n >= 0.0) || n > double(UINT32_MAX)) return s.fail("has a negative or oversized list count");
  out = static_cast<std::uint32_t>(n);
  return true;
}

bool Reader::skip(const Property& property) {
  State& s = *state_;
  double ignored = 0.0;
  if (!property.list) return s.read_double(property.type, ignored);
  std::uint32_t n = 0;
  if (!count(property, n)) return false;
  for (std::uint32_t i = 0; i < n; ++i)
    if (!s.read_double(property.type, ignored)) return false;
  return true;
}

bool Reader::failed() const { return state_->error.has_value(); }
bool Reader::truncated() const { return state_->truncated; }
const Error& Reader::error() const { return *state_->error; }

}  // namespace ictinus::ply
