// ictinus/core/memory.hpp: the process's peak resident memory, the one figure
// every preprocess reports (BuildReport, the out-of-core pack, ictinus-pack's
// --report "peak_memory_bytes"). Header-only; Linux reads /proc, elsewhere
// getrusage's maximum resident set.
#pragma once

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>

#include <sys/resource.h>

namespace ictinus {

// VmHWM of /proc/self/status (the high-water mark of the resident set), else
// getrusage's ru_maxrss; 0 where neither answers. Bytes.
inline std::uint64_t peak_resident_bytes() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::strtoull(line.c_str() + 6, nullptr, 10) * 1024;
  rusage usage{};
  if (::getrusage(RUSAGE_SELF, &usage) == 0) return std::uint64_t(usage.ru_maxrss) * 1024;
  return 0;
}

}  // namespace ictinus
