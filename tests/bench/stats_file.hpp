// Reading a sample's --stats file in the benchmark tools (docs/file_formats.md).
#pragma once

#include <ictinus/core/result.hpp>

#include <nlohmann/json.hpp>

#include <fstream>
#include <string>

namespace ictinus::bench {

// The parsed file; an error when it is unreadable or has no "frames" and "summary".
inline Result<nlohmann::json> read_stats(const std::string& path) {
  std::ifstream in(path);
  if (!in) return make_error(path, "cannot read");
  nlohmann::json stats = nlohmann::json::parse(in, nullptr, false);
  if (stats.is_discarded() || !stats.contains("frames") || !stats.contains("summary"))
    return make_error(path, "not a stats file");
  return stats;
}

}  // namespace ictinus::bench
