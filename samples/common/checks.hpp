// samples/common/checks.hpp: what the samples share beyond the frame loop: a
// streamed run's failed loads, each reported once and reflected in the exit code.
// (A numeric option's range is cli::finite_range, tools/common/cli.hpp.)
#pragma once

#include <ictinus/core/result.hpp>

#include <cstdio>
#include <span>
#include <string>
#include <string_view>

namespace ictinus::samples {

// Prints the failures from index `printed` on ("<program>: error: <file>: chunk 17
// (cluster 3, LOD 1, fine vertices): checksum mismatch") and moves `printed` past them.
inline void report_load_failures(std::string_view program, std::span<const Error> failures, std::size_t& printed) {
  for (; printed < failures.size(); ++printed)
    std::fprintf(stderr, "%.*s: error: %s\n", int(program.size()), program.data(), failures[printed].message.c_str());
}

// The exit code of a streamed run: `rc`, else 1 when any buffer failed to load
// (the frames drew coarser there: the package is damaged, and the run says so).
inline int streamed_exit_code(std::string_view program, int rc, std::size_t failures) {
  if (rc != 0 || failures == 0) return rc;
  std::fprintf(stderr,
               "%.*s: %zu buffers failed to load and were drawn coarser: the package is damaged (check it with "
               "ictinus-inspect --verify)\n",
               int(program.size()), program.data(), failures);
  return 1;
}

}  // namespace ictinus::samples
