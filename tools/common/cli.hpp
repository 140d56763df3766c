// tools/common/cli.hpp: what every tool's and sample's command line shares (not
// part of the SDK's installed API):
//   - parse: --help, or one line naming the option and the problem, and the exit code;
//   - show_defaults: --help shows each option's default;
//   - finite_range: a numeric option's range, NaN and infinity refused (CLI11's
//     Range lets them through);
//   - add_source_frame: --up and --units of a mesh input;
//   - check_output: an output path is refused before any work when its folder is
//     missing or it names an input, whatever the spelling of the two paths.
#pragma once

#include <ictinus/core/frame.hpp>
#include <ictinus/core/output_file.hpp>

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <initializer_list>
#include <optional>
#include <sstream>
#include <string>

namespace ictinus::cli {

// Parses the command line. Nothing when the run goes on; else the exit code: 0
// after --help, or 1 after one line on stderr naming the option and the problem
// ("ictinus-pack: --lods: Value 0 not in range 1 to 16 (try --help)").
inline std::optional<int> parse(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, of the app or a subcommand
    std::fprintf(stderr, "%s: %s (try --help)\n", app.get_name().c_str(), e.what());
    return 1;
  }
  return std::nullopt;
}

// Every option added to `app` (and its subcommands made after this) from here on
// shows its default in --help.
inline void show_defaults(CLI::App& app) { app.option_defaults()->always_capture_default(); }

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

// --up and --units, into `frame` (core/frame.hpp); `whose` starts their help
// ("the input's", "a mesh input's"). Unset, `frame` stays as it is.
inline void add_source_frame(CLI::App& app, SourceFrame& frame, const std::string& whose) {
  app.add_option_function<std::string>(
         "--up", [&frame](const std::string& up) { frame.up = *parse_axis(up); },
         whose + " up axis: x, y, z, -x, -y or -z (glTF is +y by its specification); loaded +y up")
      ->check(CLI::IsMember({"x", "y", "z", "-x", "-y", "-z", "+x", "+y", "+z"}))
      ->default_str(std::string(to_string(frame.up)));
  app.add_option_function<std::string>(
         "--units", [&frame](const std::string& units) { frame.meters_per_unit = *parse_units(units); },
         whose + " unit: m, dm, cm, mm, in, ft, or metres per unit as a number; loaded in metres")
      ->check(
          CLI::Validator([](std::string& u) { return parse_units(u) ? std::string() : u + " is not a unit"; }, "UNIT"))
      ->default_str(frame.meters_per_unit == 1.0 ? "m" : std::to_string(frame.meters_per_unit));
}

// Why `output` (given as `option`) cannot be written, or nothing: its folder does
// not exist, it is a folder, or it is one of `inputs` (links and "..", too).
inline std::optional<std::string> check_output(const std::string& option, const std::filesystem::path& output,
                                               std::initializer_list<std::filesystem::path> inputs) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path folder = output.parent_path().empty() ? fs::path(".") : output.parent_path();
  if (!fs::is_directory(folder, ec))
    return option + " " + output.string() + ": the folder " + folder.string() + " does not exist";
  if (fs::is_directory(output, ec)) return option + " " + output.string() + ": is a folder";
  for (const fs::path& input : inputs)
    if (same_file(input, output))
      return option + " " + output.string() + ": is the input " + input.string() + "; it would be overwritten";
  return std::nullopt;
}

// Why the folder `output` (given as `option`; created, or reused when there) cannot
// be written, or nothing: its parent does not exist, it is a file, or it is one of
// `inputs`.
inline std::optional<std::string> check_output_folder(const std::string& option, const std::filesystem::path& output,
                                                      std::initializer_list<std::filesystem::path> inputs) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path absolute = fs::absolute(output, ec).lexically_normal();
  const fs::path parent = absolute.has_relative_path() ? absolute.parent_path() : absolute;
  if (!fs::is_directory(parent, ec))
    return option + " " + output.string() + ": the folder " + parent.string() + " does not exist";
  if (fs::exists(output, ec) && !fs::is_directory(output, ec)) return option + " " + output.string() + ": is a file";
  for (const fs::path& input : inputs)
    if (same_file(input, output)) return option + " " + output.string() + ": is the input " + input.string();
  return std::nullopt;
}

}  // namespace ictinus::cli
