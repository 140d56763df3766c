// The header-only texture LOD math: the blend weight is exact at the ends of a
// morph (where a buffer switch happens), continuous in between, and the texel
// count of each LOD is a quarter of the finer one's.
#include <ictinus/pb_texture/texture_lod.hpp>

#include <gtest/gtest.h>

#include <cmath>

using namespace ictinus::pb_texture;

TEST(PbTextureLod, BlendWeightIsExactAtTheEndsOfAMorph) {
  for (int lod = 0; lod < 8; ++lod) {
    const float one = float(lod) + 1.0f, zero = float(lod);
    // One ulp either side, what interpolating a constant can give.
    EXPECT_EQ(blend_weight(std::nextafter(one, 0.0f), lod), 1.0f) << lod;
    EXPECT_EQ(blend_weight(std::nextafter(one, 100.0f), lod), 1.0f) << lod;
    EXPECT_EQ(blend_weight(std::nextafter(zero, 100.0f), lod), 0.0f) << lod;
    EXPECT_EQ(blend_weight(std::nextafter(zero, -1.0f), lod), 0.0f) << lod;
    EXPECT_EQ(mip_level(std::nextafter(one, 0.0f), lod), one) << lod;
  }
}

TEST(PbTextureLod, BlendWeightFollowsTheMorphWithin2Pow17) {
  for (int lod = 0; lod < 5; ++lod)
    for (int i = 0; i <= 1000; ++i) {
      const float t = float(i) / 1000.0f;
      EXPECT_NEAR(blend_weight(float(lod) + t, lod), t, 1.0f / 131072.0f + 1e-6f);
    }
  // Monotonic: a growing distance never lowers the weight.
  float last = 0.0f;
  for (int i = 0; i <= 100000; ++i) {
    const float w = blend_weight(2.0f + float(i) / 100000.0f, 2);
    EXPECT_GE(w, last);
    last = w;
  }
}

TEST(PbTextureLod, EachLodHasAQuarterOfTheTexels) {
  for (const int size : {16, 64, 256, 1024})
    for (int lod = 1; (size >> lod) > 0; ++lod) EXPECT_EQ(4 * lod_texels(size, lod), lod_texels(size, lod - 1));
}
