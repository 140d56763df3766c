// Image reading and writing: the real DWAB skies, round trips through every
// writer, channel order against files OpenCV wrote in its own BGR order, and
// the errors the header promises.
#include <ictinus/core/image.hpp>
#include <ictinus/core/image_io.hpp>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfRgbaFile.h>
#include <gtest/gtest.h>

#include <unistd.h>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <random>
#include <string>
#include <vector>

namespace ictinus {
namespace {

namespace fs = std::filesystem;

fs::path temp_path(const std::string& name) {
  const fs::path dir =
      fs::path(testing::TempDir()) /
      ("ictinus_image_io_test_" + std::to_string(::getpid()));  // CTest runs tests in parallel processes
  fs::create_directories(dir);
  return dir / name;
}

template <typename T>
Image<T> random_image(int width, int height, int channels, T low, T high, unsigned seed) {
  std::mt19937 rng(seed);
  Image<T> image(width, height, channels);
  if constexpr (std::is_floating_point_v<T>) {
    std::uniform_real_distribution<T> d(low, high);
    for (T& v : image.pixels) v = d(rng);
  } else {
    std::uniform_int_distribution<int> d(low, high);
    for (T& v : image.pixels) v = static_cast<T>(d(rng));
  }
  return image;
}

void expect_error_naming(const std::string& message, const fs::path& path, const std::string& part) {
  EXPECT_NE(message.find(path.filename().string()), std::string::npos) << message;
  EXPECT_NE(message.find(part), std::string::npos) << message;
}

class SkyTest : public testing::TestWithParam<const char*> {};

TEST_P(SkyTest, DwabSkyLoadsAsAFiniteNonConstantHdrImage) {
  const fs::path path = fs::path(ICTINUS_DATA_DIR) / "skies" / (std::string(GetParam()) + ".exr");
  if (!fs::exists(path)) GTEST_SKIP() << path << " missing: run scripts/setup.sh";
  const Result<ImageF> sky = load_image_float(path);
  ASSERT_TRUE(sky.ok()) << sky.error().message;
  EXPECT_EQ(sky->width, 1024);
  EXPECT_EQ(sky->height, 512);
  ASSERT_TRUE(sky->channels == 3 || sky->channels == 4) << sky->channels;
  ASSERT_EQ(sky->pixels.size(), std::size_t(1024) * 512 * sky->channels);
  float low = INFINITY, high = -INFINITY;
  double sum = 0.0;
  std::size_t negative = 0;
  for (int y = 0; y < sky->height; ++y)
    for (int x = 0; x < sky->width; ++x)
      for (int c = 0; c < 3; ++c) {
        const float v = sky->at(x, y, c);
        ASSERT_TRUE(std::isfinite(v)) << x << "," << y;
        // DWAB is a lossy DCT codec: the files themselves hold a few tiny negative
        // values (ringing, at most -0.004 here); anything more is a decoding error.
        ASSERT_GE(v, -0.01f) << x << "," << y;
        negative += v < 0.0f;
        low = std::min(low, v);
        high = std::max(high, v);
        sum += v;
      }
  EXPECT_LT(negative, sky->pixels.size() / 100);
  EXPECT_GT(high, low + 1e-3f);  // decoded, not a fill value
  EXPECT_GT(sum, 0.0);
  // The rows differ: a sky is brighter somewhere than elsewhere, top to bottom.
  double top = 0.0, bottom = 0.0;
  for (int x = 0; x < sky->width; ++x) {
    top += sky->at(x, 64, 1);
    bottom += sky->at(x, 448, 1);
  }
  EXPECT_NE(top, bottom);
}

INSTANTIATE_TEST_SUITE_P(BlenderStudioLights, SkyTest,
                         testing::Values("city", "courtyard", "forest", "interior", "night", "studio", "sunrise",
                                         "sunset"));

// The skies store their channels as B, G, R (alphabetical); the loader must look
// them up by name. OpenEXR's own RGBA interface is the reference.
TEST(ImageExr, SkyMatchesOpenExrsRgbaReader) {
  const fs::path path = fs::path(ICTINUS_DATA_DIR) / "skies" / "sunset.exr";
  if (!fs::exists(path)) GTEST_SKIP() << path << " missing: run scripts/setup.sh";
  const Result<ImageF> sky = load_image_float(path);
  ASSERT_TRUE(sky.ok()) << sky.error().message;
  Imf::RgbaInputFile file(path.c_str());
  const Imath::Box2i window = file.dataWindow();
  const int width = window.max.x - window.min.x + 1, height = window.max.y - window.min.y + 1;
  ASSERT_EQ(width, sky->width);
  ASSERT_EQ(height, sky->height);
  std::vector<Imf::Rgba> reference(std::size_t(width) * height);
  file.setFrameBuffer(reference.data() - window.min.x - std::ptrdiff_t(window.min.y) * width, 1, width);
  file.readPixels(window.min.y, window.max.y);
  std::size_t differing = 0;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const Imf::Rgba& px = reference[std::size_t(y) * width + x];
      differing +=
          sky->at(x, y, 0) != float(px.r) || sky->at(x, y, 1) != float(px.g) || sky->at(x, y, 2) != float(px.b);
    }
  EXPECT_EQ(differing, 0u);
}

TEST(ImagePng, RoundTripIsExactForGrayRgbAndRgba) {
  for (int channels : {1, 3, 4}) {
    const Image8 image = random_image<std::uint8_t>(17, 9, channels, 0, 255, channels);
    const fs::path path = temp_path("round_trip_" + std::to_string(channels) + ".png");
    ASSERT_TRUE(save_png(path, image).ok());
    const Result<Image8> loaded = load_image_8bit(path);
    ASSERT_TRUE(loaded.ok()) << loaded.error().message;
    EXPECT_EQ(loaded->width, image.width);
    EXPECT_EQ(loaded->height, image.height);
    EXPECT_EQ(loaded->channels, channels);
    EXPECT_EQ(loaded->pixels, image.pixels);

    const Result<ImageF> as_float = load_image_float(path);
    ASSERT_TRUE(as_float.ok()) << as_float.error().message;
    for (std::size_t i = 0; i < image.pixels.size(); ++i)
      ASSERT_FLOAT_EQ(as_float->pixels[i], image.pixels[i] / 255.0f);
  }
}

TEST(ImagePng, FileHoldsBgrAsEveryOtherReaderExpects) {
  Image8 image(1, 1, 3);
  image.pixels = {200, 100, 50};
  const fs::path path = temp_path("order.png");
  ASSERT_TRUE(save_png(path, image).ok());
  const cv::Mat mat = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(mat.type(), CV_8UC3);
  EXPECT_EQ(mat.at<cv::Vec3b>(0, 0), cv::Vec3b(50, 100, 200));  // OpenCV's order is BGR
}

TEST(ImagePng, SixteenBitPngIsScaledToTheTargetRange) {
  cv::Mat wide(1, 2, CV_16UC3);
  wide.at<cv::Vec3w>(0, 0) = {0, 25700, 65535};  // B, G, R
  wide.at<cv::Vec3w>(0, 1) = {65535, 0, 257};
  const fs::path path = temp_path("wide.png");
  ASSERT_TRUE(cv::imwrite(path.string(), wide));
  const Result<Image8> narrow = load_image_8bit(path);
  ASSERT_TRUE(narrow.ok()) << narrow.error().message;
  EXPECT_EQ(narrow->pixels, (std::vector<std::uint8_t>{255, 100, 0, 1, 0, 255}));
  const Result<ImageF> full = load_image_float(path);
  ASSERT_TRUE(full.ok()) << full.error().message;
  EXPECT_FLOAT_EQ(full->at(0, 0, 0), 1.0f);
  EXPECT_NEAR(full->at(0, 0, 1), 100.0f / 255.0f, 1e-6f);
  EXPECT_FLOAT_EQ(full->at(0, 0, 2), 0.0f);
}

TEST(ImageJpeg, LoadsInRgbOrder) {
  const cv::Mat bgr(16, 16, CV_8UC3, cv::Scalar(50, 100, 200));
  const fs::path path = temp_path("solid.jpg");
  ASSERT_TRUE(cv::imwrite(path.string(), bgr));
  const Result<Image8> image = load_image_8bit(path);
  ASSERT_TRUE(image.ok()) << image.error().message;
  ASSERT_EQ(image->channels, 3);
  EXPECT_NEAR(image->at(8, 8, 0), 200, 3);
  EXPECT_NEAR(image->at(8, 8, 1), 100, 3);
  EXPECT_NEAR(image->at(8, 8, 2), 50, 3);
}

TEST(ImageHdr, RadianceFileLoadsInRgbOrderWithinRgbePrecision) {
  // Channels within a factor of two of each other, so the shared RGBE exponent
  // keeps each to about 1%; distinct, so a BGR swap would show.
  const int width = 8, height = 4;
  cv::Mat bgr(height, width, CV_32FC3);
  auto rgb_at = [](int x, int y) {
    const float scale = 0.5f + x + 3.0f * y;
    return std::array<float, 3>{1.0f * scale, 1.4f * scale, 1.8f * scale};
  };
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const auto rgb = rgb_at(x, y);
      bgr.at<cv::Vec3f>(y, x) = {rgb[2], rgb[1], rgb[0]};
    }
  const fs::path path = temp_path("ramp.hdr");
  ASSERT_TRUE(cv::imwrite(path.string(), bgr));
  const Result<ImageF> image = load_image_float(path);
  ASSERT_TRUE(image.ok()) << image.error().message;
  ASSERT_EQ(image->width, width);
  ASSERT_EQ(image->height, height);
  ASSERT_EQ(image->channels, 3);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const auto rgb = rgb_at(x, y);
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(image->at(x, y, c), rgb[c], 0.01f * rgb[2]) << x << "," << y << " channel " << c;
    }
}

TEST(ImageExr, SaveThenLoadIsWithinHalfPrecision) {
  for (int channels : {1, 3, 4}) {
    ImageF image = random_image<float>(13, 7, channels, 0.0f, 100.0f, 10 + channels);
    image.pixels[0] = 0.0f;
    image.pixels[1] = 1e-3f;
    const fs::path path = temp_path("round_trip_" + std::to_string(channels) + ".exr");
    ASSERT_TRUE(save_exr(path, image).ok());
    const Result<ImageF> loaded = load_image_float(path);
    ASSERT_TRUE(loaded.ok()) << loaded.error().message;
    EXPECT_EQ(loaded->width, image.width);
    EXPECT_EQ(loaded->height, image.height);
    ASSERT_EQ(loaded->channels, channels);
    for (std::size_t i = 0; i < image.pixels.size(); ++i)
      ASSERT_NEAR(loaded->pixels[i], image.pixels[i], std::abs(image.pixels[i]) * 1e-3f + 1e-6f) << "value " << i;
  }
}

TEST(ImageExr, MissingChannelIsNamed) {
  const int width = 4, height = 3;
  std::vector<float> red(width * height, 1.0f), green(width * height, 0.5f);
  const fs::path path = temp_path("red_green.exr");
  {
    Imf::Header header(width, height);
    header.channels().insert("R", Imf::Channel(Imf::FLOAT));
    header.channels().insert("G", Imf::Channel(Imf::FLOAT));
    Imf::FrameBuffer frame;
    frame.insert("R",
                 Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(red.data()), sizeof(float), sizeof(float) * width));
    frame.insert("G",
                 Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(green.data()), sizeof(float), sizeof(float) * width));
    Imf::OutputFile file(path.c_str(), header);
    file.setFrameBuffer(frame);
    file.writePixels(height);
  }
  const Result<ImageF> image = load_image_float(path);
  ASSERT_FALSE(image.ok());
  expect_error_naming(image.error().message, path, "no channel B ");
}

TEST(ImageErrors, MissingFileIsNamed) {
  for (const char* name : {"absent.exr", "absent.png", "absent.hdr"}) {
    const fs::path path = temp_path(name);
    const Result<ImageF> image = load_image_float(path);
    ASSERT_FALSE(image.ok());
    expect_error_naming(image.error().message, path, "no such file");
  }
  const fs::path path = temp_path("absent.jpg");
  const Result<Image8> image = load_image_8bit(path);
  ASSERT_FALSE(image.ok());
  expect_error_naming(image.error().message, path, "no such file");
}

TEST(ImageErrors, TextWithAnImageExtensionIsAnError) {
  for (const char* name : {"text.png", "text.exr", "text.hdr", "text.jpg"}) {
    const fs::path path = temp_path(name);
    std::ofstream(path) << "this is not an image\n";
    const Result<ImageF> image = load_image_float(path);
    ASSERT_FALSE(image.ok()) << name;
    expect_error_naming(image.error().message, path, "");
  }
}

TEST(ImageErrors, APngNamedHdrIsNotReadAsRadiance) {
  const fs::path png = temp_path("really.png"), hdr = temp_path("renamed.hdr");
  ASSERT_TRUE(save_png(png, Image8(4, 4, 3, 200)).ok());
  fs::copy_file(png, hdr, fs::copy_options::overwrite_existing);
  const Result<ImageF> image = load_image_float(hdr);
  ASSERT_FALSE(image.ok());
  expect_error_naming(image.error().message, hdr, "not a Radiance HDR file");
}

TEST(ImageErrors, UnknownExtensionAndBadWritesAreErrors) {
  const fs::path tiff = temp_path("image.tiff");
  std::ofstream(tiff) << "x";
  const Result<ImageF> image = load_image_float(tiff);
  ASSERT_FALSE(image.ok());
  expect_error_naming(image.error().message, tiff, ".exr");
  const fs::path exr = temp_path("not_8bit.exr");
  ASSERT_TRUE(save_exr(exr, ImageF(2, 2, 3)).ok());
  const Result<Image8> narrow = load_image_8bit(exr);
  ASSERT_FALSE(narrow.ok());
  expect_error_naming(narrow.error().message, exr, ".png");

  const Image8 two_channels(2, 2, 2);
  EXPECT_FALSE(save_png(temp_path("two.png"), two_channels).ok());
  const Image8 rgb(2, 2, 3);
  const fs::path nowhere = temp_path("no_such_folder") / "image.png";
  const Result<void> written = save_png(nowhere, rgb);
  ASSERT_FALSE(written.ok());
  expect_error_naming(written.error().message, nowhere, "");
  EXPECT_FALSE(save_exr(temp_path("no_such_folder") / "image.exr", ImageF(2, 2, 3)).ok());
  EXPECT_FALSE(save_exr(temp_path("empty.exr"), ImageF()).ok());
}

}  // namespace
}  // namespace ictinus
