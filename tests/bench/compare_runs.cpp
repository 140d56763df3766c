// compare_runs A_STATS A_FRAMES B_STATS B_FRAMES: the side-by-side of two sample
// runs over the same camera path: frame times, triangles and draw calls from
// their --stats files (and where both have them: memory, triangles per covered
// pixel, each pass's GPU time from --pass-timer, GL errors), and the PSNR of B's
// frames against A's (frame_NNNN.png) and their share of wrong pixels.
#include <ictinus/core/image.hpp>
#include <ictinus/core/image_io.hpp>

#include <nlohmann/json.hpp>

#include "stats_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <vector>

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: compare_runs A_STATS A_FRAMES_DIR B_STATS B_FRAMES_DIR\n");
    return 1;
  }
  nlohmann::json stats[2];
  for (int i = 0; i < 2; ++i) {
    auto read = ictinus::bench::read_stats(argv[1 + 2 * i]);
    if (!read) {
      std::fprintf(stderr, "compare_runs: %s\n", read.error().message.c_str());
      return 1;
    }
    stats[i] = std::move(*read);
  }
  std::printf("%-22s %12s %12s %8s\n", "", stats[0]["summary"]["sample"].get<std::string>().c_str(),
              stats[1]["summary"]["sample"].get<std::string>().c_str(), "B/A");
  auto row = [&](const char* name, double a, double b) {
    std::printf("%-22s %12.3f %12.3f %8.3f\n", name, a, b, b / a);
  };
  for (const char* key : {"cpu_ms", "gpu_ms"})
    for (const char* stat : {"mean", "p95"})
      row((std::string(key) + " " + stat).c_str(), stats[0]["summary"][key][stat].get<double>(),
          stats[1]["summary"][key][stat].get<double>());
  row("triangles (mean)", stats[0]["summary"]["triangles_mean"].get<double>(),
      stats[1]["summary"]["triangles_mean"].get<double>());
  row("draw calls (mean)", stats[0]["summary"]["draw_calls_mean"].get<double>(),
      stats[1]["summary"]["draw_calls_mean"].get<double>());
  // Memory, where both samples report it per frame (bytes, shown in MB).
  auto mean_of = [](const nlohmann::json& s, const char* key) {
    double sum = 0.0;
    std::size_t n = 0;
    for (const auto& f : s["frames"])
      if (f.contains(key) && f[key].is_number()) sum += f[key].get<double>(), ++n;
    return n ? sum / double(n) : -1.0;
  };
  for (const char* key : {"video_bytes", "system_bytes"}) {
    const double a = mean_of(stats[0], key), b = mean_of(stats[1], key);
    if (a >= 0.0 && b >= 0.0) row((std::string(key) + " MB (mean)").c_str(), a / 1e6, b / 1e6);
  }
  // Triangles per covered pixel: all frames' triangles over all frames' covered pixels.
  auto per_covered_pixel = [](const nlohmann::json& s) {
    double triangles = 0.0, pixels = 0.0;
    for (const auto& f : s["frames"]) {
      if (!f.contains("covered_pixels")) return -1.0;
      triangles += f["triangles"].get<double>();
      pixels += f["covered_pixels"].get<double>();
    }
    return pixels > 0.0 ? triangles / pixels : -1.0;
  };
  if (const double a = per_covered_pixel(stats[0]), b = per_covered_pixel(stats[1]); a >= 0.0 && b >= 0.0)
    row("triangles/covered px", a, b);
  // Each pass's mean GPU ms, where both runs timed their passes.
  if (!stats[0]["frames"].empty() && !stats[1]["frames"].empty() && stats[0]["frames"][0].contains("pass_ms") &&
      stats[1]["frames"][0].contains("pass_ms"))
    for (const auto& [pass, ms] : stats[1]["frames"][0]["pass_ms"].items()) {
      auto pass_mean = [&, &pass = pass](const nlohmann::json& st) {
        double sum = 0.0;
        for (const auto& f : st["frames"]) sum += f["pass_ms"].value(pass, 0.0);
        return sum / double(st["frames"].size());
      };
      row(("pass ms " + pass).c_str(), pass_mean(stats[0]), pass_mean(stats[1]));
    }
  for (const auto& s : stats)
    if (s["summary"].value("gl_errors", std::uint64_t{0}) > 0)
      std::printf("%s raised %llu GL errors\n", s["summary"]["sample"].get<std::string>().c_str(),
                  static_cast<unsigned long long>(s["summary"]["gl_errors"].get<std::uint64_t>()));

  std::vector<double> values, wrong;  // per frame: PSNR, and the share of pixels off by more than kTolerance
  constexpr int kTolerance = 16;
  for (int frame = 0;; ++frame) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04d.png", frame);
    if (!fs::exists(fs::path(argv[2]) / name) || !fs::exists(fs::path(argv[4]) / name)) break;
    auto a = ictinus::load_image_8bit(fs::path(argv[2]) / name);
    auto b = ictinus::load_image_8bit(fs::path(argv[4]) / name);
    if (!a || !b || a->width != b->width || a->height != b->height) {
      std::fprintf(stderr, "compare_runs: %s: cannot compare\n", name);
      return 1;
    }
    values.push_back(ictinus::psnr_rgb(*a, *b));
    wrong.push_back(double(ictinus::pixels_off_by_more_than(*a, *b, kTolerance)) / double(a->width * a->height));
  }
  if (values.empty()) {
    std::fprintf(stderr, "compare_runs: no frame_NNNN.png pairs in %s and %s\n", argv[2], argv[4]);
    return 1;
  }
  double sum = 0.0, worst = std::numeric_limits<double>::infinity();
  for (double v : values) {
    sum += std::isinf(v) ? 99.0 : v;
    worst = std::min(worst, v);
  }
  std::printf("PSNR of B against A over %zu frames: mean %.2f dB, min %.2f dB (infinite counted as 99)\n",
              values.size(), sum / double(values.size()), worst);
  std::sort(wrong.begin(), wrong.end());
  double wrong_sum = 0.0;
  for (double w : wrong) wrong_sum += w;
  const std::size_t p95 = std::min(wrong.size() - 1, std::size_t(std::ceil(0.95 * double(wrong.size()))) - 1);
  std::printf(
      "pixels of B off A's by more than %d/255 in a channel: mean %.4f %%, 95th percentile %.4f %%, max %.4f %%\n",
      kTolerance, 100.0 * wrong_sum / double(wrong.size()), 100.0 * wrong[p95], 100.0 * wrong.back());
  return 0;
}
