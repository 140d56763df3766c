// samples/common/cache.hpp: where samples keep what they generate once (a default
// sky, a packed default scene): $XDG_CACHE_HOME/ictinus, else ~/.cache/ictinus, else
// the system's temporary folder.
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

}  // namespace ictinus::samples
