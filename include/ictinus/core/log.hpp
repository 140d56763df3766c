// ictinus/core/log.hpp: logging and progress through callbacks the caller owns.
//
// The SDK has no global logger. A long operation takes a `const Reporter&`; a
// default-constructed Reporter discards everything, and `Reporter::stderr_reporter()`
// prints warnings and errors to stderr (what samples and tools use).
#pragma once

#include <cstdio>
#include <string>

#include <unistd.h>
#include <functional>
#include <string_view>

namespace ictinus {

enum class LogLevel { kDebug, kInfo, kWarning, kError };

inline const char* to_string(LogLevel level) {
  switch (level) {
    case LogLevel::kDebug:
      return "debug";
    case LogLevel::kInfo:
      return "info";
    case LogLevel::kWarning:
      return "warning";
    case LogLevel::kError:
      return "error";
  }
  return "?";
}

// `stage` names the step ("welding vertices"); `fraction` is in [0, 1] and never
// decreases within a stage.
using ProgressCallback = std::function<void(std::string_view stage, float fraction)>;
using LogCallback = std::function<void(LogLevel level, std::string_view message)>;

struct Reporter {
  LogCallback log;            // may be empty: messages are dropped
  ProgressCallback progress;  // may be empty: progress is not reported

  void message(LogLevel level, std::string_view text) const {
    if (log) log(level, text);
  }
  void warn(std::string_view text) const { message(LogLevel::kWarning, text); }
  void info(std::string_view text) const { message(LogLevel::kInfo, text); }
  void report(std::string_view stage, float fraction) const {
    if (progress) progress(stage, fraction);
  }

  // Prints messages at `min_level` and above to stderr, one line each; with
  // `progress`, also a progress bar: on a terminal one line redrawn in place (stages
  // may alternate) that ends when a stage reaches 100%; otherwise one line per stage
  // and tenth, so logs stay short.
  static Reporter stderr_reporter(LogLevel min_level = LogLevel::kWarning, bool progress = false) {
    Reporter r;
    r.log = [min_level](LogLevel level, std::string_view text) {
      if (level < min_level) return;
      std::fprintf(stderr, "%s: %.*s\n", to_string(level), static_cast<int>(text.size()), text.data());
    };
    if (progress) {
      const bool terminal = isatty(fileno(stderr)) != 0;
      r.progress = [terminal, last_stage = std::string(), last_step = -1](std::string_view stage,
                                                                          float fraction) mutable {
        const int step = static_cast<int>(fraction * (terminal ? 100.0f : 10.0f));
        if (stage == last_stage && step == last_step) return;
        last_stage = std::string(stage);
        last_step = step;
        const int filled = static_cast<int>(fraction * 30.0f + 0.5f);
        std::fprintf(stderr, "%s%-28.*s [%.*s%*s] %3d%%%s", terminal ? "\r" : "", static_cast<int>(stage.size()),
                     stage.data(), filled, "==============================", 30 - filled, "",
                     static_cast<int>(fraction * 100.0f + 0.5f), terminal && step < 100 ? "" : "\n");
        std::fflush(stderr);
      };
    }
    return r;
  }
};

}  // namespace ictinus
