// ictinus/occlusion/visibility.hpp: the per-cluster visibility state machine of
// occlusion-query culling, without GL. Runtime header: GLM + core only; every
// buffer is sized once by reset(), plan() and resolve() allocate nothing.
//
// After the talk's slide "Occlusion Query Geometry Culling" (Sander & Mitchell,
// SIGGRAPH 2006): each cluster drawn is tested with an occlusion query; if any
// sample passed it is drawn next frame, if none, next frame draws only its cheap
// probe (its bounding box, colour and depth writes off), again with a query.
// Unlike the coherent hierarchical variants (Bittner et al., "Coherent
// Hierarchical Culling", EG 2004; Mattausch et al., CHC++, EG 2008) nothing here
// waits for a result inside the frame: a result is read only once available, and
// a cluster whose result is late keeps its previous state (and issues no new query
// until the pending one is read, so each cluster has at most one query in flight).
//
// One frame, for the GL part (or any engine):
//   1. for each cluster with query_pending(): if its query's result is available,
//      resolve(cluster, any_sample_passed); otherwise leave it (late: state kept);
//   2. plan(boxes, eye, frustum): the frame's draw list, full draws front to back
//      then probes (a probe tests against the depth of everything drawn);
//   3. for each entry: begin a query if entry.query, draw the cluster or its box, end it.
#pragma once

#include <ictinus/core/bounds.hpp>
#include <ictinus/core/math.hpp>

#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

namespace ictinus::occlusion {

// What the last read query said about a cluster.
enum class ClusterState : std::uint8_t {
  kVisible,   // drawn in full next frame
  kOccluded,  // only its probe box is drawn next frame
};

enum class DrawKind : std::uint8_t {
  kFull,   // the cluster's own geometry, depth and colour writes on
  kProbe,  // its bounding box, colour and depth writes off
};

struct DrawEntry {
  std::uint32_t cluster = 0;  // index into the boxes given to plan()
  DrawKind kind = DrawKind::kFull;
  bool query = false;     // wrap this draw in an occlusion query (none is pending for the cluster)
  float distance = 0.0f;  // eye to the nearest point of the box; 0 when inside
};

struct VisibilityOptions {
  // false: every cluster in the frustum is drawn in full, front to back, with no
  // query: the reference a culled image is compared against.
  bool occlusion = true;
  // The eye counts as inside a box grown by this much on every side: a box that
  // the near plane cuts would lose the probe's front faces and read as occluded.
  // Set it to at least the camera's near-plane half-diagonal.
  float inside_margin = 0.0f;
  // Probe boxes grow by probe_margin + motion_margin * (the eye's movement since the
  // previous frame) on every side. One frame of latency means a cluster that comes
  // into view behind an occluder's edge is missing until its probe is seen; only
  // translation uncovers what was hidden (rotation reveals nothing new, and frustum
  // entry is handled by the reset to visible), and a box grown with the movement is
  // seen before the cluster itself is. Applied by the GL part (the probe it draws)
  // and by the inside test (a probe box holding the eye counts as the eye inside).
  // With motion_margin > 0 the GL part also drops every result (forget()) in a frame
  // whose movement exceeds the margin the last probes grew by: a sudden speed-up,
  // which the boxes did not cover.
  float probe_margin = 0.0f;
  float motion_margin = 0.0f;
  // A grown box stands in for the views from around the eye only while the movement
  // is small against the distance to the occluders: from a wall 5 m away, rising 8 m
  // reveals what a box grown by 8 m still hid. A movement beyond cut_distance in one
  // frame is a cut: the GL part drops every result and issues no queries that frame
  // (0: no such bound).
  float cut_distance = 0.0f;
  // false (the talk's scheme): a visible cluster's query wraps its own draw.
  // true: a visible cluster is drawn without a query and its (grown) probe box is
  // queried after all full draws, like an occluded one's. The talk's scheme decides
  // "occluded" from the exact geometry, so a cluster hidden by a hair in frame N is
  // missing in frame N + 1 if the camera uncovers it then, however much the probes
  // grow; testing every cluster's grown box makes both transitions equally
  // conservative, for one 12-triangle box per visible cluster.
  bool probe_visible = false;
};

// Counts of one plan().
struct PlanCounts {
  std::uint32_t full = 0;        // clusters drawn in full
  std::uint32_t probes = 0;      // probe boxes drawn (of visible clusters too with probe_visible)
  std::uint32_t skipped = 0;     // occluded with a result pending: nothing drawn
  std::uint32_t outside = 0;     // outside the frustum
  std::uint32_t elsewhere = 0;   // not a candidate this frame (drawn by other means, e.g. a coarse buffer)
  std::uint32_t queries = 0;     // queries to issue
  std::uint32_t eye_inside = 0;  // forced visible: the eye is inside the box
};

// Distance from `eye` to the nearest point of `box`; 0 inside. O(1).
inline float distance_to_box(const Aabb& box, const vec3& eye) {
  const vec3 outside = glm::max(glm::max(box.min - eye, vec3(0.0f)), eye - box.max);
  return glm::length(outside);
}

inline bool eye_inside(const Aabb& box, const vec3& eye, float margin) {
  return glm::all(glm::greaterThanEqual(eye, box.min - margin)) && glm::all(glm::lessThanEqual(eye, box.max + margin));
}

class VisibilitySet {
 public:
  VisibilitySet() = default;
  explicit VisibilitySet(std::size_t cluster_count) { reset(cluster_count); }

  // Sizes every buffer for `cluster_count` clusters (the only allocation) and
  // starts them all visible with no query pending: the first frame draws
  // everything, so nothing can be missing before any result exists.
  void reset(std::size_t cluster_count) {
    state_.assign(cluster_count, ClusterState::kVisible);
    pending_.assign(cluster_count, 0);
    ignore_result_.assign(cluster_count, 0);
    draws_.resize(2 * cluster_count);  // a full draw and a probe per cluster at most
    count_ = 0;
  }

  std::size_t size() const { return state_.size(); }
  ClusterState state(std::uint32_t cluster) const { return state_[cluster]; }
  bool query_pending(std::uint32_t cluster) const { return pending_[cluster] != 0; }

  // The result of the pending query of `cluster`: any sample passed or not.
  // Precondition: query_pending(cluster). A result of a query issued before the
  // cluster left the frustum is dropped (the cluster stays visible, see plan()).
  void resolve(std::uint32_t cluster, bool any_sample_passed) {
    pending_[cluster] = 0;
    if (ignore_result_[cluster]) {
      ignore_result_[cluster] = 0;
      return;
    }
    state_[cluster] = any_sample_passed ? ClusterState::kVisible : ClusterState::kOccluded;
  }

  // Drops what the queries said: every cluster visible again, and the results still
  // pending are ignored when they come (a camera cut, where they no longer hold).
  void forget() {
    for (std::size_t i = 0; i < state_.size(); ++i) {
      state_[i] = ClusterState::kVisible;
      if (pending_[i]) ignore_result_[i] = 1;
    }
  }

  // Plans one frame. `boxes[i]` is cluster i's world box (boxes.size() == size()).
  // Clusters outside `frustum` are not drawn and become visible, so one that
  // re-enters the view is drawn at once rather than a frame late. A cluster whose
  // box holds the eye is drawn in full whatever its state: its probe would be
  // clipped by the near plane. An occluded cluster whose query is still pending
  // draws nothing (its probe would give no new information); a visible one draws
  // in full without a query. Returns the draw list (valid until the next plan()):
  // full draws front to back, then probes front to back. O(n log n), no allocation.
  // `candidates` (empty: every cluster; else one flag per cluster): a cluster whose
  // flag is 0 is drawn by other means this frame (say, from a coarse buffer) and is
  // treated like one outside the frustum: not planned, and visible when it returns.
  std::span<const DrawEntry> plan(std::span<const Aabb> boxes, const vec3& eye, const Frustum& frustum,
                                  const VisibilityOptions& options, PlanCounts* counts = nullptr,
                                  std::span<const std::uint8_t> candidates = {}) {
    PlanCounts c;
    std::size_t full = 0, probes = 0;
    const std::size_t n = std::min(boxes.size(), state_.size());
    const std::size_t last = draws_.size() - 1;
    // Full draws fill draws_ from the front, probes from the back.
    for (std::size_t i = 0; i < n; ++i) {
      const auto cluster = static_cast<std::uint32_t>(i);
      const Aabb& box = boxes[i];
      const bool elsewhere = !candidates.empty() && candidates[i] == 0;
      if (elsewhere || !frustum.visible(box)) {
        state_[i] = ClusterState::kVisible;
        if (pending_[i]) ignore_result_[i] = 1;
        ++(elsewhere ? c.elsewhere : c.outside);
        continue;
      }
      const float distance = distance_to_box(box, eye);
      if (!options.occlusion) {
        draws_[full++] = {cluster, DrawKind::kFull, false, distance};
        continue;
      }
      const bool inside = eye_inside(box, eye, options.inside_margin);
      if (inside) {
        ++c.eye_inside;
        state_[i] = ClusterState::kVisible;
      }
      const bool query = pending_[i] == 0;
      if (state_[i] == ClusterState::kVisible) {
        const bool probe = options.probe_visible && !inside;  // a box holding the eye is clipped: test the geometry
        draws_[full++] = {cluster, DrawKind::kFull, query && !probe, distance};
        if (probe && query) draws_[last - probes++] = {cluster, DrawKind::kProbe, true, distance};
      } else if (query) {
        draws_[last - probes++] = {cluster, DrawKind::kProbe, true, distance};
      } else {
        ++c.skipped;
        continue;
      }
      if (query) {
        pending_[i] = 1;
        ++c.queries;
      }
    }
    // Move the probes down next to the full draws.
    if (probes > 0) std::move(draws_.end() - probes, draws_.end(), draws_.begin() + full);
    const auto nearer = [](const DrawEntry& a, const DrawEntry& b) {
      return a.distance < b.distance || (a.distance == b.distance && a.cluster < b.cluster);
    };
    std::sort(draws_.begin(), draws_.begin() + full, nearer);
    std::sort(draws_.begin() + full, draws_.begin() + full + probes, nearer);
    count_ = full + probes;
    c.full = static_cast<std::uint32_t>(full);
    c.probes = static_cast<std::uint32_t>(probes);
    if (counts) *counts = c;
    return {draws_.data(), count_};
  }

  // The list of the last plan().
  std::span<const DrawEntry> draws() const { return {draws_.data(), count_}; }

 private:
  std::vector<ClusterState> state_;
  std::vector<std::uint8_t> pending_;        // a query is in flight
  std::vector<std::uint8_t> ignore_result_;  // it was issued before the cluster left the frustum
  std::vector<DrawEntry> draws_;
  std::size_t count_ = 0;
};

}  // namespace ictinus::occlusion
