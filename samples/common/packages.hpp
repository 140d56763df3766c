// samples/common/packages.hpp: the progressive buffers a sample draws, from its
// input: a package (.ipb) as it is, or a mesh packed once by pipeline::pack_scene
// into the cache and reused. Header-only: a sample that includes it links
// ictinus::pipeline (and streaming_bake to read packages).
#pragma once

#include <cache.hpp>

#include <ictinus/core/log.hpp>
#include <ictinus/core/result.hpp>
#include <ictinus/pipeline/pack_scene.hpp>
#include <ictinus/streaming/package.hpp>

#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <system_error>

namespace ictinus::samples {

// `input` itself when it is a package (.ipb); else `input` packed with `options`
// into cache_root()/packages, once: the file is named by the input's stem,
// `variant` (what the options change, e.g. "c2048_textured") and a hash of the
// input's absolute path, size and time, and reused for as long as it opens.
// Progress of a pack goes to stderr. Errors: pack_scene's.
inline Result<std::filesystem::path> package_of(const std::filesystem::path& input,
                                                const pipeline::PackOptions& options, const std::string& variant) {
  if (input.extension() == ".ipb") return input;
  if (!std::filesystem::exists(input)) return make_error(input.string(), "no such file");
  std::error_code ec;
  const auto absolute = std::filesystem::absolute(input, ec);
  const auto size = std::filesystem::file_size(input, ec);
  const auto time = std::filesystem::last_write_time(input, ec).time_since_epoch().count();
  if (ec) return make_error(input.string(), "cannot read: " + ec.message());
  const std::size_t key = std::hash<std::string>{}(
      absolute.string() + "|" + std::to_string(size) + "|" + std::to_string(time) + "|" + variant + "|" +
      std::string(to_string(options.frame.up)) + "|" + std::to_string(options.frame.meters_per_unit));
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016zx", key);
  const std::filesystem::path folder = cache_root() / "packages";
  const std::filesystem::path package = folder / (input.stem().string() + "_" + variant + "_" + hex + ".ipb");
  if (std::filesystem::exists(package) && streaming::Package::open(package)) return package;
  std::filesystem::create_directories(folder, ec);
  if (ec) return make_error(folder.string(), "cannot create the cache folder: " + ec.message());
  auto packed = pipeline::pack_scene(input, package, options, Reporter::stderr_reporter(LogLevel::kWarning, true));
  if (!packed) return packed.error();
  return package;
}

}  // namespace ictinus::samples
