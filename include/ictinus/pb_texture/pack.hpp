// ictinus/pb_texture/pack.hpp: Tetris chart packing (Lévy, Petitjean, Ray &
// Maillot, SIGGRAPH 2002, "Least Squares Conformal Maps for Automatic Texture
// Atlas Generation", the packing section) and the CBH atlas
// of every cluster's coarsest texture (the talk's "CBH textures").
//
// Packing. Each chart is a texel mask (its texels, gutter included, at the scale
// it will have in the atlas). Charts go from largest to smallest (mask texels);
// for each, every horizontal position x and every rotation 0/90/180/270 degrees
// is dropped onto the horizon (per atlas column, the row above the highest
// texel placed so far), and the placement that wastes least area under the chart
// (the empty texels between the horizon and the chart's bottom profile) wins,
// ties broken by the lower resulting top, then smaller x, then rotation. The
// horizon then rises to the chart's top profile. Charts never overlap: every
// texel lands above the horizon of its column. This is repeated for several
// square atlas sizes: geometric steps up from the area and longest-side bounds
// until one fits, then bisection down to the last that failed; the smallest
// side that fits is kept.
//
// Conventions: texel (x, y) of a mask or an atlas covers [x, x+1) x [y, y+1),
// row 0 at v = 0 (GL's texture origin). Rotation r turns a w x h mask by r * 90
// degrees counter-clockwise into its rotated frame (h x w for odd r):
//   r = 0: (x, y)  r = 1: (h-1-y, x)  r = 2: (w-1-x, h-1-y)  r = 3: (y, w-1-x)
// for texels, and for continuous points p in [0, w] x [0, h]:
//   r = 0: p  r = 1: (h-py, px)  r = 2: (w-px, h-py)  r = 3: (py, w-px),
// so integer texel coordinates map to integer texel coordinates: exact.
#pragma once

#include <ictinus/cbh/coarse_buffer.hpp>
#include <ictinus/core/image.hpp>
#include <ictinus/core/math.hpp>
#include <ictinus/core/result.hpp>
#include <ictinus/pb_geometry/progressive_mesh.hpp>
#include <ictinus/pb_texture/bake.hpp>

#include <cstdint>
#include <span>
#include <vector>

namespace ictinus::pb_texture {

// A chart's texels: bits[y * width + x] != 0 where the chart (gutter included)
// needs a texel. (origin_x, origin_y) is the texel of the chart's source texture
// that mask texel (0, 0) stands for (may be -1: the clamp-to-edge border).
struct ChartMask {
  int width = 0;
  int height = 0;
  int origin_x = 0;
  int origin_y = 0;
  std::vector<std::uint8_t> bits;

  bool at(int x, int y) const { return bits[std::size_t(y) * std::size_t(width) + std::size_t(x)] != 0; }
  std::size_t texels() const;  // set bits
};

// The mask turned by rotation * 90 degrees counter-clockwise (see the top), texel for texel.
ChartMask rotate_mask(const ChartMask& mask, int rotation);

// Texel (x, y) of a w x h mask in the frame rotated by `rotation` (0..3).
ivec2 rotate_texel(ivec2 texel, int w, int h, int rotation);
// A continuous point of [0, w] x [0, h] in the rotated frame.
vec2 rotate_point(vec2 p, int w, int h, int rotation);

struct PackOptions {
  bool rotations = true;  // try 90/180/270 degrees as well as 0
  int max_size = 8192;    // largest atlas side tried
  float growth = 1.03f;   // successive atlas sides tried: x growth (at least +1 texel)
};

struct Placement {
  int x = 0, y = 0;  // atlas texel of the rotated mask's texel (0, 0)
  int rotation = 0;  // 0..3: quarter turns counter-clockwise
  int width = 0;     // the rotated mask's size
  int height = 0;
};

struct Packing {
  int size = 0;                       // the atlas is size x size texels
  std::vector<Placement> placements;  // per input chart, in input order
  std::size_t chart_texels = 0;       // set bits of all masks
  int sizes_tried = 0;
  double seconds = 0.0;

  // chart texels / atlas texels (0 for an empty packing).
  double efficiency() const { return size > 0 ? double(chart_texels) / (double(size) * double(size)) : 0.0; }
};

// Packs `charts` into the smallest square atlas found. No charts: size 0, no
// placements. Errors ("tetris packing: ..."): a mask with a non-positive size or
// bits of the wrong length or no set bit, options out of range, a chart that fits
// no atlas up to max_size (names the chart and its size). Deterministic.
// Cost per atlas size: O(charts * rotations * size * chart width).
Result<Packing> tetris_pack(std::span<const ChartMask> charts, const PackOptions& options = {});

// The texels of a `size` x `size` texture that bilinear filtering (GL_LINEAR,
// GL_CLAMP_TO_EDGE) may read for some point of the UV triangles `uv_triangles`
// (3 vec2 in [0, 1]^2 per triangle, texture coordinates of that texture): texel
// (i, j) for i, j in -1..size (-1 and size are the clamp-to-edge border) whenever
// a triangle meets [i - 0.5, i + 1.5] x [j - 0.5, j + 1.5] (in texels, grown by
// 1/64 texel against rounding), cropped to the set bits. Empty input: an empty mask.
ChartMask bilinear_footprint(std::span<const vec2> uv_triangles, int size);

// The CBH atlas: every cluster's coarsest texture (mip lod_count - 1), the texels
// its coarsest LOD's triangles can sample bilinearly, copied texel for texel into
// one atlas (the texture's border texel repeated where clamp-to-edge would read
// it), packed by tetris_pack.
struct CoarseAtlas {
  struct Chart {
    int source_size = 0;  // side of the cluster's coarsest texture, texels
    ChartMask mask;       // in that texture's texels (unrotated)
    Placement placement;  // in the atlas
  };
  int size = 0;               // atlas side (texels)
  Image8 albedo;              // size x size RGBA (sRGB), texels outside every chart are 0
  Image8 normal;              // size x size RGBA, same layout
  std::vector<Chart> charts;  // per cluster id
  double efficiency = 0.0;    // Packing::efficiency
  double seconds = 0.0;

  // The atlas texel position (in texels, continuous) of point p (texels) of cluster c's texture.
  vec2 to_atlas(std::size_t cluster, vec2 p) const;
  // The atlas UV of cluster c's texture coordinate uv (divides to_atlas by size).
  vec2 atlas_uv(std::size_t cluster, vec2 uv) const;
};

// Builds the atlas from `mesh`'s coarsest LODs and their textures. Errors
// ("coarse atlas: ..."): textures that do not match the mesh (cluster or LOD
// count, image sizes), a UV outside [0, 1], packing errors.
Result<CoarseAtlas> build_coarse_atlas(const pb_geometry::ProgressiveMesh& mesh, const TextureSet& textures,
                                       const PackOptions& options = {});

// Rewrites coarse.vertices' UVs (cluster textures' coordinates) into atlas
// coordinates: every vertex then samples the same texel position of the same
// texels. Errors: an atlas of another cluster count, a vertex used by two clusters.
Result<void> rewrite_coarse_uvs(const CoarseAtlas& atlas, cbh::CoarseBuffer& coarse);

}  // namespace ictinus::pb_texture
