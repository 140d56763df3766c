// pipeline (internal): the spill files of the out-of-core plan. The plan never
// holds a table over the whole scan: what would be one (a vertex's position, its
// welded id, the cells that use it) goes through bucketed files instead. Records
// are pushed into numbered buckets of one file (by vertex-id range, by triangle
// range, by hash or by cell) and each bucket is read back alone, in the order its
// records were pushed: a distribution sort whose buckets are sized to fit the
// memory budget. External-memory mesh processing in the manner of Lindstrom's
// out-of-core simplification and Isenburg's streaming meshes, without their
// assumptions on the file's order.
#pragma once

#include <ictinus/core/result.hpp>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <type_traits>
#include <vector>

namespace ictinus::pipeline::spill {

// A temporary file of plain records, written and read in big buffered pieces. It is
// removed when closed.
class File {
 public:
  File() = default;
  File(const File&) = delete;
  File& operator=(const File&) = delete;
  ~File() { close(); }

  Result<void> open(std::filesystem::path path) {
    close();
    path_ = std::move(path);
    file_ = std::fopen(path_.c_str(), "w+b");
    if (!file_) return make_error(path_.string(), "cannot be written");
    std::setvbuf(file_, nullptr, _IOFBF, 1 << 20);
    return {};
  }
  void close() {
    if (!file_) return;
    std::fclose(file_);
    file_ = nullptr;
    std::error_code ignored;
    std::filesystem::remove(path_, ignored);
  }
  // Appends at the end (after any reading).
  template <class T>
  Result<void> append(const T* records, std::size_t count) {
    static_assert(std::is_trivially_copyable_v<T>);
    if (reading_ && ::fseeko(file_, off_t(size_), SEEK_SET) != 0) return failed("cannot be written (disk full?)");
    reading_ = false;
    if (std::fwrite(records, sizeof(T), count, file_) != count) return failed("cannot be written (disk full?)");
    size_ += count * sizeof(T);
    return {};
  }
  // Reads `count` records from byte `offset`.
  template <class T>
  Result<void> read(std::uint64_t offset, T* records, std::size_t count) {
    static_assert(std::is_trivially_copyable_v<T>);
    if (!reading_ && std::fflush(file_) != 0) return failed("cannot be written (disk full?)");
    reading_ = true;
    if (::fseeko(file_, off_t(offset), SEEK_SET) != 0 || std::fread(records, sizeof(T), count, file_) != count)
      return failed("cannot be read back");
    return {};
  }
  std::uint64_t size() const { return size_; }

 private:
  Error failed(const char* problem) const { return make_error(path_.string(), problem); }

  std::filesystem::path path_;
  std::FILE* file_ = nullptr;
  std::uint64_t size_ = 0;
  bool reading_ = false;
};

// Records of type T in numbered buckets of one file. A bucket's pushes are buffered
// and written as a chunk when `chunk` of them are pending, so memory is
// buckets * chunk records; flush() writes the rest, then buckets can be read.
template <class T>
class Buckets {
  static_assert(std::is_trivially_copyable_v<T>);

 public:
  Result<void> open(std::filesystem::path path, std::size_t chunk) {
    chunk_ = chunk;
    return file_.open(std::move(path));
  }
  void close() { file_.close(); }

  Result<void> push(std::size_t bucket, const T& record) {
    if (bucket >= pending_.size()) {
      pending_.resize(bucket + 1);
      chunks_.resize(bucket + 1);
      sizes_.resize(bucket + 1, 0);
    }
    std::vector<T>& p = pending_[bucket];
    if (p.empty()) p.reserve(chunk_);
    p.push_back(record);
    ++sizes_[bucket];
    return p.size() >= chunk_ ? write(bucket) : Result<void>{};
  }
  Result<void> flush() {
    for (std::size_t b = 0; b < pending_.size(); ++b)
      if (auto r = write(b); !r) return r;
    return {};
  }

  std::size_t buckets() const { return sizes_.size(); }
  std::uint64_t size(std::size_t bucket) const { return bucket < sizes_.size() ? sizes_[bucket] : 0; }
  std::uint64_t bytes() const { return file_.size(); }

  // A bucket's records, in the order they were pushed, through body(const T&).
  template <class Body>
  Result<void> for_each(std::size_t bucket, Body&& body) {
    if (bucket >= chunks_.size()) return {};
    std::vector<T> records;
    for (const Chunk& c : chunks_[bucket]) {
      records.resize(c.records);
      if (auto r = file_.read(c.offset, records.data(), records.size()); !r) return r;
      for (const T& record : records) body(record);
    }
    return {};
  }
  Result<void> read(std::size_t bucket, std::vector<T>& out) {
    out.clear();
    out.reserve(std::size_t(size(bucket)));
    return for_each(bucket, [&](const T& record) { out.push_back(record); });
  }

 private:
  struct Chunk {
    std::uint64_t offset;
    std::uint32_t records;
  };
  Result<void> write(std::size_t bucket) {
    std::vector<T>& p = pending_[bucket];
    if (p.empty()) return {};
    chunks_[bucket].push_back({file_.size(), std::uint32_t(p.size())});
    auto written = file_.append(p.data(), p.size());
    p.clear();
    return written;
  }

  File file_;
  std::size_t chunk_ = 4096;
  std::vector<std::vector<T>> pending_;
  std::vector<std::vector<Chunk>> chunks_;
  std::vector<std::uint64_t> sizes_;
};

}  // namespace ictinus::pipeline::spill
