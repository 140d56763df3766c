// ictinus/shlight/bake.hpp: per-vertex ambient occlusion and bent normals of a
// mesh by ray casting with Embree 3. Tier shlight_bake; no GL.
//
// For each vertex, N cosine-weighted rays leave the surface around its normal
// (Landis, "Production-Ready Global Illumination", SIGGRAPH 2002 course 16):
//   ambient occlusion  AO = unoccluded rays / N, the cosine-weighted visibility
//                      (1: open sky, 0.5: at the foot of an infinite wall, 0.25 in a
//                      corner), the factor the ambient SH irradiance is multiplied by;
//   bent normal        the normalized mean of the unoccluded directions: where the
//                      vertex sees the sky from, the direction to look the SH up in.
// Rays are a Hammersley set (stratified: low noise at few rays) rotated per vertex
// by a hash of (seed, vertex index) (Cranley-Patterson), so a result depends only
// on the seed, never on the thread count or schedule.
//
// AoCaster answers the same query at any surface points: pb_texture bakes its
// half-resolution AO textures through it (ictinus-pack --ao-texture), without
// depending on shlight (a callback); the per-vertex arrays are what a
// progressive-buffer vertex attribute (bent normals, geomorphed like normals) takes.
#pragma once

#include <ictinus/core/log.hpp>
#include <ictinus/core/math.hpp>
#include <ictinus/core/mesh.hpp>
#include <ictinus/core/result.hpp>
#include <ictinus/shlight/lighting.hpp>

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace ictinus::shlight {

struct AoBakeOptions {
  int rays_per_vertex = 128;  // >= 1; noise of AO is about 0.5 / sqrt(rays) before stratification
  std::uint32_t seed = 1;     // same seed, same result
  int threads = 0;            // worker threads (std::thread); 0: all cores
  // Rays stop at this distance (world units); 0: unbounded. A bound makes AO local
  // (a courtyard's far walls do not darken its centre).
  float max_distance = 0.0f;
  // Ray origins are pushed off the surface along the normal by this fraction of the
  // bounding-box diagonal, against self-intersection.
  float bias = 1e-4f;
  // The diagonal `bias` is a fraction of; 0: the mesh's bounding box's. A part of a
  // larger scene (an out-of-core cell with its halo) gives the whole scene's, so its
  // rays leave the surface where the whole scene's would.
  float bias_diagonal = 0.0f;
};

// Bakes AO and bent normals for every vertex of `mesh` against the mesh itself.
// Uses mesh.normals (computed area-weighted on a copy when empty). Progress through
// `reporter` ("ambient occlusion", from the calling thread only).
// Errors: an invalid mesh (validate_mesh), a zero or non-finite normal, no triangles, rays_per_vertex < 1,
// Embree failures (the device's message). Time O(V N log T).
Result<AoBake> bake_ambient_occlusion(const Mesh& mesh, const AoBakeOptions& options = {},
                                      const Reporter& reporter = {});

// The ray caster of bake_ambient_occlusion as an object: the mesh's Embree scene
// is built once, then AO is cast at any surface points, in batches. Queries are
// const and may come from several threads; each uses options.threads workers.
class AoCaster {
 public:
  // Errors: an invalid mesh (validate_mesh), no triangles, rays_per_vertex < 1,
  // Embree failures. The mesh's normals are not used (each query brings its own).
  static Result<AoCaster> create(const Mesh& mesh, const AoBakeOptions& options = {});

  // AO in [0, 1] (1 = unoccluded) at points[i] around the normal normals[i] (any
  // length > 0): the rays a vertex gets in bake_ambient_occlusion, from
  // points[i] + bias * diagonal * n, rotated by a hash of (seed, first_index + i),
  // so a point's AO does not depend on how the points are batched if the caller
  // numbers them; `indices`, where given (one per point), number them instead
  // (the vertices of a part of a larger mesh, by their ids in the whole: a vertex two
  // parts share gets the same rays in both). With `bent`, also the bent normals.
  // Progress as "ambient occlusion" through `reporter`, from the calling thread.
  // Errors ("points: ...", "normals: ...", "indices: ..."): sizes that differ, a
  // non-finite point, a zero or non-finite normal.
  Result<std::vector<float>> occlusion(std::span<const vec3> points, std::span<const vec3> normals,
                                       std::vector<vec3>* bent = nullptr, std::uint32_t first_index = 0,
                                       const Reporter& reporter = {},
                                       std::span<const std::uint32_t> indices = {}) const;

  AoCaster(AoCaster&&) noexcept;
  AoCaster& operator=(AoCaster&&) noexcept;
  ~AoCaster();

 private:
  AoCaster();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ictinus::shlight
