// streaming runtime: the talk's priorities, budgets held every frame, LRU among
// equals, the fallback that never leaves a hole, and LOD control that settles.
#include <ictinus/streaming/lod_control.hpp>
#include <ictinus/streaming/residency.hpp>

#include <gtest/gtest.h>

#include <random>

using namespace ictinus;
using namespace ictinus::streaming;

namespace {

Residency make(std::uint32_t clusters, int lods, std::uint64_t size, const ResidencyOptions& options) {
  Residency r;
  const std::vector<std::uint64_t> sizes(std::size_t{clusters} * std::size_t(lods), size);
  r.reset(clusters, lods, sizes, sizes, options);
  return r;
}

TEST(Residency, PrioritiesFollowTheTalksThresholds) {
  Residency r = make(1, 5, 1, {});
  // (continuous LOD, expected priority of LODs 0..4) with e_video = 0.75, e_system = 1.0,
  // measured to each buffer's range [l, l + 1].
  const struct {
    float cl;
    int p[5];
  } cases[] = {{2.3f, {0, 2, 3, 2, 0}}, {2.9f, {0, 1, 3, 2, 0}}, {2.0f, {1, 2, 3, 1, 0}},
               {2.2f, {0, 2, 3, 1, 0}}, {0.0f, {3, 1, 0, 0, 0}}, {4.0f, {0, 0, 1, 2, 3}}};
  for (const auto& c : cases) {
    r.want(0, c.cl);
    r.plan(1);
    for (int lod = 0; lod < 5; ++lod)
      EXPECT_EQ(r.priority(r.index(0, lod)), c.p[lod]) << "cl " << c.cl << " LOD " << lod;
  }
}

TEST(Residency, InstancesShareResidencyAtTheirHighestPriority) {
  Residency r = make(1, 5, 1, {});
  r.want(0, 0.5f);  // a near instance
  r.want(0, 3.0f);  // a far one
  r.plan(1);
  const int expected[5] = {3, 2, 2, 3, 1};
  for (int lod = 0; lod < 5; ++lod) EXPECT_EQ(r.priority(r.index(0, lod)), expected[lod]) << "LOD " << lod;
  r.plan(2);  // nobody asked this frame: nothing is wanted
  for (int lod = 0; lod < 5; ++lod) EXPECT_EQ(r.priority(r.index(0, lod)), 0);
}

TEST(Residency, ContinuousLodIsTheBandPlusPositionInIt) {
  const LodBands bands{.k = 2.0f, .s = 0.5f, .lod_count = 4};  // bands [0,2) [2,4) [4,8) [8,inf)
  const Sphere s{{0, 0, 0}, 0.0f};
  EXPECT_FLOAT_EQ(continuous_lod(bands, s, {1, 0, 0}), 0.5f);
  EXPECT_FLOAT_EQ(continuous_lod(bands, s, {3, 0, 0}), 1.5f);
  EXPECT_FLOAT_EQ(continuous_lod(bands, s, {6, 0, 0}), 2.5f);
  EXPECT_FLOAT_EQ(continuous_lod(bands, s, {100, 0, 0}), 3.0f);
  // Its integer part is the LOD pb_geometry draws, everywhere.
  for (float d = 0.0f; d < 20.0f; d += 0.013f) {
    const Sphere c{{d, 0, 0}, 0.3f};
    EXPECT_EQ(int(continuous_lod(bands, c, {0, 0, 0})), bands.cluster_lod(c, {0, 0, 0})) << d;
  }
}

// Checks the accounting: used bytes are exactly the resident (and loading) buffers.
void expect_consistent(const Residency& r, std::uint32_t clusters, int lods, std::uint64_t size,
                       const ResidencyOptions& o) {
  std::uint64_t system = 0, video = 0;
  for (std::uint32_t b = 0; b < clusters * std::uint32_t(lods); ++b) {
    system += (r.in_system(b) || r.loading(b)) ? size : 0;
    video += r.in_video(b) ? size : 0;
  }
  EXPECT_EQ(system, r.system_used());
  EXPECT_EQ(video, r.video_used());
  EXPECT_LE(r.system_used(), o.system_budget);
  EXPECT_LE(r.video_used(), o.video_budget);
}

TEST(Residency, BudgetsHoldEveryFrameOfALongRandomWalk) {
  const std::uint32_t clusters = 60;
  const int lods = 5;
  const std::uint64_t size = 1000;
  ResidencyOptions o;
  o.system_budget = 70 * size;
  o.video_budget = 45 * size;
  o.upload_budget = 6 * size;
  Residency r = make(clusters, lods, size, o);
  std::mt19937 rng(3);
  std::vector<float> cl(clusters, 4.0f);
  std::vector<std::uint32_t> loading;
  std::uint64_t failures = 0, loads = 0;
  for (std::uint64_t frame = 1; frame < 3000; ++frame) {
    // The camera drifts: each cluster's LOD wanders within the range.
    for (std::uint32_t c = 0; c < clusters; ++c) {
      cl[c] = std::clamp(cl[c] + std::uniform_real_distribution<float>(-0.08f, 0.08f)(rng), 0.0f, 4.0f);
      r.want(c, cl[c] >= 3.999f ? 4.0f : cl[c]);
    }
    r.plan(frame);
    for (std::uint32_t b : r.loads()) loading.push_back(b);
    expect_consistent(r, clusters, lods, size, o);
    // Loads finish out of order, a few fail.
    std::shuffle(loading.begin(), loading.end(), rng);
    const std::size_t finish = loading.size() / 2;
    for (std::size_t i = 0; i < finish; ++i) {
      if (rng() % 20 == 0) {
        r.on_load_failed(loading[i]);
        ++failures;
      } else {
        r.on_loaded(loading[i]);
        ++loads;
      }
    }
    loading.erase(loading.begin(), loading.begin() + std::ptrdiff_t(finish));
    expect_consistent(r, clusters, lods, size, o);
    // Never a hole: every cluster draws something, and an active buffer in video memory is drawn.
    r.begin_draw();
    for (std::uint32_t c = 0; c < clusters; ++c) {
      const int lod = r.drawable_lod(c);
      const int active = int(cl[c] >= 3.999f ? 4.0f : cl[c]);
      if (lod >= 0) {
        EXPECT_TRUE(r.in_video(r.index(c, lod)));
      }
      if (r.in_video(r.index(c, active))) {
        EXPECT_EQ(lod, active);
      }
      EXPECT_TRUE(lod < 0 || lod >= active) << "never finer than wanted";
    }
    if (::testing::Test::HasFailure()) FAIL() << "frame " << frame;
  }
  EXPECT_GT(loads, 1000u);
  EXPECT_GT(failures, 10u);
}

TEST(Residency, EvictsTheLeastRecentlyWantedAmongEquals) {
  // Three LODs; only LOD 0 costs anything (100), like a scene whose coarser
  // buffers are tiny. Clusters not wanting LOD 0 sit at the coarsest LOD, 1.0 from
  // LOD 0's range: priority 0 with e_system = 0.5.
  ResidencyOptions o;
  o.e_system = 0.5f;
  o.e_video = 0.25f;
  o.system_budget = 250;  // two LOD 0 buffers
  Residency r;
  const std::vector<std::uint64_t> sizes{100, 0, 0, 100, 0, 0, 100, 0, 0};
  r.reset(3, 3, sizes, sizes, o);
  auto step = [&](std::uint64_t frame, int wanting) {
    for (std::uint32_t c = 0; c < 3; ++c) r.want(c, int(c) == wanting ? 0.0f : 2.0f);
    r.plan(frame);
    for (std::uint32_t b : r.loads()) r.on_loaded(b);
  };
  step(1, 0);
  step(2, 1);
  EXPECT_TRUE(r.in_system(r.index(0, 0)));
  EXPECT_TRUE(r.in_system(r.index(1, 0)));
  step(3, 2);  // needs room: cluster 0's buffer was wanted longest ago
  ASSERT_EQ(r.evicted_system().size(), 1u);
  EXPECT_EQ(r.evicted_system()[0], r.index(0, 0));
  EXPECT_TRUE(r.in_system(r.index(1, 0)));
  EXPECT_TRUE(r.in_system(r.index(2, 0)));
}

TEST(Residency, NeverEvictsSomethingMoreImportant) {
  ResidencyOptions o;
  o.system_budget = 100;  // one buffer
  o.prefetch = true;
  Residency r;
  const std::vector<std::uint64_t> sizes{100, 100};
  r.reset(1, 2, sizes, sizes, o);
  r.want(0, 0.0f);  // LOD 0 active (3), LOD 1 needed soon (1: its range starts 1.0 away)
  r.plan(1);
  ASSERT_EQ(r.loads().size(), 1u);
  EXPECT_EQ(r.loads()[0], r.index(0, 0));  // the active one first
  r.on_loaded(r.loads()[0]);
  r.plan(2);
  EXPECT_TRUE(r.loads().empty()) << "the prefetch must not push out the active buffer";
  EXPECT_TRUE(r.in_system(r.index(0, 0)));
}

TEST(Residency, WithoutPrefetchOnlyActiveBuffersLoad) {
  ResidencyOptions o;
  o.prefetch = false;
  Residency r = make(4, 5, 10, o);
  for (std::uint32_t c = 0; c < 4; ++c) r.want(c, 1.2f);
  r.plan(1);
  for (std::uint32_t b : r.loads()) EXPECT_EQ(r.priority(b), 3);
  EXPECT_EQ(r.loads().size(), 4u);
}

TEST(Residency, FallsBackToCoarserThenToTheCbh) {
  Residency r = make(1, 4, 10, {});
  r.want(0, 1.0f);
  r.plan(1);
  r.begin_draw();
  EXPECT_EQ(r.drawable_lod(0), -1) << "nothing resident: the CBH";
  EXPECT_EQ(r.stats().unavailable, 1u);
  for (std::uint32_t b : r.loads()) r.on_loaded(b);  // LOD 1 (active) and LOD 2 (needed soon) arrive
  r.want(0, 2.0f);                                   // now LOD 2 is active, LOD 3 near
  r.plan(2);                                         // uploads LOD 2 (and others that fit)
  r.want(0, 1.0f);
  r.begin_draw();
  const int lod = r.drawable_lod(0);
  EXPECT_TRUE(lod == 1 || lod == 2) << lod;
  // At the coarsest LOD the CBH is the buffer itself: not an unavailable event.
  Residency far = make(1, 4, 10, {});
  far.want(0, 3.0f);
  far.plan(1);
  far.begin_draw();
  EXPECT_EQ(far.drawable_lod(0), -1);
  EXPECT_EQ(far.stats().unavailable, 0u);
}

TEST(LodControl, SettlesWithinTheBudgetWithoutOscillating) {
  // Video memory wanted grows with k^2 (a surface seen finer out to k).
  const double bytes_per_k2 = 1e6;
  LodControlOptions o;
  o.video_budget = 400'000'000;  // k = 20 is exactly the budget
  o.max_cluster_radius = 0.5f;
  LodController control(o, {.k = 200.0f, .s = 0.5f, .lod_count = 5});
  std::vector<float> ks;
  for (int frame = 0; frame < 600; ++frame) {
    const auto& bands = control.bands();
    ks.push_back(bands.k);
    control.update({.video_bytes = std::uint64_t(bytes_per_k2 * double(bands.k) * double(bands.k))});
  }
  const float k = control.bands().k;
  const double wanted = bytes_per_k2 * double(k) * double(k);
  EXPECT_LE(wanted, double(o.video_budget));
  EXPECT_GE(wanted, double(o.video_budget) * double(o.relax) * 0.95);
  int reversals = 0;
  for (std::size_t i = 2; i < ks.size(); ++i) reversals += (ks[i] - ks[i - 1]) * (ks[i - 1] - ks[i - 2]) < 0.0f;
  EXPECT_EQ(reversals, 0) << "k changed direction";
  EXPECT_EQ(ks.back(), ks[ks.size() - 100]) << "not settled after 500 frames";
}

TEST(LodControl, KeepsTheNoPopBoundAndShrinksSLast) {
  LodControlOptions o;
  o.system_budget = 1;
  o.max_cluster_radius = 2.0f;
  LodController control(o, {.k = 50.0f, .s = 0.5f, .lod_count = 5});
  for (int frame = 0; frame < 1000; ++frame) {
    const auto& b = control.update({.system_bytes = 1000});
    ASSERT_GE(b.k, LodBands::min_k(o.max_cluster_radius, b.s) * 0.9999f) << "frame " << frame;
  }
  EXPECT_FLOAT_EQ(control.bands().s, o.min_s);
  EXPECT_NEAR(control.bands().k, LodBands::min_k(o.max_cluster_radius, o.min_s), 1e-3f);
}

TEST(LodControl, TheScreenBoundsTheBandsWithMemoryToSpare) {
  // Plenty of memory: without a maximum band size the bands would grow without end.
  LodControlOptions o;
  o.video_budget = 1'000'000'000;
  o.max_cluster_radius = 2.0f;
  LodController control(o, {.k = 50.0f, .s = 0.5f, .lod_count = 5});
  control.set_max_k(30.0f);
  for (int frame = 0; frame < 400; ++frame) control.update({.video_bytes = 1000});
  EXPECT_LE(control.bands().k, 30.0f);
  EXPECT_GE(control.bands().k, 30.0f * o.relax * 0.95f);
  EXPECT_FLOAT_EQ(control.bands().s, o.max_s) << "s stays where k alone can meet the bound";
  // Below the no-pop floor at s = 0.5 (8 m), and at min_s (4.4 m): s shrinks to lower
  // it, never past min_s, and k never below it.
  control.set_max_k(3.0f);
  for (int frame = 0; frame < 1000; ++frame) {
    const auto& b = control.update({.video_bytes = 1000});
    ASSERT_GE(b.k, LodBands::min_k(o.max_cluster_radius, b.s) * 0.9999f) << "frame " << frame;
  }
  EXPECT_FLOAT_EQ(control.bands().s, o.min_s);
  EXPECT_NEAR(control.bands().k, LodBands::min_k(o.max_cluster_radius, o.min_s), 1e-3f);
  // A wider screen lets the bands grow again.
  control.set_max_k(60.0f);
  for (int frame = 0; frame < 400; ++frame) control.update({.video_bytes = 1000});
  EXPECT_GE(control.bands().k, 60.0f * o.relax * 0.95f);
  EXPECT_LE(control.bands().k, 60.0f);
}

TEST(LodControl, AFirstViewJumpsToTheScreenBound) {
  LodControlOptions o;
  o.max_cluster_radius = 2.0f;  // floor 8 m at s = 0.5, 4.4 m at min_s
  LodController control(o, {.k = 50.0f, .s = 0.5f, .lod_count = 5});
  control.set_max_k(20.0f);
  control.jump_to_max_k();
  EXPECT_FLOAT_EQ(control.bands().k, 20.0f);
  EXPECT_FLOAT_EQ(control.bands().s, 0.5f) << "k alone meets the bound";
  // Finer too: from the floor (where a controller starts) up to the bound, s at max_s.
  LodController from_floor(o, {.k = 1.0f, .s = 0.2f, .lod_count = 5});
  ASSERT_NEAR(from_floor.bands().k, LodBands::min_k(o.max_cluster_radius, 0.2f), 1e-4f);
  from_floor.set_max_k(40.0f);
  from_floor.jump_to_max_k();
  EXPECT_FLOAT_EQ(from_floor.bands().k, 40.0f);
  EXPECT_FLOAT_EQ(from_floor.bands().s, o.max_s);
  control.set_max_k(6.0f);  // below the floor at s = 0.5: s shrinks just enough
  control.jump_to_max_k();
  EXPECT_NEAR(control.bands().k, 6.0f, 1e-4f);
  EXPECT_NEAR(control.bands().k, LodBands::min_k(o.max_cluster_radius, control.bands().s), 1e-3f);
  EXPECT_GT(control.bands().s, o.min_s);
  control.set_max_k(1.0f);  // below every floor: the floor at min_s
  control.jump_to_max_k();
  EXPECT_FLOAT_EQ(control.bands().s, o.min_s);
  EXPECT_NEAR(control.bands().k, LodBands::min_k(o.max_cluster_radius, o.min_s), 1e-3f);
}

TEST(LodControl, FrameTimeIsABoundToo) {
  LodControlOptions o;
  o.target_ms = 10.0f;
  LodController control(o, {.k = 100.0f, .s = 0.5f, .lod_count = 5});
  for (int frame = 0; frame < 400; ++frame) {
    const float ms = 0.002f * control.bands().k * control.bands().k;  // 10 ms at k ~ 70.7
    control.update({.frame_ms = ms});
  }
  const float ms = 0.002f * control.bands().k * control.bands().k;
  EXPECT_LE(ms, 10.0f);
  EXPECT_GE(ms, 10.0f * o.relax * 0.95f);
}

}  // namespace
