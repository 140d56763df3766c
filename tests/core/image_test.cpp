// image.hpp's comparisons: the PSNR of two images against its closed form, and the
// wrong pixels, which count a pixel once however many channels are off, alpha not at all.
#include <ictinus/core/image.hpp>

#include <gtest/gtest.h>

#include <cmath>

using namespace ictinus;

TEST(Image, PsnrAndWrongPixelsOfKnownDifferences) {
  const Image8 a(8, 4, 4, 100);
  Image8 b = a;
  EXPECT_TRUE(std::isinf(psnr_rgb(a, b)));
  EXPECT_EQ(pixels_off_by_more_than(a, b, 0), 0u);
  // Every pixel's green one step off: MSE 1/3 over R, G, B.
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 8; ++x) b.at(x, y, 1) = 101;
  EXPECT_NEAR(psnr_rgb(a, b), 10.0 * std::log10(255.0 * 255.0 * 3.0), 1e-9);
  EXPECT_EQ(pixels_off_by_more_than(a, b, 0), 32u);
  EXPECT_EQ(pixels_off_by_more_than(a, b, 1), 0u) << "off by exactly the tolerance: right";
  // A hole: one pixel off in all three channels, and one off in alpha only.
  b = a;
  b.at(2, 1, 0) = 0, b.at(2, 1, 1) = 0, b.at(2, 1, 2) = 255;
  b.at(5, 3, 3) = 0;
  EXPECT_EQ(pixels_off_by_more_than(a, b, 16), 1u);
}
