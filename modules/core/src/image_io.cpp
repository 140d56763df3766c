// Image reading and writing: OpenEXR through the OpenEXR library (every
// compression it has, DWAB included), Radiance .hdr, PNG and JPEG through OpenCV.
// OpenCV orders channels BGR(A); everything here converts at the boundary, so
// the SDK's images are RGB(A) only.
#include <ictinus/core/image_io.hpp>
#include <ictinus/core/output_file.hpp>

#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <exception>
#include <fstream>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace ictinus {
namespace {

std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

std::string first_line(const char* text) {
  std::string line(text);
  return line.substr(0, line.find('\n'));
}

Result<void> check_readable(const std::filesystem::path& path, const std::string& subject) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return make_error(subject, "no such file");
  if (!std::filesystem::is_regular_file(path, ec)) return make_error(subject, "not a regular file");
  return {};
}

Result<void> check_image(const std::string& subject, int width, int height, int channels, std::size_t values) {
  if (width <= 0 || height <= 0) return make_error(subject, "cannot write an empty image");
  if (channels != 1 && channels != 3 && channels != 4)
    return make_error(subject, "cannot write " + std::to_string(channels) + " channels (1, 3 or 4)");
  if (values != std::size_t(width) * height * channels)
    return make_error(subject, "pixel count does not match width * height * channels");
  return {};
}

Result<ImageF> read_exr(const std::filesystem::path& path, const std::string& subject) {
  try {
    Imf::InputFile file(path.c_str());
    const Imf::ChannelList& available = file.header().channels();
    std::vector<const char*> names;
    if (available.findChannel("Y") && !available.findChannel("R")) {
      names = {"Y"};
    } else {
      std::string missing;
      for (const char* name : {"R", "G", "B"}) {
        if (available.findChannel(name)) continue;
        missing += missing.empty() ? name : std::string(", ") + name;
      }
      if (!missing.empty()) {
        const bool several = missing.size() > 1;
        return make_error(
            subject, std::string("no channel") + (several ? "s " : " ") + missing + " (an EXR needs R, G and B, or Y)");
      }
      names = {"R", "G", "B"};
      if (available.findChannel("A")) names.push_back("A");
    }
    const Imath::Box2i window = file.header().dataWindow();
    ImageF image(window.max.x - window.min.x + 1, window.max.y - window.min.y + 1, static_cast<int>(names.size()));
    const std::size_t x_stride = sizeof(float) * image.channels;
    Imf::FrameBuffer frame;
    for (std::size_t c = 0; c < names.size(); ++c)
      frame.insert(names[c],
                   Imf::Slice::Make(Imf::FLOAT, image.pixels.data() + c, window, x_stride, x_stride * image.width));
    file.setFrameBuffer(frame);
    file.readPixels(window.min.y, window.max.y);
    return image;
  } catch (const std::exception& e) {
    return make_error(subject, "cannot read as OpenEXR: " + first_line(e.what()));
  }
}

// OpenCV's 8-bit, 16-bit or float BGR(A)/gray matrix as an RGB(A)/gray image of T,
// integer values divided by their maximum when T is float.
template <typename T>
Image<T> from_opencv(const cv::Mat& bgr) {
  cv::Mat rgb;
  if (bgr.channels() == 3)
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  else if (bgr.channels() == 4)
    cv::cvtColor(bgr, rgb, cv::COLOR_BGRA2RGBA);
  else
    rgb = bgr;
  const int depth = std::is_same_v<T, float> ? CV_32F : CV_8U;
  const int type = CV_MAKETYPE(depth, rgb.channels());
  const double scale = std::is_same_v<T, float> ? (rgb.depth() == CV_8U    ? 1.0 / 255.0
                                                   : rgb.depth() == CV_16U ? 1.0 / 65535.0
                                                                           : 1.0)
                                                : (rgb.depth() == CV_16U ? 1.0 / 257.0 : 1.0);
  cv::Mat converted;
  rgb.convertTo(converted, type, scale);
  Image<T> image(converted.cols, converted.rows, converted.channels());
  const std::size_t row_bytes = sizeof(T) * image.width * image.channels;
  for (int y = 0; y < image.height; ++y) std::memcpy(&image.at(0, y), converted.ptr(y), row_bytes);
  return image;
}

// OpenCV prints its own warnings to stderr ("imread_('x.png'): can't open/read file")
// before our one line: silenced, since every failure comes back as our error.
void quiet_opencv() {
  static const bool once = [] {
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    return true;
  }();
  (void)once;
}

// PNG, JPEG and .hdr through OpenCV; `formats` names what the caller accepts, for the error.
Result<cv::Mat> read_opencv(const std::filesystem::path& path, const std::string& subject, const char* formats) {
  quiet_opencv();
  // OpenCV reads by content, whatever the name: a PNG named .hdr is not a Radiance file.
  if (lower_extension(path) == ".hdr") {
    char magic[10] = {};
    std::ifstream(path, std::ios::binary).read(magic, sizeof magic);
    if (std::string_view(magic, 2) != "#?")
      return make_error(subject, "not a Radiance HDR file (it does not start with \"#?RADIANCE\" or \"#?RGBE\")");
  }
  try {
    cv::Mat mat = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
    if (mat.empty()) return make_error(subject, std::string("not a readable ") + formats + " image");
    if (mat.channels() != 1 && mat.channels() != 3 && mat.channels() != 4)
      return make_error(subject, std::to_string(mat.channels()) + " channels (1, 3 or 4 are supported)");
    if (mat.depth() != CV_8U && mat.depth() != CV_16U && mat.depth() != CV_32F)
      return make_error(subject, "unsupported sample type (8-bit, 16-bit or float are supported)");
    return mat;
  } catch (const std::exception& e) {
    return make_error(subject, "OpenCV: " + first_line(e.what()));
  }
}

}  // namespace

Result<ImageF> load_image_float(const std::filesystem::path& path) {
  const std::string subject = path.string();
  if (auto readable = check_readable(path, subject); !readable) return readable.error();
  const std::string ext = lower_extension(path);
  if (ext == ".exr") return read_exr(path, subject);
  if (ext == ".hdr" || ext == ".png" || ext == ".jpg" || ext == ".jpeg") {
    auto mat = read_opencv(path, subject, ext == ".hdr" ? "Radiance HDR" : "PNG or JPEG");
    if (!mat) return mat.error();
    return from_opencv<float>(*mat);
  }
  return make_error(subject, "unknown image extension '" + ext + "' (supported: .exr .hdr .png .jpg .jpeg)");
}

Result<Image8> load_image_8bit(const std::filesystem::path& path) {
  const std::string subject = path.string();
  if (auto readable = check_readable(path, subject); !readable) return readable.error();
  const std::string ext = lower_extension(path);
  if (ext != ".png" && ext != ".jpg" && ext != ".jpeg")
    return make_error(subject, "unknown 8-bit image extension '" + ext + "' (supported: .png .jpg .jpeg)");
  auto mat = read_opencv(path, subject, "PNG or JPEG");
  if (!mat) return mat.error();
  if (mat->depth() == CV_32F) return make_error(subject, "holds float samples; read it with load_image_float");
  return from_opencv<std::uint8_t>(*mat);
}

Result<void> save_png(const std::filesystem::path& path, const Image8& image) {
  const std::string subject = path.string();
  if (lower_extension(path) != ".png")
    return make_error(subject, "a PNG image must be named .png (got '" + path.extension().string() + "')");
  if (auto valid = check_image(subject, image.width, image.height, image.channels, image.pixels.size()); !valid)
    return valid;
  try {
    // OpenCV only reads through this header; cvtColor writes a new matrix.
    const cv::Mat rgb(image.height, image.width, CV_MAKETYPE(CV_8U, image.channels),
                      const_cast<std::uint8_t*>(image.pixels.data()));
    cv::Mat bgr;
    if (image.channels == 3)
      cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    else if (image.channels == 4)
      cv::cvtColor(rgb, bgr, cv::COLOR_RGBA2BGRA);
    else
      bgr = rgb;
    quiet_opencv();
    OutputFile out(path);
    if (!cv::imwrite(out.temporary().string(), bgr))
      return make_error(subject, "cannot write PNG (does the folder exist?)");
    return out.commit();
  } catch (const std::exception& e) {
    return make_error(subject, "OpenCV: " + first_line(e.what()));
  }
}

Result<void> save_exr(const std::filesystem::path& path, const ImageF& image) {
  const std::string subject = path.string();
  if (lower_extension(path) != ".exr")
    return make_error(subject, "an OpenEXR image must be named .exr (got '" + path.extension().string() + "')");
  if (auto valid = check_image(subject, image.width, image.height, image.channels, image.pixels.size()); !valid)
    return valid;
  static constexpr const char* kGray[] = {"Y"};
  static constexpr const char* kColor[] = {"R", "G", "B", "A"};
  const char* const* names = image.channels == 1 ? kGray : kColor;
  std::vector<half> halves(image.pixels.begin(), image.pixels.end());
  OutputFile out(path);
  try {
    Imf::Header header(image.width, image.height);
    header.compression() = Imf::ZIP_COMPRESSION;
    Imf::FrameBuffer frame;
    const std::size_t x_stride = sizeof(half) * image.channels;
    for (int c = 0; c < image.channels; ++c) {
      header.channels().insert(names[c], Imf::Channel(Imf::HALF));
      frame.insert(names[c],
                   Imf::Slice(Imf::HALF, reinterpret_cast<char*>(halves.data() + c), x_stride, x_stride * image.width));
    }
    Imf::OutputFile file(out.temporary().c_str(), header);
    file.setFrameBuffer(frame);
    file.writePixels(image.height);
  } catch (const std::exception& e) {
    return out.about_path(make_error(subject, "cannot write OpenEXR: " + first_line(e.what())));
  }
  return out.commit();
}

}  // namespace ictinus
