// ictinus-sky: the video sky's preprocess and CPU reference decoder, a thin main
// over videosky's API (the talk's "Video Skybox" slides).
//
//   ictinus-sky generate -o DIR [--frames N] [--size S] [--latitude D] [--date YYYY-MM-DD]
//   ictinus-sky encode FRAME... -o SKY.isky [--codec h264|mpeg4] [--layout latlong|angular] [--size S]
//                      [--report r.json]
//   ictinus-sky decode SKY.isky --time T -o OUT.exr [--no-flow] [--layout latlong|paraboloid]
//
// On bad input it prints one line naming the input and the problem and exits 1.
#include <ictinus/core/image_io.hpp>
#include <ictinus/core/output_file.hpp>
#include <ictinus/videosky/preprocess.hpp>
#include <ictinus/videosky/sky_model.hpp>

#include <CLI/CLI.hpp>
#include <cli.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace {

using namespace ictinus;
using namespace ictinus::videosky;

int fail(const std::string& message) {
  std::fprintf(stderr, "ictinus-sky: %s\n", message.c_str());
  return 1;
}

const char* kDescription =
    "HDR video sky (Sander & Mitchell's Parthenon demo, SIGGRAPH 2006 talk, \"Video Skybox\").\n"
    "\n"
    "  generate  a synthetic HDR day: Preetham et al. 1999 clear sky, the sun's path for a latitude\n"
    "            and date (solar time), a sun disk through the atmosphere and fBm clouds advected by\n"
    "            the wind; latlong half-float EXR frames DIR/frame_0000.exr ...\n"
    "  encode    frames -> paraboloid map of the upper hemisphere -> per-frame SH and sun ->\n"
    "            range reduction (frame / SH, log-encoded to 8 bits) -> H.264 (or MPEG-4 Part 2)\n"
    "            video SKY.mp4 + sidecar SKY.isky (SH, sun, log range, 16x16 half-float optic flow)\n"
    "  decode    the HDR sky at time T (in frames; fractional T: flow-warped interpolation of the\n"
    "            two nearest frames, or plain lerp with --no-flow) as an EXR\n"
    "\n"
    "Axes: right-handed, +Y up, north -Z, east +X. Paraboloid: centre +Y, right +X, down +Z.\n"
    "Input frames must be finite and non-negative; negatives down to -max(0.005, 1% of the frame's mean)\n"
    "(lossy EXR undershoot) are clamped to 0 with a warning. Generated frames are in units of 100 kcd/m^2.";

}  // namespace

int main(int argc, char** argv) {
  CLI::App app(kDescription, "ictinus-sky");
  cli::show_defaults(app);
  app.require_subcommand(1);

  DayOptions day;
  std::string out_dir;
  CLI::App* generate = app.add_subcommand("generate", "write a synthetic HDR day as EXR frames");
  generate->add_option("-o,--output", out_dir, "output folder (created)")->required();
  // Sizes are bounded before anything is allocated (a 100000-wide frame is 60 GB).
  generate->add_option("--frames", day.frames, "number of frames")
      ->check(CLI::Range(1, 100000))
      ->default_val(day.frames);
  generate->add_option("--size", day.width, "latlong frame width (height = width / 2)")
      ->check(CLI::Range(16, 16384))
      ->default_val(day.width);
  generate->add_option("--latitude", day.latitude_deg, "degrees, north positive (default Athens)")
      ->default_val(day.latitude_deg)
      ->check(cli::finite_range(-90.0, 90.0));
  generate->add_option("--date", day.date, "YYYY-MM-DD")->default_val(day.date);
  generate->add_option("--start", day.start_solar_h, "solar time of the first frame, hours")
      ->default_val(day.start_solar_h)
      ->check(cli::finite_range(0.0, 24.0));
  generate->add_option("--interval", day.interval_min, "minutes between frames")
      ->default_val(day.interval_min)
      ->check(cli::finite_range(0.001, 1440.0));
  generate->add_option("--turbidity", day.turbidity, "Preetham turbidity, 1.7..10")
      ->default_val(day.turbidity)
      ->check(cli::finite_range(1.7, 10.0));
  generate->add_option("--coverage", day.clouds.coverage, "cloud cover, 0..1")
      ->default_val(day.clouds.coverage)
      ->check(cli::finite_range(0.0, 1.0));
  generate->add_option("--seed", day.clouds.seed, "cloud noise seed")->default_val(day.clouds.seed);

  std::vector<std::string> frames;
  std::string sky_out, codec = "h264", layout = "latlong", report_path;
  EncodeOptions encode_options;
  CLI::App* encode = app.add_subcommand("encode", "encode HDR frames to a video sky");
  encode->add_option("frames", frames, "HDR frames (.exr .hdr), in order")->required();
  encode->add_option("-o,--output", sky_out, "the sidecar SKY.isky (the video is SKY.mp4)")->required();
  encode->add_option("--codec", codec, "h264 or mpeg4")->default_val(codec);
  encode->add_option("--layout", layout, "input layout: latlong or angular")->default_val(layout);
  encode->add_option("--size", encode_options.size, "paraboloid frame size (even)")
      ->check(CLI::Range(16, 8192))
      ->default_val(encode_options.size);
  encode->add_option("--flow-grid", encode_options.flow_grid, "flow grid per axis")
      ->check(CLI::Range(1, 8192))
      ->default_val(encode_options.flow_grid);
  encode->add_option("--report", report_path, "write sizes, ratios and errors as JSON");

  std::string sky_in, decode_out, decode_layout = "latlong";
  double time = 0.0;
  bool no_flow = false;
  int height = 0;
  CLI::App* decode = app.add_subcommand("decode", "decode the HDR sky at a time (CPU reference of playback)");
  decode->add_option("sky", sky_in, "the sidecar SKY.isky")->required();
  decode->add_option("--time", time, "time in input frames (fractional: interpolated)")
      ->required()
      ->check(cli::finite_range(0.0, 1e9));
  decode->add_option("-o,--output", decode_out, "output .exr")->required();
  decode->add_flag("--no-flow", no_flow, "plain lerp between the two frames, no warp");
  decode->add_option("--layout", decode_layout, "latlong or paraboloid")->default_val(decode_layout);
  decode->add_option("--height", height, "latlong height (0: the sky's size / 2)")
      ->check(CLI::Range(0, 8192))
      ->default_val(height);

  if (auto exit = cli::parse(app, argc, argv)) return *exit;

  const Reporter reporter = Reporter::stderr_reporter(LogLevel::kWarning, /*progress=*/true);
  if (*generate) {
    auto written = generate_day(day, out_dir, reporter);
    if (!written) return fail(written.error().message);
    std::printf("wrote %zu frames to %s\n", written->size(), out_dir.c_str());
    return 0;
  }
  if (*encode) {
    if (codec == "h264")
      encode_options.codec = Codec::kH264;
    else if (codec == "mpeg4")
      encode_options.codec = Codec::kMpeg4;
    else
      return fail("--codec: expected h264 or mpeg4, got '" + codec + "'");
    const auto parsed = shlight::parse_layout(layout);
    if (!parsed || (*parsed != shlight::EnvLayout::kLatlong && *parsed != shlight::EnvLayout::kAngular))
      return fail("--layout: expected latlong or angular, got '" + layout + "'");
    encode_options.input_layout = *parsed;
    if (!report_path.empty())
      if (auto bad = cli::check_output("--report", report_path, {sky_out})) return fail(*bad);
    std::vector<std::filesystem::path> paths(frames.begin(), frames.end());
    auto report = encode_sky_files(paths, sky_out, encode_options, reporter);
    if (!report) return fail(report.error().message);
    const EncodeReport& r = *report;
    std::printf(
        "%d frames %dx%d %s: video %llu B + sidecar %llu B; %.1fx vs half-float paraboloid frames, %.1fx vs "
        "half-float input; mean relative error %.4f, log PSNR %.1f dB\n",
        r.frames, r.size, r.size, to_string(r.codec), (unsigned long long)r.video_bytes,
        (unsigned long long)r.sidecar_bytes, r.ratio_vs_half_float, r.ratio_vs_input_half_float, r.mean_relative_error,
        r.log_psnr_db);
    if (!report_path.empty()) {
      nlohmann::json j = {{"frames", r.frames},
                          {"size", r.size},
                          {"codec", to_string(r.codec)},
                          {"video_bytes", r.video_bytes},
                          {"sidecar_bytes", r.sidecar_bytes},
                          {"sh_bytes", r.sh_bytes},
                          {"flow_bytes", r.flow_bytes},
                          {"half_float_bytes", r.half_float_bytes},
                          {"input_half_float_bytes", r.input_half_float_bytes},
                          {"ratio_vs_half_float", r.ratio_vs_half_float},
                          {"ratio_vs_input_half_float", r.ratio_vs_input_half_float},
                          {"mean_relative_error", r.mean_relative_error},
                          {"max_frame_relative_error", r.max_frame_relative_error},
                          {"quantization_relative_error", r.quantization_relative_error},
                          {"log_psnr_db", r.log_psnr_db},
                          {"seconds", r.seconds}};
      if (auto written = write_file(report_path, j.dump(2) + "\n"); !written) return fail(written.error().message);
    }
    return 0;
  }
  // decode
  if (auto bad = cli::check_output("-o", decode_out, {sky_in})) return fail(*bad);
  if (std::filesystem::path(decode_out).extension() != ".exr")
    return fail("-o " + decode_out + ": decode writes OpenEXR; name the output .exr");
  const auto parsed = shlight::parse_layout(decode_layout);
  if (!parsed || (*parsed != shlight::EnvLayout::kLatlong && *parsed != shlight::EnvLayout::kParaboloid))
    return fail("--layout: expected latlong or paraboloid, got '" + decode_layout + "'");
  auto sky = open_sky(sky_in);
  if (!sky) return fail(sky.error().message);
  if (!(time >= 0.0 && time <= double(sky->sidecar.frame_count - 1)))
    return fail("--time: " + std::to_string(time) + " is outside [0, " + std::to_string(sky->sidecar.frame_count - 1) +
                "] (frames of " + sky_in + ")");
  const ImageF image = decode_sky(*sky, time, !no_flow, *parsed, height);
  if (auto saved = save_exr(decode_out, image); !saved) return fail(saved.error().message);
  return 0;
}
