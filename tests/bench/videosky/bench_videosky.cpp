// bench_videosky: the video sky's throughput and compression.
//   BM_Encode/256          encode throughput (frames/s): resample, SH, sun, reduce, H.264, flow,
//                          round-trip check, on 8 generated frames (512x256 latlong -> 256^2)
//   BM_GeneratedDay1024    compression of the generated day at 1024^2 (12 frames, 2048x1024
//                          latlong in): ratio vs half-float frames, mean relative error, log PSNR
//   BM_DecodeUpload1024    decoder thread + upload to a GL texture array at 1024^2 (frames/s;
//                          the decoder is one thread, the upload the render thread)
// The 1024^2 day is made once per run (about a minute on one core).
#include <ictinus/gl/context.hpp>
#include <ictinus/videosky/gl_player.hpp>
#include <ictinus/videosky/preprocess.hpp>
#include <ictinus/videosky/sky_model.hpp>

#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>

#include <unistd.h>

namespace fs = std::filesystem;
using namespace ictinus;
using namespace ictinus::videosky;

namespace {

fs::path scratch() {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / ("ictinus_bench_videosky_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

std::vector<ImageF> day_frames(int width, int count) {
  DayOptions day;
  day.width = width;
  day.supersample = width >= 1024 ? 1 : 2;
  std::vector<ImageF> frames;
  for (int i = 0; i < count; ++i) frames.push_back(render_sky_frame(day, 60.0f * float(i)));
  return frames;
}

// The 1024^2 sky, encoded once.
const EncodeReport& day_1024() {
  static const EncodeReport report = [] {
    const auto frames = day_frames(2048, 12);
    EncodeOptions o;
    o.size = 1024;
    o.supersample = 2;
    auto r = encode_sky(frames, scratch() / "day1024.isky", o);
    if (!r) {
      std::fprintf(stderr, "%s\n", r.error().message.c_str());
      std::exit(1);
    }
    return *r;
  }();
  return report;
}

void BM_Encode(benchmark::State& state) {
  const int size = int(state.range(0));
  const auto frames = day_frames(2 * size, 8);
  EncodeOptions o;
  o.size = size;
  for (auto _ : state) {
    auto r = encode_sky(frames, scratch() / "encode.isky", o);
    if (!r) state.SkipWithError(r.error().message.c_str());
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(double(frames.size()), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Encode)->Arg(256)->Unit(benchmark::kMillisecond)->Iterations(2)->UseRealTime();

void BM_GeneratedDay1024(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(day_1024());
  const EncodeReport& r = day_1024();
  state.counters["frames"] = r.frames;
  state.counters["video_MB"] = double(r.video_bytes) / 1e6;
  state.counters["sidecar_KB"] = double(r.sidecar_bytes) / 1e3;
  state.counters["ratio_vs_half"] = r.ratio_vs_half_float;
  state.counters["mean_rel_err"] = r.mean_relative_error;
  state.counters["quant_rel_err"] = r.quantization_relative_error;
  state.counters["log_psnr_db"] = r.log_psnr_db;
}
BENCHMARK(BM_GeneratedDay1024)->Unit(benchmark::kSecond)->Iterations(1);

void BM_DecodeUpload1024(benchmark::State& state) {
  day_1024();
  auto context = gl::Context::create({});
  if (!context) {
    state.SkipWithError(context.error().message.c_str());
    return;
  }
  auto player = GlPlayer::open(scratch() / "day1024.isky");
  if (!player) {
    state.SkipWithError(player.error().message.c_str());
    return;
  }
  GlPlayer& sky = **player;
  const int n = sky.sidecar().frame_count;
  int frames = 0;
  double time = 0.0;
  for (auto _ : state) {
    // Advance one input frame: one new frame decoded and uploaded.
    time += 1.0;
    if (time > n - 1) time = 0.0;
    if (!sky.update(time, std::chrono::seconds(10))) state.SkipWithError("decoder stalled");
    ++frames;
  }
  glFinish();
  state.counters["frames_per_s"] = benchmark::Counter(double(frames), benchmark::Counter::kIsRate);
  state.counters["uploads"] = sky.uploads();
}
BENCHMARK(BM_DecodeUpload1024)->Unit(benchmark::kMillisecond)->Iterations(120)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  fs::remove_all(scratch());
  return 0;
}
