// ictinus/videosky/preprocess.hpp: HDR sky frames -> video sky (the talk's slides
// "Input Skybox Imagery" through "Preprocessing: Optic Flow"). Tier
// videosky_bake (OpenCV's videoio for the codec, video for optic flow).
//
// Pipeline per frame: load + validate -> resample to a paraboloid map of the upper
// hemisphere (supersampled) -> SH (shlight::project_environment) and sun
// (shlight::extract_sun) -> range reduction (playback.hpp: frame / max(SH, floor),
// log-encoded to 8 bits) -> video codec (OpenCV VideoWriter, FFmpeg: H.264 or
// MPEG-4 Part 2). Between consecutive reduced frames: DIS optic flow (Kroeger et
// al., "Fast Optical Flow using Dense Inverse Search", ECCV 2016, as OpenCV has it),
// averaged to a grid x grid field in texture units, stored as half floats.
//
// Files. `SKY.isky` is the sidecar (sidecar.hpp; layout in docs/file_formats.md);
// the video is `SKY.mp4` beside it (the name is in the sidecar).
#pragma once

#include <ictinus/core/image.hpp>
#include <ictinus/core/log.hpp>
#include <ictinus/core/result.hpp>
#include <ictinus/shlight/envmap.hpp>
#include <ictinus/shlight/sun.hpp>
#include <ictinus/videosky/playback.hpp>
#include <ictinus/videosky/sidecar.hpp>

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace ictinus::videosky {

// Checks a loaded frame in place: shlight::validate_radiance, the one check of HDR
// input (3 or 4 channels, finite, tiny negatives clamped, clearly negative refused).
Result<void> validate_frame(ImageF& frame, std::string_view subject, const Reporter& reporter = {});

// Loads (EXR or .hdr) and validates one frame; `expected` non-zero: the frame must
// have that size. The error names the file ("sky/f3.exr: 512x256, the other frames
// are 1024x512").
Result<ImageF> load_frame(const std::filesystem::path& path, ivec2 expected = {0, 0}, const Reporter& reporter = {});

// Resamples a latlong or angular map to a size x size paraboloid map of the upper
// hemisphere (RGB): each texel averages supersample^2 bilinear taps of the source at
// the directions of a regular sub-grid of the texel, so a sun smaller than a texel
// keeps its energy instead of aliasing. Texels outside the circle take the horizon
// in their direction (see playback.hpp). Precondition: a validated map of the
// layout's aspect.
ImageF resample_to_paraboloid(const ImageF& source, shlight::EnvLayout layout, int size, int supersample = 4);

// Resamples an angular (or latlong) map to a latlong map of height `height`
// (what shlight::extract_sun reads). Bilinear, one tap per texel.
ImageF resample_to_latlong(const ImageF& source, shlight::EnvLayout layout, int height);

struct ReductionOptions {
  float floor_fraction = 0.05f;  // floor = this x the hemisphere's mean luminance
  // log_lo and log_hi are these percentiles of the log2 ratios inside the circle
  // (all channels): the texels beyond them clip, the others get a finer step.
  float low_percentile = 0.002f;
  float high_percentile = 0.999f;
  float max_log_range = 16.0f;  // stops between log_lo and log_hi at most (darker is clipped)
};

// A frame reduced for the codec: q * 255 per channel (RGB, rows top to bottom), its
// parameters (SH, floor, log range, sun).
struct ReducedFrame {
  Image8 pixels;
  FrameParams params;
};

// Range reduction of a paraboloid frame `sky` (the sun already taken out, when
// `sun_irradiance` is non-zero; see playback.hpp). `sun` from extract_sun on the
// same sky gives the direction; `sun_irradiance` and `sun_radius_deg` are stored.
ReducedFrame reduce_frame(const ImageF& sky, const shlight::Sun& sun, const vec3& sun_irradiance, float sun_radius_deg,
                          const ReductionOptions& options = {});

// The HDR paraboloid frame a reduced frame stands for (no interpolation), the sun
// disk included: the inverse of reduce_frame up to quantization.
ImageF restore_frame(const Image8& pixels, const FrameParams& params);

// DIS optic flow from `a` to `b` (same size), in texture units (pixels / size),
// reduced to a grid x grid field, row-major, row 0 at v = 0. The flow runs on the
// frames' log2 ratio (decoded from each frame's own log range, so a change of range
// between frames is no change of brightness) mapped to 8 bits on one fixed scale.
// Each cell is the texture-weighted mean of the dense flow (weight: squared image
// gradient, as flow is only measurable where the image has structure); cells with
// almost no structure (clear sky) take the weighted mean of their neighbours.
std::vector<vec2> compute_flow(const ReducedFrame& a, const ReducedFrame& b, int grid);

struct EncodeOptions {
  shlight::EnvLayout input_layout = shlight::EnvLayout::kLatlong;  // or kAngular
  int size = 256;                                                  // paraboloid frames, even
  int supersample = 4;
  Codec codec = Codec::kH264;  // falls back to MPEG-4 Part 2, with a warning, if unavailable
  int flow_grid = 16;
  float fps = 30.0f;
  // Quality is OpenCV's: its FFmpeg writer (4.6) fixes H.264 at x264's CRF 23 and
  // MPEG-4 Part 2 at its own bit rate, and takes no quality setting (VIDEOWRITER_
  // PROP_QUALITY is refused, OPENCV_FFMPEG_WRITER_OPTIONS ignored by the writer).
  ReductionOptions reduction;
  FlowAttenuation attenuation;
  shlight::SunOptions sun;
};

// What encode did: sizes, compression ratio, round-trip error (the video decoded
// back and restored, against the resampled HDR frames).
struct EncodeReport {
  int frames = 0;
  int size = 0;
  Codec codec = Codec::kH264;
  std::uint64_t video_bytes = 0, sidecar_bytes = 0, sh_bytes = 0, flow_bytes = 0;
  std::uint64_t half_float_bytes = 0;        // the paraboloid frames as raw RGB half floats
  std::uint64_t input_half_float_bytes = 0;  // the input frames as raw RGB half floats
  double ratio_vs_half_float = 0.0;          // half_float_bytes / (video + sidecar)
  double ratio_vs_input_half_float = 0.0;    // input_half_float_bytes / (video + sidecar)
  double mean_relative_error = 0.0;          // mean over frames of hdr_error().mean_relative
  double quantization_relative_error = 0.0;  // the same without the codec: 8-bit log quantization alone
  double log_psnr_db = 0.0;                  // mean over frames
  double max_frame_relative_error = 0.0;
  double seconds = 0.0;
};

// Encodes frames (HDR, validated, all of one size and of options.input_layout) to
// `sidecar` + its video. `names` name the frames in errors and may be empty.
Result<EncodeReport> encode_sky(std::span<const ImageF> frames, const std::filesystem::path& sidecar,
                                const EncodeOptions& options, std::span<const std::string> names = {},
                                const Reporter& reporter = {});

// Loads the frame files (load_frame: every size must equal the first's) and encodes them.
Result<EncodeReport> encode_sky_files(std::span<const std::filesystem::path> frames,
                                      const std::filesystem::path& sidecar, const EncodeOptions& options,
                                      const Reporter& reporter = {});

// A video sky opened for the CPU reference: the sidecar and every decoded frame.
struct DecodedSky {
  Sidecar sidecar;
  std::vector<Image8> frames;            // RGB, size x size
  std::vector<shlight::ShCartesian> sh;  // per frame, packed as the shader reads it
  FrameView view(int frame) const;       // for interpolate_sky
};

// Reads the sidecar, checks the video against it (size and CRC), decodes every
// frame (OpenCV VideoCapture). Errors name the file: missing, corrupt, frame count
// or size unlike the sidecar's.
Result<DecodedSky> open_sky(const std::filesystem::path& sidecar);

// The HDR sky at time T (in frames; fractional: interpolated between floor(T) and
// floor(T) + 1 with playback.hpp's interpolate_sky), as a paraboloid map of the
// sky's size or a latlong map `latlong_height` high (lower hemisphere black).
// `use_flow` false: plain lerp. T is clamped to [0, frame_count - 1].
ImageF decode_sky(const DecodedSky& sky, double time, bool use_flow, shlight::EnvLayout layout, int latlong_height = 0);

// HDR error of `test` against `reference` (paraboloid maps of one size), over the
// texels inside the circle: mean of |test - ref|_1 / |ref|_1 per texel (RGB sums),
// and the PSNR of log2 luminance with the reference's log range as peak.
struct HdrError {
  double mean_relative = 0.0;
  double log_psnr_db = 0.0;
};
HdrError hdr_error(const ImageF& test, const ImageF& reference);

}  // namespace ictinus::videosky
