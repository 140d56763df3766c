// Clustering: recursive split of triangle centroids along the longest axis of their
// bounding box (a kd-tree build). Each split divides the triangles in proportion to
// the number of leaves on either side, so every cluster gets within one triangle of
// T / ceil(T / max_triangles): clusters are compact (small bounding spheres, which
// is what bounds the LOD bands, docs/architecture.md "LOD bands") and of equal size. With a
// radius bound, a cluster whose vertices' box is still too large is halved again
// (at its median along its longest axis) until it fits.
#include "stages.hpp"

#include <algorithm>
#include <numeric>

namespace ictinus::pb_geometry::detail {
namespace {

struct Splitter {
  const Mesh& mesh;
  float max_radius;  // 0: no bound
  const std::vector<vec3>& centroids;
  std::vector<std::uint32_t>& order;  // triangle ids, permuted in place
  std::vector<std::uint32_t>& triangle_cluster;
  std::uint32_t next_cluster = 0;

  // Splits order[begin, end) into `leaves` clusters.
  void split(std::size_t begin, std::size_t end, std::size_t leaves) {
    if (leaves <= 1 && end - begin > 1 && max_radius > 0.0f && radius(begin, end) > max_radius) leaves = 2;
    if (leaves <= 1) {
      for (std::size_t i = begin; i < end; ++i) triangle_cluster[order[i]] = next_cluster;
      ++next_cluster;
      return;
    }
    Aabb box;
    for (std::size_t i = begin; i < end; ++i) box.expand(centroids[order[i]]);
    const vec3 extent = box.extent();
    const int axis = extent.x >= extent.y && extent.x >= extent.z ? 0 : (extent.y >= extent.z ? 1 : 2);
    const std::size_t left_leaves = leaves / 2;
    const std::size_t mid = begin + (end - begin) * left_leaves / leaves;
    // Ties broken by triangle id so the result does not depend on the library's nth_element.
    std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end,
                     [&](std::uint32_t a, std::uint32_t b) {
                       const float ca = centroids[a][axis], cb = centroids[b][axis];
                       return ca < cb || (ca == cb && a < b);
                     });
    split(begin, mid, left_leaves);
    split(mid, end, leaves - left_leaves);
  }

  // Half the diagonal of the box of the triangles' vertices.
  float radius(std::size_t begin, std::size_t end) const {
    Aabb box;
    for (std::size_t i = begin; i < end; ++i)
      for (int k = 0; k < 3; ++k) box.expand(mesh.positions[mesh.indices[3 * std::size_t(order[i]) + k]]);
    return 0.5f * glm::length(box.extent());
  }
};

}  // namespace

Clustering cluster_triangles(const Mesh& mesh, std::size_t max_triangles, float max_radius) {
  const std::size_t triangles = mesh.triangle_count();
  std::vector<vec3> centroids(triangles);
  for (std::size_t t = 0; t < triangles; ++t) {
    const std::uint32_t* i = &mesh.indices[3 * t];
    centroids[t] = (mesh.positions[i[0]] + mesh.positions[i[1]] + mesh.positions[i[2]]) / 3.0f;
  }
  std::vector<std::uint32_t> order(triangles);
  std::iota(order.begin(), order.end(), 0u);
  Clustering result;
  result.triangle_cluster.assign(triangles, 0);
  const std::size_t leaves = std::max<std::size_t>(1, (triangles + max_triangles - 1) / max_triangles);
  Splitter splitter{mesh, max_radius, centroids, order, result.triangle_cluster};
  splitter.split(0, triangles, leaves);
  result.cluster_count = splitter.next_cluster;
  return result;
}

}  // namespace ictinus::pb_geometry::detail
