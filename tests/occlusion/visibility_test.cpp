// The GL-free visibility state machine: what each state draws, how results move
// it, that late results keep the state, the eye-inside rule, the frustum reset,
// and the order of the draw list.
#include <ictinus/occlusion/visibility.hpp>

#include <ictinus/core/camera.hpp>

#include <gtest/gtest.h>

#include <algorithm>

#include <vector>

using namespace ictinus;
using namespace ictinus::occlusion;

namespace {

// A camera at the origin looking down -z, and unit boxes along -z at the given distances.
struct Scene {
  Camera camera;
  std::vector<Aabb> boxes;
  Frustum frustum;
  explicit Scene(std::vector<float> distances) {
    camera.eye = vec3(0.0f);
    camera.target = vec3(0, 0, -1);
    camera.z_near = 0.1f;
    camera.z_far = 1000.0f;
    for (float d : distances) boxes.push_back({vec3(-0.5f, -0.5f, -d - 1.0f), vec3(0.5f, 0.5f, -d)});
    frustum = camera.frustum();
  }
};

const DrawEntry* find(std::span<const DrawEntry> draws, std::uint32_t cluster) {
  for (const DrawEntry& d : draws)
    if (d.cluster == cluster) return &d;
  return nullptr;
}

TEST(Visibility, FirstFrameDrawsEverythingInFullWithQueries) {
  Scene s({5, 3, 9});
  VisibilitySet set(3);
  PlanCounts counts;
  const auto draws = set.plan(s.boxes, s.camera.eye, s.frustum, {}, &counts);
  ASSERT_EQ(draws.size(), 3u);
  for (const DrawEntry& d : draws) {
    EXPECT_EQ(d.kind, DrawKind::kFull);
    EXPECT_TRUE(d.query);
  }
  EXPECT_EQ(counts.queries, 3u);
  EXPECT_TRUE(set.query_pending(0) && set.query_pending(1) && set.query_pending(2));
}

TEST(Visibility, NoSamplesMeansProbeNextFrameAndSamplesMeanFullDraw) {
  Scene s({5});
  VisibilitySet set(1);
  (void)set.plan(s.boxes, s.camera.eye, s.frustum, {});
  set.resolve(0, false);
  EXPECT_EQ(set.state(0), ClusterState::kOccluded);
  auto draws = set.plan(s.boxes, s.camera.eye, s.frustum, {});
  ASSERT_EQ(draws.size(), 1u);
  EXPECT_EQ(draws[0].kind, DrawKind::kProbe);
  EXPECT_TRUE(draws[0].query);
  set.resolve(0, true);  // the probe passed: the cluster is back
  draws = set.plan(s.boxes, s.camera.eye, s.frustum, {});
  ASSERT_EQ(draws.size(), 1u);
  EXPECT_EQ(draws[0].kind, DrawKind::kFull);
  EXPECT_TRUE(draws[0].query);
}

TEST(Visibility, LateResultKeepsThePreviousStateAndIssuesNoSecondQuery) {
  Scene s({5, 7});
  VisibilitySet set(2);
  (void)set.plan(s.boxes, s.camera.eye, s.frustum, {});
  set.resolve(1, false);  // cluster 0's result is late
  PlanCounts counts;
  auto draws = set.plan(s.boxes, s.camera.eye, s.frustum, {}, &counts);
  const DrawEntry* late = find(draws, 0);
  ASSERT_NE(late, nullptr);
  EXPECT_EQ(late->kind, DrawKind::kFull) << "a visible cluster with a late result stays drawn";
  EXPECT_FALSE(late->query) << "one query in flight per cluster";
  EXPECT_EQ(counts.queries, 1u);
  // An occluded cluster whose probe result is late draws nothing and stays occluded.
  set.resolve(0, true);
  draws = set.plan(s.boxes, s.camera.eye, s.frustum, {}, &counts);  // cluster 1's probe still pending
  EXPECT_EQ(find(draws, 1), nullptr);
  EXPECT_EQ(counts.skipped, 1u);
  EXPECT_EQ(set.state(1), ClusterState::kOccluded);
  EXPECT_TRUE(set.query_pending(1));
}

TEST(Visibility, EyeInsideBoxForcesAFullDraw) {
  Scene s({5});
  s.boxes.push_back({vec3(-1.0f), vec3(1.0f)});                              // holds the eye
  s.boxes.push_back({vec3(-0.5f, -0.5f, -0.5f), vec3(0.5f, 0.5f, -0.05f)});  // 5 cm ahead: within the margin
  VisibilitySet set(3);
  (void)set.plan(s.boxes, s.camera.eye, s.frustum, {});
  for (std::uint32_t c = 0; c < 3; ++c) set.resolve(c, false);
  PlanCounts counts;
  const auto draws = set.plan(s.boxes, s.camera.eye, s.frustum, {.inside_margin = 0.1f}, &counts);
  ASSERT_NE(find(draws, 1), nullptr);
  EXPECT_EQ(find(draws, 1)->kind, DrawKind::kFull);
  EXPECT_EQ(find(draws, 1)->distance, 0.0f);
  ASSERT_NE(find(draws, 2), nullptr);
  EXPECT_EQ(find(draws, 2)->kind, DrawKind::kFull) << "within inside_margin counts as inside";
  ASSERT_NE(find(draws, 0), nullptr);
  EXPECT_EQ(find(draws, 0)->kind, DrawKind::kProbe);
  EXPECT_EQ(counts.eye_inside, 2u);
}

TEST(Visibility, FullDrawsFrontToBackThenProbesFrontToBack) {
  Scene s({9, 2, 6, 4, 8, 1});
  VisibilitySet set(s.boxes.size());
  (void)set.plan(s.boxes, s.camera.eye, s.frustum, {});
  // Occlude clusters 0 (9 m), 3 (4 m), 5 (1 m).
  for (std::uint32_t c = 0; c < s.boxes.size(); ++c) set.resolve(c, !(c == 0 || c == 3 || c == 5));
  const auto draws = set.plan(s.boxes, s.camera.eye, s.frustum, {});
  const std::vector<std::uint32_t> expected = {1, 2, 4, 5, 3, 0};
  ASSERT_EQ(draws.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    EXPECT_EQ(draws[k].cluster, expected[k]) << "position " << k;
    EXPECT_EQ(draws[k].kind, k < 3 ? DrawKind::kFull : DrawKind::kProbe);
  }
  for (std::size_t k = 1; k < 3; ++k) EXPECT_LT(draws[k - 1].distance, draws[k].distance);
  EXPECT_FLOAT_EQ(draws[0].distance, 2.0f);
}

TEST(Visibility, LeavingTheFrustumResetsToVisibleAndDropsTheStaleResult) {
  Scene s({5});
  VisibilitySet set(1);
  (void)set.plan(s.boxes, s.camera.eye, s.frustum, {});
  set.resolve(0, false);
  (void)set.plan(s.boxes, s.camera.eye, s.frustum, {});  // probe + query in flight
  Camera away = s.camera;
  away.target = vec3(0, 0, 1);
  PlanCounts counts;
  EXPECT_TRUE(set.plan(s.boxes, away.eye, away.frustum(), {}, &counts).empty());
  EXPECT_EQ(counts.outside, 1u);
  set.resolve(0, false);  // the probe from before leaving arrives late: ignored
  EXPECT_EQ(set.state(0), ClusterState::kVisible);
  const auto draws = set.plan(s.boxes, s.camera.eye, s.frustum, {});
  ASSERT_EQ(draws.size(), 1u);
  EXPECT_EQ(draws[0].kind, DrawKind::kFull) << "re-entering the view draws at once";
}

TEST(Visibility, ClustersDrawnElsewhereAreNotPlannedAndReturnVisible) {
  // Cluster 1 is drawn from a coarse buffer for a while (not a candidate): nothing is
  // planned for it, and an occluded verdict from before must not hide it when it returns.
  Scene s({5, 8});
  VisibilitySet set(2);
  (void)set.plan(s.boxes, s.camera.eye, s.frustum, {});
  set.resolve(0, true);
  set.resolve(1, false);
  (void)set.plan(s.boxes, s.camera.eye, s.frustum, {});  // cluster 1: probe, query in flight
  const std::vector<std::uint8_t> only_first{1, 0};
  PlanCounts counts;
  const auto draws = set.plan(s.boxes, s.camera.eye, s.frustum, {}, &counts, only_first);
  ASSERT_EQ(draws.size(), 1u);
  EXPECT_EQ(draws[0].cluster, 0u);
  EXPECT_EQ(counts.elsewhere, 1u);
  EXPECT_EQ(counts.outside, 0u);
  set.resolve(1, false);  // the probe from before arrives late: ignored
  EXPECT_EQ(set.state(1), ClusterState::kVisible);
  const auto back = set.plan(s.boxes, s.camera.eye, s.frustum, {});
  const DrawEntry* returned = find(back, 1);
  ASSERT_NE(returned, nullptr);
  EXPECT_EQ(returned->kind, DrawKind::kFull) << "a cluster that becomes a candidate again draws at once";
}

TEST(Visibility, DisabledOcclusionDrawsAllInFrustumFrontToBackWithoutQueries) {
  Scene s({7, 3});
  s.boxes.push_back({vec3(-0.5f, -0.5f, 3.0f), vec3(0.5f, 0.5f, 4.0f)});  // behind the camera
  VisibilitySet set(3);
  (void)set.plan(s.boxes, s.camera.eye, s.frustum, {});
  set.resolve(0, false);
  set.resolve(1, false);
  set.resolve(2, false);
  const auto draws = set.plan(s.boxes, s.camera.eye, s.frustum, {.occlusion = false});
  ASSERT_EQ(draws.size(), 2u);
  EXPECT_EQ(draws[0].cluster, 1u);
  EXPECT_EQ(draws[1].cluster, 0u);
  for (const DrawEntry& d : draws) {
    EXPECT_EQ(d.kind, DrawKind::kFull);
    EXPECT_FALSE(d.query);
  }
}

TEST(Visibility, ProbeVisibleQueriesEveryClustersBoxAfterTheFullDraws) {
  Scene s({5, 2, 8});
  s.boxes.push_back({vec3(-1.0f), vec3(1.0f)});  // holds the eye: its box would be clipped
  VisibilitySet set(s.boxes.size());
  const VisibilityOptions options{.probe_visible = true};
  PlanCounts counts;
  const auto draws = set.plan(s.boxes, s.camera.eye, s.frustum, options, &counts);
  // Four full draws (front to back), none with a query but the one holding the eye,
  // then the probes of the other three, front to back, each with a query.
  ASSERT_EQ(draws.size(), 7u);
  const std::vector<std::uint32_t> expected = {3, 1, 0, 2, 1, 0, 2};
  for (std::size_t k = 0; k < draws.size(); ++k) {
    EXPECT_EQ(draws[k].cluster, expected[k]) << "position " << k;
    EXPECT_EQ(draws[k].kind, k < 4 ? DrawKind::kFull : DrawKind::kProbe);
    EXPECT_EQ(draws[k].query, k == 0 || k >= 4) << "position " << k;
  }
  EXPECT_EQ(counts.queries, 4u);
  // The probe's result drives the state exactly as in the talk's scheme.
  set.resolve(2, false);
  set.resolve(0, true);
  const auto next = set.plan(s.boxes, s.camera.eye, s.frustum, options);
  EXPECT_EQ(find(next, 2)->kind, DrawKind::kProbe);
  EXPECT_EQ(find(next, 0)->kind, DrawKind::kFull);
}

TEST(Visibility, ForgetMakesEveryClusterVisibleAndIgnoresPendingResults) {
  const Scene s({4.0f, 10.0f});
  VisibilitySet v(2);
  v.plan(s.boxes, s.camera.eye, s.frustum, {});
  v.resolve(0, true);
  v.resolve(1, false);                           // hidden
  v.plan(s.boxes, s.camera.eye, s.frustum, {});  // cluster 1: a probe, its query pending
  ASSERT_TRUE(v.query_pending(1));
  v.forget();
  EXPECT_EQ(v.state(1), ClusterState::kVisible);
  v.resolve(1, false);  // the stale result
  EXPECT_EQ(v.state(1), ClusterState::kVisible) << "a result issued before forget() is dropped";
  const auto draws = v.plan(s.boxes, s.camera.eye, s.frustum, {});
  EXPECT_EQ(std::count_if(draws.begin(), draws.end(), [](const DrawEntry& d) { return d.kind == DrawKind::kFull; }),
            2);
}

TEST(Visibility, DistanceToBoxIsToTheNearestPoint) {
  const Aabb box{vec3(1, 1, 1), vec3(2, 3, 4)};
  EXPECT_FLOAT_EQ(distance_to_box(box, vec3(1.5f, 2, 2)), 0.0f);
  EXPECT_FLOAT_EQ(distance_to_box(box, vec3(0, 2, 2)), 1.0f);
  EXPECT_FLOAT_EQ(distance_to_box(box, vec3(5, 6, 8)), std::sqrt(9.0f + 9.0f + 16.0f));
}

}  // namespace
