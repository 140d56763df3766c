// two_pass.hpp, the bookkeeping of two-pass occlusion culling: who is drawn first,
// who second, and what is remembered for the next frame.
#include <ictinus/occlusion/two_pass.hpp>

#include <gtest/gtest.h>

#include <vector>

using namespace ictinus::occlusion;

namespace {

TEST(TwoPassVisibility, DrawsLastFramesVisibleFirstAndTestsTheRest) {
  TwoPassVisibility v(6);
  const std::uint32_t all[] = {0, 1, 2, 3, 4};
  EXPECT_TRUE(v.begin_frame(all).empty()) << "the first frame knows nothing: everything is tested";
  const std::uint8_t flags1[] = {1, 0, 1, 0, 1};
  const auto second1 = v.end_frame(flags1);
  EXPECT_EQ(std::vector<std::uint32_t>(second1.begin(), second1.end()), (std::vector<std::uint32_t>{0, 2, 4}));
  EXPECT_EQ(v.counts().hidden, 2u);
  // Cluster 5 joins the candidates and 4 leaves them.
  const std::uint32_t next[] = {5, 3, 2, 1, 0};
  const auto first2 = v.begin_frame(next);
  EXPECT_EQ(std::vector<std::uint32_t>(first2.begin(), first2.end()), (std::vector<std::uint32_t>{2, 0}));
  const std::uint8_t flags2[] = {1, 1, 0, 0, 1};  // 2 drawn first but now hidden; 5 and 3 show
  const auto second2 = v.end_frame(flags2);
  EXPECT_EQ(std::vector<std::uint32_t>(second2.begin(), second2.end()), (std::vector<std::uint32_t>{5, 3}));
  EXPECT_EQ(v.counts().first, 2u);
  EXPECT_EQ(v.counts().second, 2u);
  EXPECT_TRUE(v.visible(5) && v.visible(3) && v.visible(0));
  EXPECT_FALSE(v.visible(2) || v.visible(1) || v.visible(4));
  const auto first3 = v.begin_frame(next);
  EXPECT_EQ(std::vector<std::uint32_t>(first3.begin(), first3.end()), (std::vector<std::uint32_t>{5, 3, 0}));
  EXPECT_EQ(v.end_frame({}).size(), 2u) << "no flags: untested, so visible: 2 and 1 come in the second pass";
  // Cluster 4 was visible two frames ago, not last frame: tested, not drawn first.
  const std::uint32_t with_4[] = {4, 5};
  const auto first4 = v.begin_frame(with_4);
  EXPECT_EQ(std::vector<std::uint32_t>(first4.begin(), first4.end()), (std::vector<std::uint32_t>{5}));
}

}  // namespace
