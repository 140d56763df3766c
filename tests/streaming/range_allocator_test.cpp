// RangeAllocator against an element-by-element model: allocations never overlap and
// stay inside the capacity, freed neighbours merge (all freed is one range again),
// and first fit reuses the lowest hole.
#include <ictinus/streaming/range_allocator.hpp>

#include <gtest/gtest.h>

#include <random>
#include <vector>

using ictinus::streaming::RangeAllocator;

namespace {

TEST(RangeAllocator, RandomChurnNeverOverlapsAndMergesBackToOneRange) {
  constexpr std::uint64_t kCapacity = 4096;
  RangeAllocator a(kCapacity);
  std::vector<int> owner(kCapacity, -1);  // the model: which allocation holds each element
  struct Live {
    std::uint64_t offset, size;
  };
  std::vector<Live> live;
  std::mt19937 rng(7);
  for (int step = 0; step < 20000; ++step) {
    if (live.empty() || rng() % 3 != 0) {
      const std::uint64_t size = 1 + rng() % 200;
      const auto offset = a.allocate(size);
      // A fit exists in the model iff the allocator finds one (first fit finds any hole that fits).
      std::uint64_t run = 0;
      bool fits = false;
      for (std::uint64_t i = 0; i < kCapacity && !fits; ++i) fits = (run = owner[i] < 0 ? run + 1 : 0) >= size;
      ASSERT_EQ(offset.has_value(), fits) << "step " << step;
      if (!offset) continue;
      ASSERT_LE(*offset + size, kCapacity);
      for (std::uint64_t i = *offset; i < *offset + size; ++i) {
        ASSERT_EQ(owner[i], -1) << "element " << i << " given twice";
        owner[i] = step;
      }
      live.push_back({*offset, size});
    } else {
      const std::size_t k = rng() % live.size();
      a.release(live[k].offset, live[k].size);
      for (std::uint64_t i = live[k].offset; i < live[k].offset + live[k].size; ++i) owner[i] = -1;
      live[k] = live.back();
      live.pop_back();
    }
    std::uint64_t used = 0;
    for (const Live& l : live) used += l.size;
    ASSERT_EQ(a.used(), used);
  }
  for (const Live& l : live) a.release(l.offset, l.size);
  EXPECT_TRUE(a.empty());
  EXPECT_EQ(a.free_ranges(), 1u) << "every freed neighbour merged";
  EXPECT_EQ(a.allocate(kCapacity), 0u) << "the whole capacity in one piece again";
}

TEST(RangeAllocator, FirstFitReusesTheLowestHole) {
  RangeAllocator a(100);
  const auto x = a.allocate(10), y = a.allocate(10), z = a.allocate(10);
  ASSERT_TRUE(x && y && z);
  a.release(*x, 10);
  a.release(*z, 10);
  EXPECT_EQ(a.allocate(5), 0u);
  EXPECT_EQ(a.allocate(5), 5u);
  EXPECT_EQ(a.allocate(60), 20u) << "z's hole merged with the free tail";
  EXPECT_FALSE(a.allocate(21));
  EXPECT_EQ(a.allocate(20), 80u);
  EXPECT_FALSE(a.allocate(0));
}

}  // namespace
