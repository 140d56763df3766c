// samples/common/cache.hpp: where samples keep what they generate once (a default
// sky, a packed default scene): $XDG_CACHE_HOME/ictinus, else ~/.cache/ictinus, else
// the system's temporary folder; and where they find the real test data
// (scripts/setup.sh fetches it): $ICTINUS_DATA_DIR, else the source tree's .cache/data;
// and how they make such a folder once, whole.
#pragma once

#include <ictinus/core/output_file.hpp>
#include <ictinus/core/result.hpp>

#include <cstdlib>
#include <filesystem>
#include <system_error>

namespace ictinus::samples {

inline std::filesystem::path cache_root() {
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  const char* home = std::getenv("HOME");
  const std::filesystem::path base = xdg && *xdg     ? std::filesystem::path(xdg)
                                     : home && *home ? std::filesystem::path(home) / ".cache"
                                                     : std::filesystem::temp_directory_path();
  return base / "ictinus";
}

inline std::filesystem::path data_root() {
  const char* env = std::getenv("ICTINUS_DATA_DIR");
  return env && *env ? std::filesystem::path(env) : std::filesystem::path(ICTINUS_SAMPLES_DATA_DIR);
}

// Makes `folder` by calling make(scratch) on a temporary folder beside it
// (core/output_file.hpp), then renaming that into place: over an outdated or
// damaged folder, but not over a sound one another run made meanwhile
// (`sound(folder)` says which). A failed or killed make leaves nothing.
template <class Sound, class Make>
Result<void> build_once(const std::filesystem::path& folder, Sound&& sound, Make&& make) {
  OutputFile scratch(folder);
  std::error_code ec;
  std::filesystem::create_directories(scratch.temporary(), ec);
  if (ec) return make_error(scratch.temporary().string(), "cannot create the cache folder: " + ec.message());
  if (auto made = make(scratch.temporary()); !made) return made.error();
  if (sound(folder)) return {};  // another run got there first
  std::filesystem::remove_all(folder, ec);
  return scratch.commit();
}

}  // namespace ictinus::samples
