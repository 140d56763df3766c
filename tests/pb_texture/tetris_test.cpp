// Tetris packing (pack.hpp): placed charts never overlap and stay inside the
// atlas (checked by painting every rotated mask into an occupancy grid), the
// rotations are exact texel permutations, squares of known size tile perfectly,
// the atlas never beats the area and longest-side bounds, the packing is
// deterministic, and degenerate inputs give an empty atlas or a clear error.
#include <ictinus/pb_texture/pack.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace ictinus;
using namespace ictinus::pb_texture;

namespace {

ChartMask rectangle(int w, int h) {
  ChartMask m;
  m.width = w;
  m.height = h;
  m.bits.assign(std::size_t(w) * std::size_t(h), 1);
  return m;
}

// A random blob: a filled ellipse-ish shape with notches, every row and column of its box touched.
ChartMask blob(std::mt19937& rng) {
  std::uniform_int_distribution<int> side(2, 24);
  ChartMask m = rectangle(side(rng), side(rng));
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const float skew = u(rng);
  for (int y = 0; y < m.height; ++y)
    for (int x = 0; x < m.width; ++x) {
      const float fx = (float(x) + 0.5f) / float(m.width) - 0.5f, fy = (float(y) + 0.5f) / float(m.height) - 0.5f;
      const bool inside = fx * fx + fy * fy < 0.25f + 0.2f * skew * fx || (x == m.width / 2) || (y == m.height / 2);
      m.bits[std::size_t(y) * std::size_t(m.width) + std::size_t(x)] = inside && u(rng) > 0.05f ? 1 : 0;
    }
  m.bits[std::size_t(m.height / 2) * std::size_t(m.width) + std::size_t(m.width / 2)] = 1;
  return m;
}

// Paints every placed chart (its rotated mask, independently rotated here by the
// texel formula of pack.hpp) into a size^2 grid; returns the overlaps and the
// texels outside the atlas.
struct Paint {
  std::size_t overlaps = 0, outside = 0, painted = 0;
};
Paint paint(std::span<const ChartMask> charts, const Packing& p) {
  Paint out;
  std::vector<int> grid(std::size_t(p.size) * std::size_t(p.size), 0);
  for (std::size_t c = 0; c < charts.size(); ++c) {
    const ChartMask& m = charts[c];
    const Placement& pl = p.placements[c];
    const bool odd = pl.rotation & 1;
    EXPECT_EQ(pl.width, odd ? m.height : m.width);
    EXPECT_EQ(pl.height, odd ? m.width : m.height);
    for (int y = 0; y < m.height; ++y)
      for (int x = 0; x < m.width; ++x) {
        if (!m.at(x, y)) continue;
        int rx = x, ry = y;
        for (int r = 0; r < pl.rotation; ++r) {  // one quarter turn: (x, y) -> (H-1-y, x) in a W x H frame
          const int frame_h = (r & 1) ? m.width : m.height;
          const int nx = frame_h - 1 - ry;
          ry = rx;
          rx = nx;
        }
        const int ax = pl.x + rx, ay = pl.y + ry;
        if (ax < 0 || ay < 0 || ax >= p.size || ay >= p.size) {
          ++out.outside;
          continue;
        }
        int& cell = grid[std::size_t(ay) * std::size_t(p.size) + std::size_t(ax)];
        out.overlaps += cell != 0;
        ++cell;
        ++out.painted;
      }
  }
  return out;
}

TEST(TetrisPacking, RandomChartsNeverOverlapAndStayInside) {
  std::mt19937 rng(7);
  std::vector<ChartMask> charts;
  for (int i = 0; i < 150; ++i) charts.push_back(blob(rng));
  for (bool rotations : {false, true}) {
    auto packing = tetris_pack(charts, {.rotations = rotations});
    ASSERT_TRUE(packing.ok()) << packing.error().message;
    const Paint p = paint(charts, *packing);
    EXPECT_EQ(p.overlaps, 0u);
    EXPECT_EQ(p.outside, 0u);
    EXPECT_EQ(p.painted, packing->chart_texels);
    std::size_t texels = 0;
    for (const auto& c : charts) texels += c.texels();
    EXPECT_EQ(packing->chart_texels, texels);
    EXPECT_GT(packing->efficiency(), 0.0);
    EXPECT_LE(packing->efficiency(), 1.0);
    if (!rotations) {
      for (const Placement& pl : packing->placements) {
        EXPECT_EQ(pl.rotation, 0);
      }
    }
  }
}

TEST(TetrisPacking, RotationsAreExactTexelPermutations) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const ChartMask m = blob(rng);
    for (int r = 0; r < 4; ++r) {
      const ChartMask turned = rotate_mask(m, r);
      ASSERT_EQ(turned.width, (r & 1) ? m.height : m.width);
      ASSERT_EQ(turned.height, (r & 1) ? m.width : m.height);
      EXPECT_EQ(turned.texels(), m.texels());
      for (int y = 0; y < m.height; ++y)
        for (int x = 0; x < m.width; ++x) {
          const ivec2 t = rotate_texel({x, y}, m.width, m.height, r);
          ASSERT_EQ(turned.at(t.x, t.y), m.at(x, y));
          // The texel's centre goes to the rotated texel's centre: points and texels agree.
          const vec2 c = rotate_point({float(x) + 0.5f, float(y) + 0.5f}, m.width, m.height, r);
          EXPECT_EQ(c, vec2(float(t.x) + 0.5f, float(t.y) + 0.5f));
        }
    }
    // Quarter turns compose: four give the identity, two give the half turn.
    EXPECT_EQ(rotate_mask(rotate_mask(m, 1), 1).bits, rotate_mask(m, 2).bits);
    ChartMask four = m;
    for (int i = 0; i < 4; ++i) four = rotate_mask(four, 1);
    EXPECT_EQ(four.bits, m.bits);
    EXPECT_EQ(four.width, m.width);
  }
  // An L of known shape turned a quarter counter-clockwise (texel (x, y) -> (1 - y, x)).
  ChartMask l = rectangle(3, 2);
  l.bits = {1, 1, 1, 1, 0, 0};  // row 0: xxx, row 1: x..
  const ChartMask q = rotate_mask(l, 1);
  EXPECT_EQ(q.bits, (std::vector<std::uint8_t>{1, 1, 0, 1, 0, 1}));  // rows: xx / .x / .x
}

TEST(TetrisPacking, EqualSquaresTilePerfectly) {
  // n^2 squares of side k: the waste criterion fills rows left to right with no gap,
  // so the atlas is exactly n k wide and the efficiency exactly 1.
  for (int n : {1, 3, 7})
    for (int k : {1, 4, 9}) {
      std::vector<ChartMask> charts(std::size_t(n * n), rectangle(k, k));
      auto packing = tetris_pack(charts);
      ASSERT_TRUE(packing.ok()) << packing.error().message;
      EXPECT_EQ(packing->size, n * k);
      EXPECT_DOUBLE_EQ(packing->efficiency(), 1.0);
      EXPECT_EQ(paint(charts, *packing).overlaps, 0u);
    }
}

TEST(TetrisPacking, RectanglesRespectTheAreaBounds) {
  // Dominoes 2k x k: with rotations they tile a square of side 2k m exactly; Tetris
  // must not need more than one extra domino row (efficiency >= (2m / (2m + 1))^2 ~ 0.8 for m = 4).
  const int k = 5, m = 4;
  std::vector<ChartMask> dominoes(std::size_t(2 * m * m), rectangle(2 * k, k));
  auto packing = tetris_pack(dominoes);
  ASSERT_TRUE(packing.ok()) << packing.error().message;
  EXPECT_GE(packing->size, 2 * k * m);  // the area bound
  EXPECT_LE(packing->size, (2 * m + 1) * k);
  EXPECT_EQ(paint(dominoes, *packing).overlaps, 0u);

  // Mixed rectangles: never smaller than the area bound or the longest side.
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> side(1, 40);
  std::vector<ChartMask> mixed;
  std::size_t area = 0;
  int longest = 0;
  for (int i = 0; i < 80; ++i) {
    mixed.push_back(rectangle(side(rng), side(rng)));
    area += mixed.back().texels();
    longest = std::max({longest, mixed.back().width, mixed.back().height});
  }
  auto mixed_packing = tetris_pack(mixed);
  ASSERT_TRUE(mixed_packing.ok()) << mixed_packing.error().message;
  EXPECT_GE(mixed_packing->size, int(std::ceil(std::sqrt(double(area)))));
  EXPECT_GE(mixed_packing->size, longest);
  EXPECT_EQ(paint(mixed, *mixed_packing).overlaps, 0u);
  EXPECT_EQ(paint(mixed, *mixed_packing).outside, 0u);
  EXPECT_GE(mixed_packing->efficiency(), 0.6) << "random rectangles, Tetris with rotations";
}

TEST(TetrisPacking, Deterministic) {
  std::mt19937 rng(5);
  std::vector<ChartMask> charts;
  for (int i = 0; i < 60; ++i) charts.push_back(blob(rng));
  auto a = tetris_pack(charts), b = tetris_pack(charts);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->size, b->size);
  for (std::size_t c = 0; c < charts.size(); ++c) {
    EXPECT_EQ(a->placements[c].x, b->placements[c].x);
    EXPECT_EQ(a->placements[c].y, b->placements[c].y);
    EXPECT_EQ(a->placements[c].rotation, b->placements[c].rotation);
  }
}

TEST(TetrisPacking, DegenerateInputs) {
  auto empty = tetris_pack({});
  ASSERT_TRUE(empty.ok());
  EXPECT_EQ(empty->size, 0);
  EXPECT_TRUE(empty->placements.empty());
  EXPECT_EQ(empty->efficiency(), 0.0);

  const ChartMask one[] = {rectangle(5, 3)};
  auto single = tetris_pack(one);
  ASSERT_TRUE(single.ok()) << single.error().message;
  EXPECT_EQ(single->size, 5);  // the longest side; 15 texels would fit 4^2 by area alone
  EXPECT_EQ(single->placements[0].x, 0);
  EXPECT_EQ(single->placements[0].y, 0);

  const ChartMask huge[] = {rectangle(3, 300)};
  auto too_big = tetris_pack(huge, {.max_size = 256});
  ASSERT_FALSE(too_big.ok());
  EXPECT_NE(too_big.error().message.find("chart 0"), std::string::npos) << too_big.error().message;
  EXPECT_NE(too_big.error().message.find("larger than any atlas"), std::string::npos) << too_big.error().message;

  // Many charts, each small enough, that together fit no allowed atlas.
  std::vector<ChartMask> many(100, rectangle(8, 8));
  auto overfull = tetris_pack(many, {.max_size = 40});
  ASSERT_FALSE(overfull.ok());
  EXPECT_NE(overfull.error().message.find("fit no atlas"), std::string::npos) << overfull.error().message;

  // The largest allowed side is tried too: 100 squares of 8 tile 80^2 exactly.
  auto exact = tetris_pack(many, {.max_size = 80});
  ASSERT_TRUE(exact.ok()) << exact.error().message;
  EXPECT_EQ(exact->size, 80);

  ChartMask bad = rectangle(4, 4);
  bad.bits.pop_back();
  const ChartMask bad_list[] = {rectangle(2, 2), bad};
  auto wrong = tetris_pack(bad_list);
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.error().message.find("chart 1"), std::string::npos) << wrong.error().message;

  ChartMask hollow = rectangle(3, 3);
  std::fill(hollow.bits.begin(), hollow.bits.end(), 0);
  const ChartMask hollow_list[] = {hollow};
  EXPECT_FALSE(tetris_pack(hollow_list).ok());
  EXPECT_FALSE(tetris_pack(one, {.growth = 1.0f}).ok());
}

}  // namespace
