// samples/common/cache.hpp: where samples keep what they generate once (a default
// sky, a packed default scene): $XDG_CACHE_HOME/ictinus, else ~/.cache/ictinus, else
// the system's temporary folder; and where they find the real test data
// (scripts/setup.sh fetches it): $ICTINUS_DATA_DIR, else the source tree's .cache/data.
#pragma once

#include <cstdlib>
#include <filesystem>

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

}  // namespace ictinus::samples
