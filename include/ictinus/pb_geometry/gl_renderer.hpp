// ictinus/pb_geometry/gl_renderer.hpp (target ictinus::pb_geometry_gl): uploads a
// ProgressiveMesh and draws it with per-cluster continuous LOD and per-vertex
// geomorphing (shaders/pb_geometry/).
//
// All clusters' LOD buffers live in three GL buffers (fine vertices, coarse
// vertices or parent indices, indices), plus two for the optional ambient stream
// (bent normal + AO, geomorphed to PB_OUT_AMBIENT); a frame is one draw per visible cluster.
// draw() allocates nothing.
#pragma once

#include <ictinus/core/camera.hpp>
#include <ictinus/core/lod.hpp>
#include <ictinus/core/result.hpp>
#include <ictinus/gl/objects.hpp>
#include <ictinus/gl/program.hpp>
#include <ictinus/pb_geometry/progressive_mesh.hpp>

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace ictinus::pb_geometry {

// Where the vertex shader finds a vertex's parent.
enum class ParentSource {
  kCoarseBuffer,  // the talk: a vertex-aligned copy of the parents (vertex memory doubled)
  kParentIndex,   // beyond the talk: a 4-byte index into LOD + 1's fine vertices, fetched from a storage buffer
};

enum class ViewMode { kLit, kLod, kBackfaces };

// Called before each cluster's draw with the cluster and its LOD, the program
// bound: for per-cluster state of an application's fragment shader (its textures,
// say: pb_texture's renderer). A plain function and its context: draw() allocates nothing.
struct BeforeDraw {
  void (*call)(const void* context, std::uint32_t cluster, int lod) = nullptr;
  const void* context = nullptr;
};

struct DrawOptions {
  LodBands bands;
  bool geomorph = true;         // false: switch buffers without morphing (shows the popping it removes)
  int force_lod = -1;           // >= 0: every cluster draws this LOD, unmorphed (unless force_geomorph)
  bool force_geomorph = false;  // with force_lod: still geomorph (t from the distance, as if selected)
  bool frustum_culling = true;  // false: every cluster is drawn (a brute-force baseline)
  ViewMode view = ViewMode::kLit;
  bool wireframe = false;
  vec3 to_light{0.0f, 1.0f, 0.0f};
  BeforeDraw before_draw;
};

inline constexpr int kMaxLods = 8;

struct DrawStats {
  std::uint64_t triangles = 0;
  std::uint64_t draw_calls = 0;
  std::uint32_t culled_clusters = 0;
  std::array<std::uint32_t, kMaxLods> lod_histogram{};  // clusters drawn per LOD
};

class GlRenderer {
 public:
  // Uploads every cluster's LODs. `fragment_shader`: pb_geometry's, or an
  // application's that reads geomorph.vert's outputs (a G-buffer pass, say; the
  // backfaces view always uses pb_geometry's). Errors: more than kMaxLods LODs,
  // shader errors.
  static Result<GlRenderer> create(const ProgressiveMesh& mesh, ParentSource source = ParentSource::kCoarseBuffer,
                                   const char* fragment_shader = "pb_geometry/shade.frag");

  // Draws into the bound framebuffer (depth test on, back faces culled; kBackfaces
  // draws front faces, then back faces in magenta where nothing is in front).
  DrawStats draw(const Camera& camera, const DrawOptions& options) const { return draw(camera, options, all_); }
  // The same for the clusters in `clusters` only (ids into the mesh's clusters;
  // the CBH draws the others), each still culled by the frustum.
  DrawStats draw(const Camera& camera, const DrawOptions& options, std::span<const std::uint32_t> clusters) const;

  // GPU bytes of vertex data (fine + coarse or parent indices) and of indices.
  std::size_t vertex_bytes() const { return vertex_bytes_; }
  std::size_t index_bytes() const { return index_bytes_; }
  int lod_count() const { return lod_count_; }
  // The lit and LOD views' program, for the fragment shader's own uniforms.
  const gl::Program& program() const { return program_; }

 private:
  struct Range {
    std::int32_t base_vertex = 0;
    std::uint32_t first_index = 0;
    std::uint32_t index_count = 0;
  };
  struct ClusterDraw {
    Sphere bounds;
    std::array<Range, kMaxLods> lods;
  };

  ParentSource source_ = ParentSource::kCoarseBuffer;
  int lod_count_ = 0;
  std::vector<ClusterDraw> clusters_;
  std::vector<std::uint32_t> all_;  // 0, 1, ..., cluster count - 1
  gl::Buffer fine_;
  gl::Buffer parents_;                        // coarse vertices or parent indices
  gl::Buffer fine_ambient_, coarse_ambient_;  // ClusterLod::ambient / ambient_coarse, when the mesh has them
  gl::Buffer indices_;
  gl::VertexArray vao_;
  gl::Program program_;
  gl::Program backfaces_program_;  // + backfaces.geom, BACKFACES_VIEW
  std::size_t vertex_bytes_ = 0;
  std::size_t index_bytes_ = 0;
};

}  // namespace ictinus::pb_geometry
