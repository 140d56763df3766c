// ictinus/core/output_file.hpp: outputs that appear whole or not at all.
//
// Every file the SDK, its tools and its samples write (packages, texture
// packages, sky sidecars and videos, reports, captures, cache folders) goes
// through OutputFile: it is written under a temporary name beside its final path,
// and renamed over that path once complete.
//   - Beside: the rename stays on one filesystem, so it is atomic.
//   - The temporary name keeps the extension ("scan.ipb" is written as
//     "scan.tmp-4242.ipb", "day.mp4" as "day.tmp-4242.mp4"), since writers such
//     as OpenCV's pick the format from it.
//   - A write that fails, or is killed, never leaves a partial file under the
//     final name and never destroys the file that was there before.
//   - Temporaries a killed process left behind (its process id no longer runs)
//     are removed by the next OutputFile for the same path.
//
// ScratchDirectory is a work folder (the out-of-core packer's spill files):
// removed on every way out, and its stale siblings of dead processes with it.
#pragma once

#include <ictinus/core/result.hpp>

#include <signal.h>
#include <unistd.h>
#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>

namespace ictinus {

namespace output_detail {

inline bool process_runs(long pid) { return ::kill(pid_t(pid), 0) == 0 || errno == EPERM; }

// The process id in `middle` ("4242", or "4242-7" with a serial), or -1.
inline long pid_of(std::string_view middle) {
  const std::size_t digits = middle.find_first_not_of("0123456789");
  const std::string_view pid = middle.substr(0, digits);
  if (pid.empty() || pid.size() > 9) return -1;
  if (digits != std::string_view::npos) {
    const std::string_view serial = middle.substr(digits);
    if (serial.size() < 2 || serial[0] != '-' || serial.find_first_not_of("0123456789", 1) != std::string_view::npos)
      return -1;
  }
  return std::strtol(std::string(pid).c_str(), nullptr, 10);
}

}  // namespace output_detail

// Whether `a` and `b` are one existing file, whatever the spelling of their paths
// (relative, "./", "..", links): an output that is an input is refused with it.
inline bool same_file(const std::filesystem::path& a, const std::filesystem::path& b) {
  std::error_code ec;
  return std::filesystem::equivalent(a, b, ec) && !ec;
}

// `path` with ".tmp-<tag>" before its extension: "dir/scan.tmp-4242.ipb".
inline std::filesystem::path temporary_path(const std::filesystem::path& path, const std::string& tag) {
  return path.parent_path() / (path.stem().string() + ".tmp-" + tag + path.extension().string());
}

// Removes the temporaries of `path` (files or folders named as temporary_path
// names them) whose process no longer runs. Returns how many were removed.
inline std::size_t remove_stale_temporaries(const std::filesystem::path& path) {
  const std::string prefix = path.stem().string() + ".tmp-", suffix = path.extension().string();
  const std::filesystem::path folder = path.parent_path().empty() ? "." : path.parent_path();
  std::error_code ec;
  std::size_t removed = 0;
  for (std::filesystem::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= prefix.size() + suffix.size() || !name.starts_with(prefix) || !name.ends_with(suffix)) continue;
    const long pid = output_detail::pid_of(
        std::string_view(name).substr(prefix.size(), name.size() - prefix.size() - suffix.size()));
    if (pid <= 0 || pid == ::getpid() || output_detail::process_runs(pid)) continue;
    std::error_code ignored;
    removed += std::filesystem::remove_all(it->path(), ignored) > 0;
  }
  return removed;
}

class OutputFile {
 public:
  // Removes stale temporaries of `path`; writes nothing yet.
  explicit OutputFile(std::filesystem::path path)
      : path_(std::move(path)), temporary_(temporary_path(path_, std::to_string(::getpid()) + serial())) {
    remove_stale_temporaries(path_);
  }
  ~OutputFile() { discard(); }
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  // Where the file is complete.
  const std::filesystem::path& path() const { return path_; }
  // Where to write it (a file or a folder).
  const std::filesystem::path& temporary() const { return temporary_; }

  // Renames the complete temporary over path(). Errors name path().
  Result<void> commit() {
    std::error_code ec;
    std::filesystem::rename(temporary_, path_, ec);
    if (ec) {
      discard();
      return make_error(path_.string(), "cannot be written: " + ec.message());
    }
    committed_ = true;
    return {};
  }

  // Removes the temporary (the destructor does, unless committed).
  void discard() {
    if (committed_) return;
    std::error_code ignored;
    std::filesystem::remove_all(temporary_, ignored);
  }

  // `error` with the temporary's name replaced by path(): the user named path().
  Error about_path(Error error) const {
    const std::string from = temporary_.string(), to = path_.string();
    for (std::size_t at = 0; (at = error.message.find(from, at)) != std::string::npos; at += to.size())
      error.message.replace(at, from.size(), to);
    return error;
  }

 private:
  // Distinguishes two outputs of one process with the same final path.
  static std::string serial() {
    static std::atomic<int> next{0};
    const int n = next++;
    return n == 0 ? std::string() : "-" + std::to_string(n);
  }

  std::filesystem::path path_, temporary_;
  bool committed_ = false;
};

// Writes `bytes` to `path` as one complete file (through an OutputFile).
inline Result<void> write_file(const std::filesystem::path& path, std::string_view bytes) {
  OutputFile out(path);
  {
    std::ofstream stream(out.temporary(), std::ios::binary | std::ios::trunc);
    if (!stream) return make_error(path.string(), "cannot be written (does the folder exist?)");
    stream.write(bytes.data(), std::streamsize(bytes.size()));
    stream.flush();
    if (!stream) return make_error(path.string(), "write failed (is the disk full?)");
  }
  return out.commit();
}

// A work folder `parent/<name>.tmp-<pid>-<serial>`, created now, removed with
// everything in it on every way out; stale ones of dead processes are removed
// when the next one is made.
class ScratchDirectory {
 public:
  static Result<ScratchDirectory> create(const std::filesystem::path& parent, const std::string& name) {
    remove_stale_temporaries(parent / name);
    static std::atomic<int> next{0};
    ScratchDirectory scratch(temporary_path(parent / name, std::to_string(::getpid()) + "-" + std::to_string(next++)));
    std::error_code ec;
    std::filesystem::create_directories(scratch.path_, ec);
    if (ec) return make_error(scratch.path_.string(), "cannot create the work folder: " + ec.message());
    return scratch;
  }
  ScratchDirectory(ScratchDirectory&& other) noexcept : path_(std::exchange(other.path_, {})) {}
  ScratchDirectory& operator=(ScratchDirectory&&) = delete;
  ~ScratchDirectory() {
    std::error_code ignored;
    if (!path_.empty()) std::filesystem::remove_all(path_, ignored);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  explicit ScratchDirectory(std::filesystem::path path) : path_(std::move(path)) {}
  std::filesystem::path path_;
};

}  // namespace ictinus
