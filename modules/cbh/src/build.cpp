// cbh: the greedy bottom-up tree over cluster spheres and the coarse buffer.
// The talk ("Coarse buffer hierarchy (CBH)"): "Bottom-up greedy merging of
// clusters; priority metric: radius of merged bounding sphere".
#include <ictinus/cbh/build.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <queue>
#include <string>

namespace ictinus::cbh {
namespace {

// The smallest sphere holding spheres a and b, grown by a few ulps so that the
// containment test |c - c_child| + r_child <= r holds in float for both children.
Sphere merge(const Sphere& a, const Sphere& b) {
  const vec3 delta = b.center - a.center;
  const float d = glm::length(delta);
  Sphere s;
  if (d + b.radius <= a.radius) {
    s = a;
  } else if (d + a.radius <= b.radius) {
    s = b;
  } else {
    s.radius = 0.5f * (d + a.radius + b.radius);
    s.center = a.center + delta * ((s.radius - a.radius) / d);
  }
  const float scale = std::max({std::abs(s.center.x), std::abs(s.center.y), std::abs(s.center.z), s.radius});
  s.radius += 8.0f * std::numeric_limits<float>::epsilon() * scale;
  return s;
}

// The k nearest other points of every point in `points`, by a kd-tree (median
// splits, nth_element): O(n log n) build, O(k log n) per query on spread-out data.
class KdTree {
 public:
  explicit KdTree(std::span<const vec3> points) : points_(points), order_(points.size()) {
    std::iota(order_.begin(), order_.end(), 0u);
    build(0, order_.size(), 0);
  }

  // Appends to `out` the indices of the k nearest points to points_[query], itself excluded.
  void nearest(std::uint32_t query, int k, std::vector<std::uint32_t>& out) {
    heap_.clear();
    search(0, order_.size(), 0, points_[query], query, static_cast<std::size_t>(k));
    for (const auto& [dist, id] : heap_) out.push_back(id);
  }

 private:
  void build(std::size_t begin, std::size_t end, int axis) {
    if (end - begin <= kLeafSize) return;
    const std::size_t mid = begin + (end - begin) / 2;
    std::nth_element(order_.begin() + static_cast<std::ptrdiff_t>(begin),
                     order_.begin() + static_cast<std::ptrdiff_t>(mid),
                     order_.begin() + static_cast<std::ptrdiff_t>(end),
                     [&](std::uint32_t a, std::uint32_t b) { return points_[a][axis] < points_[b][axis]; });
    build(begin, mid, (axis + 1) % 3);
    build(mid + 1, end, (axis + 1) % 3);
  }

  void consider(std::uint32_t id, const vec3& q, std::uint32_t query, std::size_t k) {
    if (id == query) return;
    const vec3 d = points_[id] - q;
    const float dist = glm::dot(d, d);
    if (heap_.size() < k) {
      heap_.emplace_back(dist, id);
      std::push_heap(heap_.begin(), heap_.end());
    } else if (dist < heap_.front().first) {
      std::pop_heap(heap_.begin(), heap_.end());
      heap_.back() = {dist, id};
      std::push_heap(heap_.begin(), heap_.end());
    }
  }

  void search(std::size_t begin, std::size_t end, int axis, const vec3& q, std::uint32_t query, std::size_t k) {
    if (end - begin <= kLeafSize) {
      for (std::size_t i = begin; i < end; ++i) consider(order_[i], q, query, k);
      return;
    }
    const std::size_t mid = begin + (end - begin) / 2;
    const std::uint32_t split = order_[mid];
    const float offset = q[axis] - points_[split][axis];
    consider(split, q, query, k);
    const int next = (axis + 1) % 3;
    // The near side first; the far side only if the splitting plane is nearer than the k-th best.
    if (offset < 0.0f) {
      search(begin, mid, next, q, query, k);
      if (heap_.size() < k || offset * offset < heap_.front().first) search(mid + 1, end, next, q, query, k);
    } else {
      search(mid + 1, end, next, q, query, k);
      if (heap_.size() < k || offset * offset < heap_.front().first) search(begin, mid, next, q, query, k);
    }
  }

  static constexpr std::size_t kLeafSize = 8;
  std::span<const vec3> points_;
  std::vector<std::uint32_t> order_;
  std::vector<std::pair<float, std::uint32_t>> heap_;  // max-heap on distance
};

struct Candidate {
  float radius;  // of the merged sphere: the talk's priority
  std::uint32_t a, b;
  bool operator>(const Candidate& o) const {
    // Ties broken by ids so the tree does not depend on the queue's implementation.
    if (radius != o.radius) return radius > o.radius;
    if (a != o.a) return a > o.a;
    return b > o.b;
  }
};

}  // namespace

Hierarchy build_hierarchy(std::span<const Sphere> clusters, std::span<const std::uint32_t> index_counts,
                          const TreeOptions& options) {
  Hierarchy h;
  const auto n = static_cast<std::uint32_t>(clusters.size());
  if (n == 0) return h;
  const int k = std::max(options.neighbours, 1);

  h.nodes.reserve(2 * std::size_t{n} - 1);
  for (const Sphere& s : clusters) h.nodes.push_back({.bounds = s});
  std::vector<std::uint8_t> alive(2 * std::size_t{n} - 1, 0);
  std::fill_n(alive.begin(), n, 1);
  std::vector<std::vector<std::uint32_t>> neighbours(2 * std::size_t{n} - 1);
  std::priority_queue<Candidate, std::vector<Candidate>, std::greater<>> queue;

  auto offer = [&](std::uint32_t a, std::uint32_t b) {
    queue.push({merge(h.nodes[a].bounds, h.nodes[b].bounds).radius, std::min(a, b), std::max(a, b)});
  };
  // Seeds the queue with the k nearest surviving nodes of every surviving node.
  auto seed = [&] {
    std::vector<std::uint32_t> ids;
    std::vector<vec3> centers;
    for (std::uint32_t i = 0; i < h.nodes.size(); ++i)
      if (alive[i]) {
        ids.push_back(i);
        centers.push_back(h.nodes[i].bounds.center);
      }
    KdTree tree(centers);
    std::vector<std::uint32_t> near;
    for (std::uint32_t i = 0; i < ids.size(); ++i) {
      near.clear();
      tree.nearest(i, k, near);
      for (std::uint32_t j : near) {
        // A pair found from both ends is queued twice; the second pop finds it merged.
        neighbours[ids[i]].push_back(ids[j]);
        neighbours[ids[j]].push_back(ids[i]);
        offer(ids[i], ids[j]);
      }
    }
  };

  std::uint32_t survivors = n;
  if (n > 1) seed();
  while (survivors > 1) {
    if (queue.empty()) {
      seed();  // the candidate graph fell apart into components: reconnect the survivors
      continue;
    }
    const Candidate c = queue.top();
    queue.pop();
    if (!alive[c.a] || !alive[c.b]) continue;
    const auto m = static_cast<std::uint32_t>(h.nodes.size());
    Node node;
    node.bounds = merge(h.nodes[c.a].bounds, h.nodes[c.b].bounds);
    node.left = static_cast<std::int32_t>(c.a);
    node.right = static_cast<std::int32_t>(c.b);
    h.nodes.push_back(node);
    alive[c.a] = alive[c.b] = 0;
    alive[m] = 1;
    --survivors;

    // The merged node inherits its children's surviving neighbours.
    std::vector<std::uint32_t>& mine = neighbours[m];
    for (std::uint32_t child : {c.a, c.b}) {
      for (std::uint32_t x : neighbours[child])
        if (alive[x] && x != m) mine.push_back(x);
      std::vector<std::uint32_t>().swap(neighbours[child]);
    }
    std::sort(mine.begin(), mine.end());
    mine.erase(std::unique(mine.begin(), mine.end()), mine.end());
    for (std::uint32_t x : mine) {
      neighbours[x].push_back(m);
      offer(m, x);
    }
  }
  h.root = static_cast<std::int32_t>(h.nodes.size() - 1);

  // Depth-first leaf order; each node's clusters and indices are then one range.
  std::vector<std::uint32_t> first_index(n, 0);
  h.cluster_order.reserve(n);
  std::uint32_t index_cursor = 0;
  std::vector<std::pair<std::int32_t, bool>> stack{{h.root, false}};
  while (!stack.empty()) {
    auto [id, done] = stack.back();
    stack.pop_back();
    Node& node = h.nodes[static_cast<std::size_t>(id)];
    if (node.leaf()) {
      node.first_cluster = static_cast<std::uint32_t>(h.cluster_order.size());
      node.cluster_count = 1;
      node.first_index = index_cursor;
      node.index_count = index_counts.empty() ? 0 : index_counts[static_cast<std::size_t>(id)];
      index_cursor += node.index_count;
      h.cluster_order.push_back(static_cast<std::uint32_t>(id));
    } else if (!done) {
      stack.push_back({id, true});
      stack.push_back({node.right, false});
      stack.push_back({node.left, false});
    } else {
      const Node& l = h.nodes[static_cast<std::size_t>(node.left)];
      const Node& r = h.nodes[static_cast<std::size_t>(node.right)];
      node.first_cluster = l.first_cluster;
      node.cluster_count = l.cluster_count + r.cluster_count;
      node.first_index = l.first_index;
      node.index_count = l.index_count + r.index_count;
    }
  }
  return h;
}

Result<CoarseBuffer> build_coarse_buffer(const pb_geometry::ProgressiveMesh& mesh, const TreeOptions& options) {
  const std::size_t n = mesh.clusters.size();
  std::vector<Sphere> spheres(n);
  std::vector<std::uint32_t> counts(n);
  for (std::size_t c = 0; c < n; ++c) {
    const pb_geometry::Cluster& cluster = mesh.clusters[c];
    const std::string name = "cluster " + std::to_string(c);
    if (cluster.lods.empty()) return make_error("progressive mesh", name + " has no LODs");
    const Sphere& s = cluster.bounds;
    if (!std::isfinite(s.radius) || s.radius < 0.0f || !std::isfinite(s.center.x) || !std::isfinite(s.center.y) ||
        !std::isfinite(s.center.z))
      return make_error("progressive mesh", name + " has non-finite bounds");
    spheres[c] = s;
    counts[c] = static_cast<std::uint32_t>(cluster.lods.back().indices.size());
  }

  CoarseBuffer out;
  out.tree = build_hierarchy(spheres, counts, options);
  out.lod_count = std::max(mesh.lod_count, 1);
  out.cluster_first_index.resize(n);
  out.cluster_index_count = counts;
  std::size_t vertex_total = 0, index_total = 0;
  for (const auto& cluster : mesh.clusters) {
    vertex_total += cluster.lods.back().fine.size();
    index_total += cluster.lods.back().indices.size();
  }
  out.vertices.reserve(vertex_total);
  out.indices.reserve(index_total);
  bool ambient = n > 0;
  for (const auto& cluster : mesh.clusters)
    ambient = ambient && cluster.lods.back().ambient.size() == cluster.lods.back().fine.size();
  for (std::uint32_t c : out.tree.cluster_order) {
    const pb_geometry::ClusterLod& lod = mesh.clusters[c].lods.back();
    const auto base = static_cast<std::uint32_t>(out.vertices.size());
    out.cluster_first_index[c] = static_cast<std::uint32_t>(out.indices.size());
    out.vertices.insert(out.vertices.end(), lod.fine.begin(), lod.fine.end());
    if (ambient) out.ambient.insert(out.ambient.end(), lod.ambient.begin(), lod.ambient.end());
    for (std::uint32_t i : lod.indices) out.indices.push_back(base + i);
  }
  return out;
}

}  // namespace ictinus::cbh
