// The OBJ parser of ictinus/core/obj.hpp.
#include <ictinus/core/obj.hpp>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>

namespace ictinus::obj {

namespace {

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

// The next blank-separated token of `rest`, consumed from it; empty at its end.
std::string_view next_token(std::string_view& rest) {
  std::size_t begin = 0;
  while (begin < rest.size() && is_blank(rest[begin])) ++begin;
  std::size_t end = begin;
  while (end < rest.size() && !is_blank(rest[end])) ++end;
  const std::string_view token = rest.substr(begin, end - begin);
  rest.remove_prefix(end);
  return token;
}

// What is wrong with `token` as a finite number, or nothing (then `out` holds it).
const char* parse_number(std::string_view token, double& out) {
  if (!token.empty() && token[0] == '+') token.remove_prefix(1);
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), out);
  if (ec == std::errc::result_out_of_range) return "is out of range";
  if (ec != std::errc() || end != token.data() + token.size()) return "is not a number";
  if (!std::isfinite(out)) return "is not a finite number";
  return nullptr;
}

}  // namespace

struct Reader::State {
  std::string name;
  std::ifstream in;
  std::string line, continued;
  std::uint64_t line_number = 0, record_line = 0;
  std::uint64_t vertices = 0, texcoords = 0, normals = 0, faces = 0;
  std::optional<Error> error;

  bool fail(std::string_view text, const std::string& problem) {
    std::string shown(text.substr(0, 60));
    if (text.size() > 60) shown += "...";
    error = make_error(name, "line " + std::to_string(record_line) + ": " + shown + ": " + problem);
    return false;
  }

  // The next logical line (continuations joined, comment removed) into `line`.
  bool read_line() {
    line.clear();
    while (std::getline(in, continued)) {
      ++line_number;
      if (line.empty()) record_line = line_number;
      if (!continued.empty() && continued.back() == '\r') continued.pop_back();
      if (!continued.empty() && continued.back() == '\\') {
        continued.back() = ' ';
        line += continued;
        continue;
      }
      line += continued;
      return true;
    }
    if (in.bad()) {
      error = make_error(name, "read failed after line " + std::to_string(line_number) + ": " + std::strerror(errno));
      return false;
    }
    return !line.empty();  // a continuation on the last line
  }

  // "f" corners: v, v/vt, v//vn or v/vt/vn, each index 1-based or negative (relative).
  bool parse_corner(std::string_view text, std::string_view token, std::size_t at, Corner& corner) {
    std::int64_t* slots[3] = {&corner.vertex, &corner.texcoord, &corner.normal};
    const std::uint64_t counts[3] = {vertices, texcoords, normals};
    static constexpr const char* kWhat[3] = {"vertex", "texture coordinate", "normal"};
    const std::string place = "corner " + std::to_string(at + 1) + " '" + std::string(token) + "'";
    std::string_view rest = token;
    for (int slot = 0; slot < 3; ++slot) {
      const std::size_t slash = rest.find('/');
      const std::string_view part = rest.substr(0, slash);
      if (part.empty()) {
        if (slot == 0) return fail(text, place + ": no vertex index");
      } else {
        std::int64_t index = 0;
        const auto [end, ec] = std::from_chars(part.data(), part.data() + part.size(), index);
        if (ec != std::errc() || end != part.data() + part.size())
          return fail(text, place + ": '" + std::string(part) + "' is not an index");
        if (index == 0) return fail(text, place + ": index 0 (OBJ counts from 1)");
        const std::int64_t resolved = index > 0 ? index - 1 : std::int64_t(counts[slot]) + index;
        if (resolved < 0 || std::uint64_t(resolved) >= counts[slot])
          return fail(text, place + ": refers to " + kWhat[slot] + " " + std::string(part) + ", and " +
                                std::to_string(counts[slot]) + " are defined so far");
        *slots[slot] = resolved;
      }
      if (slash == std::string_view::npos) return true;
      rest.remove_prefix(slash + 1);
      if (slot == 2) return fail(text, place + ": more than v/vt/vn");
    }
    return true;
  }
};

Result<Reader> Reader::open(const std::filesystem::path& path) {
  auto state = std::make_unique<State>();
  state->name = path.string();
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return make_error(state->name, "is a folder, not an OBJ file");
  state->in.open(path, std::ios::binary);
  if (!state->in) return make_error(state->name, std::string("cannot open: ") + std::strerror(errno));
  return Reader(std::move(state));
}

Reader::Reader(std::unique_ptr<State> state) : state_(std::move(state)) {}
Reader::Reader(Reader&&) noexcept = default;
Reader& Reader::operator=(Reader&&) noexcept = default;
Reader::~Reader() = default;

bool Reader::next(Record& out) {
  State& s = *state_;
  if (s.error) return false;
  while (s.read_line()) {
    std::string_view text = s.line;
    if (const std::size_t hash = text.find('#'); hash != std::string_view::npos) text = text.substr(0, hash);
    while (!text.empty() && is_blank(text.front())) text.remove_prefix(1);
    while (!text.empty() && is_blank(text.back())) text.remove_suffix(1);
    std::string_view rest = text;
    const std::string_view keyword = next_token(rest);
    if (keyword == "v" || keyword == "vt" || keyword == "vn") {
      out.kind = keyword == "v" ? Kind::kVertex : keyword == "vt" ? Kind::kTexcoord : Kind::kNormal;
      int n = 0;
      for (std::string_view token = next_token(rest); !token.empty(); token = next_token(rest)) {
        if (n == 7) return s.fail(text, "more than 7 numbers");
        if (const char* problem = parse_number(token, out.value[std::size_t(n)]))
          return s.fail(text, "value " + std::to_string(n + 1) + " '" + std::string(token) + "' " + problem);
        ++n;
      }
      const auto [least, most] = out.kind == Kind::kVertex     ? std::pair(3, 7)
                                 : out.kind == Kind::kTexcoord ? std::pair(1, 3)
                                                               : std::pair(3, 3);
      if (n < least || n > most)
        return s.fail(text, std::to_string(n) + " numbers, expected " + std::to_string(least) +
                                (least == most ? "" : " to " + std::to_string(most)));
      if (out.kind == Kind::kVertex && n == 5) return s.fail(text, "5 numbers: expected x y z [w] or x y z r g b [a]");
      if (out.kind == Kind::kTexcoord) {
        if (n == 1) out.value[1] = 0.0;
        n = 2;
      }
      if (out.kind == Kind::kVertex && n == 4) n = 3;
      out.values = n;
      ++(out.kind == Kind::kVertex ? s.vertices : out.kind == Kind::kTexcoord ? s.texcoords : s.normals);
      return true;
    }
    if (keyword == "f" || keyword == "fo") {
      out.kind = Kind::kFace;
      out.values = 0;
      out.corners.clear();
      for (std::string_view token = next_token(rest); !token.empty(); token = next_token(rest)) {
        Corner corner;
        if (!s.parse_corner(text, token, out.corners.size(), corner)) return false;
        out.corners.push_back(corner);
      }
      if (out.corners.size() < 3)
        return s.fail(text, "a face needs 3 or more corners, it has " + std::to_string(out.corners.size()));
      ++s.faces;
      return true;
    }
    // Everything else (blank lines, comments, g o s usemtl mtllib l p vp and
    // free-form geometry) is not part of a polygon mesh.
  }
  return false;
}

std::uint64_t Reader::line() const { return state_->record_line; }
std::uint64_t Reader::vertices() const { return state_->vertices; }
std::uint64_t Reader::texcoords() const { return state_->texcoords; }
std::uint64_t Reader::normals() const { return state_->normals; }
std::uint64_t Reader::faces() const { return state_->faces; }
bool Reader::failed() const { return state_->error.has_value(); }
const Error& Reader::error() const { return *state_->error; }

}  // namespace ictinus::obj
