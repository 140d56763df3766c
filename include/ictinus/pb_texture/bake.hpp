// ictinus/pb_texture/bake.hpp: per-cluster textures baked from the LOD 0 surface
// (Sander & Mitchell 2005 §3.2, the talk's "Texture packing" and "Texture LOD").
//
// Layout: every cluster has its own square texture of `size` x `size` texels,
// size a power of two from the charts' layout (ChartSet::texture_sizes), its
// charts' UVs in [0, 1]^2 of it (GL convention: texel (x, y) covers
// [x, x+1) x [y, y+1) / size, row 0 at v = 0).
// LOD i's texture is mip level i: (size >> i)^2 texels, exactly 1/4 of LOD i-1's,
// the 2x2 box filter of LOD i-1 (in linear colour), so each (cluster, LOD) can be
// stored, streamed and uploaded on its own, and a renderer may also upload all of
// a cluster's LODs as one mipmapped texture.
//
// Baking: a CPU rasterizer walks each chart triangle's texels (centres inside the
// UV triangle); a texel maps through its barycentric coordinates to a point of
// the chart's LOD 0 triangle, where the material and the interpolated LOD 0
// normal are evaluated. Texels within one texel outside the chart take the
// nearest chart point (so bilinear filtering at the chart edge sees the surface),
// the rest of the square is filled by dilation (breadth first from the chart): no
// background colour ever bleeds into the chart, at any LOD's mip. In a cluster of
// several charts each chart writes, and dilates into, only its own texels (the
// layout's grid of coarsest texels, charts.hpp step 7): no chart's colour bleeds
// into another's, at any LOD's mip.
//
// Ambient occlusion (optional, BakeOptions::ambient_occlusion): a texture of half
// the side per LOD, one channel, AO * 255, over the same [0, 1]^2 chart UVs:
// LOD 0's texel centres are rasterized like the colour texture's and their AO
// asked of the callback at the LOD 0 surface point and normal, the rest dilated;
// LOD i + 1 is the 2x2 box filter of LOD i. The renderer multiplies it into the
// lighting (the talk's half-resolution AO texture, SH lighting's ambient term).
//
// Efficiency = chart texels (LOD 0 texel centres inside the chart) / all texels.
#pragma once

#include <ictinus/core/bounds.hpp>
#include <ictinus/core/image.hpp>
#include <ictinus/core/log.hpp>
#include <ictinus/core/math.hpp>
#include <ictinus/core/mesh.hpp>
#include <ictinus/core/result.hpp>
#include <ictinus/pb_texture/charts.hpp>
#include <ictinus/pb_texture/texture_set.hpp>

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

namespace ictinus::pb_texture {

enum class MaterialSource {
  kAuto,              // the mesh's base-colour texture, else its vertex colours, else marble
  kMarble,            // procedural_marble of the position (no input texture needed)
  kVertexColors,      // Mesh::colors (error if the mesh has none)
  kBaseColorTexture,  // Mesh::materials[..].base_color_texture through Mesh::uvs (error if none)
};

// Ambient occlusion at surface points, for the half-resolution AO textures: for
// LOD 0 surface points (object space) and their unit interpolated normals, the
// AO of each in [0, 1] (1: unoccluded), one value per point. first_index numbers
// the points over all calls (a caster can seed its rays by it). pb_texture does
// not cast rays itself: ictinus-pack --ao-texture passes shlight::AoCaster.
using AmbientOcclusionFunction = std::function<Result<std::vector<float>>(
    std::span<const vec3> points, std::span<const vec3> normals, std::uint32_t first_index)>;

struct BakeOptions {
  // Textures per cluster (mip levels), 1..16: match the progressive mesh. The
  // sizes come from the charts (ChartOptions::texture): at most its lod_count
  // when a cluster has several charts.
  int lod_count = 5;
  MaterialSource material = MaterialSource::kAuto;
  float marble_frequency = 3.0f;  // marble bands per bounding-box diagonal
  // The box the marble is laid over; empty: the mesh's bounds. A part of a larger
  // scan (an out-of-core cell) gives the whole scan's, so the veins run on across parts.
  Aabb marble_bounds;
  int threads = 0;  // clusters in parallel; 0: std::thread::hardware_concurrency
  // Set: every cluster also gets a half-resolution AO texture per LOD
  // (ClusterTexture::occlusion); texture sides must then be at least 2^lod_count
  // so the coarsest AO level has a texel (TextureLayout::occlusion). Called from the calling thread, one
  // batch per cluster (its texel centres inside or within a texel of the chart).
  AmbientOcclusionFunction ambient_occlusion;
};

// Procedural marble (linear RGB in [0, 1]): white stone with grey-blue veins
// from a sine of a position coordinate turbulated by 3D value-noise fBm
// (Perlin 1985, "An Image Synthesizer"). `p` is in units of the bounding box
// diagonal; deterministic, continuous in p.
vec3 procedural_marble(const vec3& p, float frequency);

// Bakes the textures of `charts` (built from `mesh`). Errors ("bake: ..."):
// options out of range, a material source the mesh does not have, charts that do
// not belong to the mesh, texture sides too small for lod_count (and AO), more
// LODs (or AO) than a cluster of several charts was laid out for; the AO callback's error, or a reply of the wrong size
// or out of [0, 1] ("bake: ambient occlusion: ..."). Cost: O(texels + triangles)
// per LOD 0, plus the mips, plus the AO callback on a quarter of the texels.
Result<TextureSet> bake_textures(const Mesh& mesh, const ChartSet& charts, const BakeOptions& options = {},
                                 const Reporter& reporter = {});

}  // namespace ictinus::pb_texture
