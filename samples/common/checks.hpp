// samples/common/checks.hpp: what the samples share beyond the frame loop: a
// numeric option's range (NaN and infinity refused, which CLI11's Range lets
// through), and a streamed run's failed loads, each reported once and reflected
// in the exit code.
#pragma once

#include <ictinus/core/result.hpp>

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <span>
#include <sstream>
#include <string>
#include <string_view>

namespace ictinus::samples {

// A finite number in [lo, hi]: "--io-latency: nan is not a number in [0, 1e+07]".
inline CLI::Validator finite_range(double lo, double hi) {
  std::ostringstream range;
  range << "[" << lo << ", " << hi << "]";
  return CLI::Validator(
      [lo, hi, bounds = range.str()](std::string& input) -> std::string {
        double value = 0.0;
        if (!CLI::detail::lexical_cast(input, value) || !std::isfinite(value) || value < lo || value > hi)
          return input + " is not a number in " + bounds;
        return {};
      },
      "NUMBER in " + range.str());
}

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
  std::fprintf(stderr, "%.*s: %zu buffers failed to load and were drawn coarser: the package is damaged (check it with "
               "ictinus-inspect --verify)\n", int(program.size()), program.data(), failures);
  return 1;
}

}  // namespace ictinus::samples
