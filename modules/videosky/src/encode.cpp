// Range reduction, optic flow, video encode and decode, and the CPU reference of playback.
#include <ictinus/shlight/sun.hpp>
#include <ictinus/videosky/preprocess.hpp>
#include <ictinus/videosky/sidecar.hpp>

#include <ictinus/shlight/projection.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <system_error>

namespace ictinus::videosky {

using shlight::EnvLayout;

namespace {

constexpr vec3 kRec709{0.2126f, 0.7152f, 0.0722f};

vec2 texel_uv(int x, int y, int size) { return {(float(x) + 0.5f) / float(size), (float(y) + 0.5f) / float(size)}; }

cv::Mat to_bgr(const Image8& rgb) {
  cv::Mat m(rgb.height, rgb.width, CV_8UC3, const_cast<std::uint8_t*>(rgb.pixels.data()));
  cv::Mat bgr;
  cv::cvtColor(m, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

Result<std::vector<std::byte>> read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(path.string(), "cannot open");
  in.seekg(0, std::ios::end);
  std::vector<std::byte> bytes(std::size_t(in.tellg()));
  in.seekg(0);
  in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(bytes.size()));
  return bytes;
}

int fourcc_of(Codec c) {
  return c == Codec::kH264 ? cv::VideoWriter::fourcc('a', 'v', 'c', '1') : cv::VideoWriter::fourcc('m', 'p', '4', 'v');
}

}  // namespace

ReducedFrame reduce_frame(const ImageF& paraboloid, const shlight::Sun& sun, const vec3& sun_irradiance,
                          float sun_radius_deg, const ReductionOptions& options) {
  const int size = paraboloid.width;
  ReducedFrame out;
  FrameParams& p = out.params;
  p.sh = shlight::project_environment_unchecked(paraboloid, EnvLayout::kParaboloid);
  p.sun_direction = sun.direction;
  p.sun_irradiance = sun_irradiance;
  p.sun_radius_deg = sun_radius_deg;
  // Mean radiance over the upper hemisphere: 2 x (L00 Y00), the lower half being black.
  const float mean = glm::dot(2.0f * shlight::kShY00 * p.sh[0], kRec709);
  p.floor = std::max(options.floor_fraction * mean, 1e-8f);
  const shlight::ShCartesian cart = shlight::sh_cartesian(p.sh);

  std::vector<vec3> ratio(std::size_t(size) * size);
  std::vector<float> logs;  // of the texels inside the circle: what the sky shows
  logs.reserve(ratio.size() * 3);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const vec2 uv = texel_uv(x, y, size);
      const vec3 L(paraboloid.at(x, y, 0), paraboloid.at(x, y, 1), paraboloid.at(x, y, 2));
      const vec3 r = L / reduction_divisor(cart, p.floor, paraboloid_uv_direction(uv));
      ratio[std::size_t(y) * size + x] = r;
      const vec2 st = 2.0f * uv - 1.0f;
      if (glm::dot(st, st) < 1.0f)
        for (int c = 0; c < 3; ++c)
          if (r[c] > 0.0f) logs.push_back(std::log2(r[c]));
    }
  // The range: percentiles of the log ratio, so a few very dark or very bright
  // texels (a lamp, a black pixel) do not coarsen the 8-bit step of all the others.
  float lo = -1.0f, hi = 0.0f;  // an all-black frame
  if (!logs.empty()) {
    auto percentile = [&](float q) {
      const auto k = std::size_t(std::clamp(q, 0.0f, 1.0f) * float(logs.size() - 1));
      std::nth_element(logs.begin(), logs.begin() + std::ptrdiff_t(k), logs.end());
      return logs[k];
    };
    lo = percentile(options.low_percentile);
    hi = percentile(options.high_percentile);
  }
  lo = std::max(lo, hi - options.max_log_range);
  if (hi - lo < 0.25f) lo = hi - 0.25f;  // a flat frame: keep a usable step
  p.log_lo = lo;
  p.log_hi = hi;
  out.pixels = Image8(size, size, 3);
  for (std::size_t i = 0; i < ratio.size(); ++i)
    for (int c = 0; c < 3; ++c)
      out.pixels.pixels[i * 3 + c] = std::uint8_t(std::lround(encode_ratio(ratio[i][c], lo, hi) * 255.0f));
  return out;
}

ImageF restore_frame(const Image8& pixels, const FrameParams& params) {
  const int size = pixels.width;
  const shlight::ShCartesian cart = shlight::sh_cartesian(params.sh);
  const vec3 sun = sun_disk_radiance(params.sun_irradiance, params.sun_radius_deg);
  const float cos_radius = std::cos(params.sun_radius_deg * (kPi / 180.0f));
  ImageF out(size, size, 3);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const std::uint8_t* t = &pixels.pixels[pixels.index(x, y)];
      const vec3 q = vec3(t[0], t[1], t[2]) * (1.0f / 255.0f);
      const vec2 uv = texel_uv(x, y, size);
      const vec3 L = restore_hdr(q, uv, cart, params.floor, params.log_lo, params.log_hi) +
                     sun_term(paraboloid_uv_direction(uv), params.sun_direction, sun, cos_radius);
      for (int c = 0; c < 3; ++c) out.at(x, y, c) = L[c];
    }
  return out;
}

namespace {

// The mean over channels of log2 ratio, mapped from [-6, 6] stops to 8 bits.
cv::Mat flow_image(const ReducedFrame& f) {
  const Image8& p = f.pixels;
  cv::Mat gray(p.height, p.width, CV_8UC1);
  const float range = f.params.log_hi - f.params.log_lo;
  for (int y = 0; y < p.height; ++y)
    for (int x = 0; x < p.width; ++x) {
      const std::uint8_t* t = &p.pixels[p.index(x, y)];
      const float l = f.params.log_lo + range * (float(t[0]) + float(t[1]) + float(t[2])) / (3.0f * 255.0f);
      gray.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>((l + 3.0f) / 6.0f * 255.0f);
    }
  return gray;
}

}  // namespace

std::vector<vec2> compute_flow(const ReducedFrame& a, const ReducedFrame& b, int grid) {
  const cv::Mat ga = flow_image(a), gb = flow_image(b);
  cv::Mat flow;
  auto dis = cv::DISOpticalFlow::create(cv::DISOpticalFlow::PRESET_MEDIUM);
  dis->setFinestScale(0);  // full resolution: the frames are small
  dis->calc(ga, gb, flow);
  // Confidence: squared gradient of the first image, lightly smoothed.
  cv::Mat gx, gy, weight;
  cv::Sobel(ga, gx, CV_32F, 1, 0);
  cv::Sobel(ga, gy, CV_32F, 0, 1);
  weight = gx.mul(gx) + gy.mul(gy);
  cv::GaussianBlur(weight, weight, cv::Size(0, 0), 2.0);
  std::vector<cv::Mat> parts;
  cv::split(flow, parts);
  cv::Mat wu = parts[0].mul(weight), wv = parts[1].mul(weight);
  cv::Mat cell_w, cell_u, cell_v;
  const cv::Size g(grid, grid);
  cv::resize(weight, cell_w, g, 0, 0, cv::INTER_AREA);
  cv::resize(wu, cell_u, g, 0, 0, cv::INTER_AREA);
  cv::resize(wv, cell_v, g, 0, 0, cv::INTER_AREA);
  const double mean_w = cv::mean(cell_w)[0];
  cv::Mat blur_w, blur_u, blur_v;
  cv::GaussianBlur(cell_w, blur_w, cv::Size(0, 0), 1.0);
  cv::GaussianBlur(cell_u, blur_u, cv::Size(0, 0), 1.0);
  cv::GaussianBlur(cell_v, blur_v, cv::Size(0, 0), 1.0);
  std::vector<vec2> out(std::size_t(grid) * grid);
  for (int y = 0; y < grid; ++y)
    for (int x = 0; x < grid; ++x) {
      const bool textured = cell_w.at<float>(y, x) > 0.05 * mean_w;
      const float w = textured ? cell_w.at<float>(y, x) : blur_w.at<float>(y, x);
      const float u = textured ? cell_u.at<float>(y, x) : blur_u.at<float>(y, x);
      const float v = textured ? cell_v.at<float>(y, x) : blur_v.at<float>(y, x);
      out[std::size_t(y) * grid + x] =
          w > 1e-12f ? vec2(u / w / float(a.pixels.width), v / w / float(a.pixels.height)) : vec2(0.0f);
    }
  return out;
}

HdrError hdr_error(const ImageF& test, const ImageF& reference) {
  const int size = reference.width;
  double rel = 0.0, mean_y = 0.0;
  std::size_t n = 0;
  auto inside = [size](int x, int y) {
    const vec2 st = 2.0f * texel_uv(x, y, size) - 1.0f;
    return glm::dot(st, st) < 1.0f;
  };
  auto rgb = [](const ImageF& m, int x, int y) { return vec3(m.at(x, y, 0), m.at(x, y, 1), m.at(x, y, 2)); };
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x)
      if (inside(x, y)) mean_y += glm::dot(rgb(reference, x, y), kRec709), ++n;
  if (n == 0) return {};
  mean_y /= double(n);
  const double eps = 1e-6 * mean_y + 1e-30, delta = 1e-4 * mean_y + 1e-30;
  double lmin = std::numeric_limits<double>::max(), lmax = std::numeric_limits<double>::lowest(), mse = 0.0;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      if (!inside(x, y)) continue;
      const vec3 r = rgb(reference, x, y), t = rgb(test, x, y);
      const vec3 d = glm::abs(t - r);
      rel += double(d.x + d.y + d.z) / (double(r.x + r.y + r.z) + eps);
      const double lr = std::log2(double(glm::dot(r, kRec709)) + delta);
      const double lt = std::log2(double(std::max(glm::dot(t, kRec709), 0.0f)) + delta);
      lmin = std::min(lmin, lr);
      lmax = std::max(lmax, lr);
      mse += (lt - lr) * (lt - lr);
    }
  mse /= double(n);
  const double peak = std::max(lmax - lmin, 1.0);
  return {rel / double(n), mse > 0.0 ? 10.0 * std::log10(peak * peak / mse) : 200.0};
}

Result<EncodeReport> encode_sky(std::span<const ImageF> frames, const std::filesystem::path& sidecar_path,
                                const EncodeOptions& options, std::span<const std::string> names,
                                const Reporter& reporter) {
  const auto start = std::chrono::steady_clock::now();
  const std::string out_name = sidecar_path.string();
  auto name = [&](std::size_t i) { return i < names.size() ? names[i] : "frame " + std::to_string(i); };
  if (frames.empty()) return make_error(out_name, "no frames to encode");
  if (options.input_layout != EnvLayout::kLatlong && options.input_layout != EnvLayout::kAngular)
    return make_error(out_name, "input layout must be latlong or angular");
  if (options.size < 16 || options.size % 2) return make_error(out_name, "--size must be even and at least 16");
  if (options.flow_grid < 1 || options.flow_grid > options.size)
    return make_error(out_name, "flow grid must be in [1, size]");
  const int aspect = shlight::layout_aspect(options.input_layout);
  const int w = frames[0].width, h = frames[0].height;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const ImageF& f = frames[i];
    if (f.width != w || f.height != h)
      return make_error(name(i), std::to_string(f.width) + "x" + std::to_string(f.height) + ", the first frame is " +
                                     std::to_string(w) + "x" + std::to_string(h));
    if (f.width != aspect * f.height)
      return make_error(name(i), std::string("a ") + shlight::to_string(options.input_layout) + " frame must be " +
                                     std::to_string(aspect) + ":1, got " + std::to_string(f.width) + "x" +
                                     std::to_string(f.height));
    ImageF copy = f;  // validate_frame may clamp
    if (auto valid = validate_frame(copy, name(i), reporter); !valid) return valid.error();
  }

  // Resample, SH, sun, range reduction. The sun comes back as a disk about a texel
  // wide at the zenith (4 / size radians), never smaller than the real sun.
  const float sun_radius_deg = std::max(0.2665f, 4.0f / float(options.size) * (180.0f / kPi));
  std::vector<ImageF> references;
  std::vector<ReducedFrame> reduced;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    reporter.report("reducing frames", float(i) / float(frames.size()));
    ImageF frame = frames[i];
    (void)validate_frame(frame, name(i));
    references.push_back(resample_to_paraboloid(frame, options.input_layout, options.size, options.supersample));
    const ImageF latlong = options.input_layout == EnvLayout::kLatlong
                               ? frame
                               : resample_to_latlong(frame, options.input_layout, frame.height / 2);
    auto sun = shlight::extract_sun(latlong, options.sun, name(i));
    if (!sun) return sun.error();
    if (sun->sun.distinct && sun->sun.direction.y > 0.0f) {
      // Take the sun out of the video, keep it in the sidecar (playback.hpp, "Sun").
      const ImageF sky =
          resample_to_paraboloid(sun->without_sun, EnvLayout::kLatlong, options.size, options.supersample);
      reduced.push_back(reduce_frame(sky, sun->sun, sun->sun.irradiance, sun_radius_deg, options.reduction));
    } else {
      reduced.push_back(reduce_frame(references.back(), sun->sun, vec3(0.0f), sun_radius_deg, options.reduction));
    }
  }
  reporter.report("reducing frames", 1.0f);

  // Video.
  // Both files are written under temporary names (core/output_file.hpp) and take
  // theirs when the round trip below has read them back: the video first, so an
  // old sidecar is never paired with a missing video.
  std::filesystem::path video_path = sidecar_path;
  video_path.replace_extension(".mp4");
  OutputFile video_file(video_path), sidecar_file(sidecar_path);
  Codec codec = options.codec;
  cv::VideoWriter writer;
  const cv::Size frame_size(options.size, options.size);
  auto open_writer = [&](Codec c) {
    writer.open(video_file.temporary().string(), cv::CAP_FFMPEG, fourcc_of(c), options.fps, frame_size, true);
  };
  open_writer(codec);
  if (!writer.isOpened() && codec == Codec::kH264) {
    reporter.warn(video_path.string() +
                  ": this OpenCV/FFmpeg build has no H.264 encoder ('avc1'); falling back to MPEG-4 Part 2 ('mp4v')");
    codec = Codec::kMpeg4;
    open_writer(codec);
  }
  if (!writer.isOpened())
    return make_error(video_path.string(), std::string("cannot open a video writer for codec ") + to_string(codec));
  for (std::size_t i = 0; i < reduced.size(); ++i) {
    reporter.report("encoding video", float(i) / float(reduced.size()));
    writer.write(to_bgr(reduced[i].pixels));
  }
  writer.release();
  reporter.report("encoding video", 1.0f);

  // Flow between consecutive reduced frames.
  Sidecar s;
  s.frame_count = int(frames.size());
  s.size = options.size;
  s.flow_grid = options.flow_grid;
  s.codec = codec;
  s.fps = options.fps;
  s.attenuation = options.attenuation;
  s.video_name = video_file.temporary().filename().string();  // until the round trip is done
  for (const ReducedFrame& r : reduced) s.frames.push_back(r.params);
  for (std::size_t i = 0; i + 1 < reduced.size(); ++i) {
    reporter.report("optic flow", float(i) / float(reduced.size()));
    s.flow.push_back(compute_flow(reduced[i], reduced[i + 1], options.flow_grid));
  }
  reporter.report("optic flow", 1.0f);
  auto video_bytes = read_bytes(video_file.temporary());
  if (!video_bytes) return video_file.about_path(video_bytes.error());
  s.video_bytes = video_bytes->size();
  s.video_crc = crc32(*video_bytes);
  if (auto written = write_sidecar(sidecar_file.temporary(), s); !written)
    return sidecar_file.about_path(written.error());

  // Round trip: decode the video back and compare with the resampled HDR frames.
  auto sky = open_sky(sidecar_file.temporary());
  if (!sky) return video_file.about_path(sidecar_file.about_path(sky.error()));
  s.video_name = video_path.filename().string();
  if (auto written = write_sidecar(sidecar_file.temporary(), s); !written)
    return sidecar_file.about_path(written.error());
  if (auto r = video_file.commit(); !r) return r.error();
  if (auto r = sidecar_file.commit(); !r) return r.error();
  EncodeReport report;
  report.frames = s.frame_count;
  report.size = s.size;
  report.codec = codec;
  report.video_bytes = s.video_bytes;
  report.sidecar_bytes = std::filesystem::file_size(sidecar_path);
  report.sh_bytes = std::uint64_t(s.frame_count) * 27 * 4;
  report.flow_bytes = std::uint64_t(s.frame_count - 1) * s.flow_grid * s.flow_grid * 4;
  report.half_float_bytes = std::uint64_t(s.frame_count) * s.size * s.size * 6;
  report.input_half_float_bytes = std::uint64_t(s.frame_count) * w * h * 6;
  const double stored = double(report.video_bytes + report.sidecar_bytes);
  report.ratio_vs_half_float = double(report.half_float_bytes) / stored;
  report.ratio_vs_input_half_float = double(report.input_half_float_bytes) / stored;
  for (int i = 0; i < s.frame_count; ++i) {
    const HdrError e = hdr_error(restore_frame(sky->frames[i], s.frames[i]), references[i]);
    report.mean_relative_error += e.mean_relative / s.frame_count;
    report.log_psnr_db += e.log_psnr_db / s.frame_count;
    report.max_frame_relative_error = std::max(report.max_frame_relative_error, e.mean_relative);
    report.quantization_relative_error +=
        hdr_error(restore_frame(reduced[i].pixels, s.frames[i]), references[i]).mean_relative / s.frame_count;
  }
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

Result<EncodeReport> encode_sky_files(std::span<const std::filesystem::path> frames,
                                      const std::filesystem::path& sidecar, const EncodeOptions& options,
                                      const Reporter& reporter) {
  // Neither output may be an input, whatever the spelling of the paths.
  std::filesystem::path video = sidecar;
  video.replace_extension(".mp4");
  for (const std::filesystem::path& frame : frames)
    for (const std::filesystem::path& output : {sidecar, video})
      if (same_file(frame, output))
        return make_error(output.string(), "is the input frame " + frame.string() + "; it would be overwritten");
  std::vector<ImageF> images;
  std::vector<std::string> names;
  ivec2 expected(0);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    reporter.report("loading frames", float(i) / float(frames.size()));
    auto image = load_frame(frames[i], expected, reporter);
    if (!image) return image.error();
    expected = ivec2(image->width, image->height);
    images.push_back(std::move(*image));
    names.push_back(frames[i].string());
  }
  reporter.report("loading frames", 1.0f);
  return encode_sky(images, sidecar, options, names, reporter);
}

Result<DecodedSky> open_sky(const std::filesystem::path& sidecar_path) {
  auto sidecar = read_sidecar(sidecar_path);
  if (!sidecar) return sidecar.error();
  DecodedSky sky;
  sky.sidecar = std::move(*sidecar);
  const std::filesystem::path video = sidecar_path.parent_path() / sky.sidecar.video_name;
  const std::string vname = video.string();
  if (!std::filesystem::exists(video)) return make_error(vname, "the sidecar's video is missing");
  auto bytes = read_bytes(video);
  if (!bytes) return bytes.error();
  if (bytes->size() != sky.sidecar.video_bytes || crc32(*bytes) != sky.sidecar.video_crc)
    return make_error(vname, "the video does not match its sidecar (size or checksum): corrupt or replaced");
  cv::VideoCapture capture(vname, cv::CAP_FFMPEG);
  if (!capture.isOpened()) return make_error(vname, "cannot decode the video");
  cv::Mat bgr, rgb;
  while (capture.read(bgr)) {
    if (bgr.cols != sky.sidecar.size || bgr.rows != sky.sidecar.size || bgr.channels() != 3)
      return make_error(vname, "a decoded frame is " + std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows) +
                                   ", the sidecar says " + std::to_string(sky.sidecar.size));
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    Image8 frame(rgb.cols, rgb.rows, 3);
    for (int y = 0; y < rgb.rows; ++y) std::copy_n(rgb.ptr<std::uint8_t>(y), rgb.cols * 3, &frame.at(0, y));
    sky.frames.push_back(std::move(frame));
  }
  if (int(sky.frames.size()) != sky.sidecar.frame_count)
    return make_error(vname, "decoded " + std::to_string(sky.frames.size()) + " frames, the sidecar has " +
                                 std::to_string(sky.sidecar.frame_count));
  for (const FrameParams& f : sky.sidecar.frames) sky.sh.push_back(shlight::sh_cartesian(f.sh));
  return sky;
}

FrameView DecodedSky::view(int k) const {
  const FrameParams& p = sidecar.frames[k];
  FrameView v{frames[k].pixels.data(), sidecar.size, sidecar.size, 3, &sh[k], p.floor, p.log_lo, p.log_hi};
  v.sun_direction = p.sun_direction;
  v.sun_radiance = sun_disk_radiance(p.sun_irradiance, p.sun_radius_deg);
  v.sun_cos_radius = std::cos(p.sun_radius_deg * (kPi / 180.0f));
  return v;
}

ImageF decode_sky(const DecodedSky& sky, double time, bool use_flow, EnvLayout layout, int latlong_height) {
  const Sidecar& s = sky.sidecar;
  const int n = s.frame_count;
  time = std::clamp(time, 0.0, double(n - 1));
  int i = int(std::floor(time));
  float t = float(time - i);
  if (i >= n - 1) i = std::max(n - 2, 0), t = n > 1 ? 1.0f : 0.0f;
  const int j = std::min(i + 1, n - 1);
  const FrameView a = sky.view(i), b = sky.view(j);
  const std::span<const vec2> flow = use_flow && n > 1 ? std::span<const vec2>(s.flow[i]) : std::span<const vec2>();
  const vec3 sun = glm::normalize(glm::mix(s.frames[i].sun_direction, s.frames[j].sun_direction, t));
  auto at = [&](const vec2& uv) { return interpolate_sky(a, b, flow, s.flow_grid, sun, s.attenuation, uv, t); };
  ImageF out;
  if (layout == EnvLayout::kLatlong) {
    const int height = latlong_height > 0 ? latlong_height : s.size / 2;
    out = ImageF(2 * height, height, 3);
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < 2 * height; ++x) {
        const vec3 d = shlight::texel_direction(EnvLayout::kLatlong, x, y, 2 * height, height);
        const vec3 L = d.y < 0.0f ? vec3(0.0f) : at(shlight::paraboloid_uv(d));
        for (int c = 0; c < 3; ++c) out.at(x, y, c) = L[c];
      }
  } else {
    out = ImageF(s.size, s.size, 3);
    for (int y = 0; y < s.size; ++y)
      for (int x = 0; x < s.size; ++x) {
        const vec3 L = at(texel_uv(x, y, s.size));
        for (int c = 0; c < 3; ++c) out.at(x, y, c) = L[c];
      }
  }
  return out;
}

}  // namespace ictinus::videosky
