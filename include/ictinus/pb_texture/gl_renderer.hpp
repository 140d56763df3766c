// ictinus/pb_texture/gl_renderer.hpp (target ictinus::pb_texture_gl): draws a
// ProgressiveMesh with its baked per-cluster textures: pb_geometry's geomorph
// vertex shader (shaders/pb_geometry/geomorph.vert) plus
// shaders/pb_texture/textured.frag, whose texture blend weight is the vertex
// geomorph weight t (texture_lod.glsl).
//
// Each cluster's textures are one immutable mipmapped GL texture (albedo in
// GL_SRGB8_ALPHA8, normals in GL_RGBA8) whose level i is LOD i's texture; the
// two-fetch blend reads levels lod and lod + 1 with textureLod and mixes by t,
// the one-fetch blend reads textureLod(lod + t) with trilinear filtering, which is
// the same mix done by the sampler. A frame is one draw per visible cluster.
// Where ClusterTexture::occlusion was baked it is a third mipmapped texture (R8,
// half the side, level i = LOD i's AO), fetched like the others, and the
// ambient term of the lighting is multiplied by it; elsewhere a 1x1 white one.
#pragma once

#include <ictinus/core/camera.hpp>
#include <ictinus/core/lod.hpp>
#include <ictinus/core/result.hpp>
#include <ictinus/gl/objects.hpp>
#include <ictinus/gl/program.hpp>
#include <ictinus/pb_geometry/gl_renderer.hpp>
#include <ictinus/pb_geometry/progressive_mesh.hpp>
#include <ictinus/pb_texture/texture_set.hpp>

#include <vector>

namespace ictinus::pb_texture {

enum class TextureBlend {
  kTwoFetch,  // mix(texture(LOD), texture(LOD + 1), t): the talk
  kOneFetch,  // one trilinear fetch at mip level LOD + t: the talk's improvement
  kHardware,  // GL's own mip selection from screen derivatives (reference renders only)
};

enum class TextureView {
  kTextured,      // lit albedo
  kCharts,        // one colour per chart (= cluster)
  kStretch,       // the chart's L2 stretch: blue 1 (isometric), green 4, red >= 16
  kTexelDensity,  // texels of the drawn mip per pixel: blue 1/4, green 1, red 4
  kAlbedo,        // the fetched albedo, unlit, linear values written as-is (tests)
  kOcclusion,     // the fetched ambient occlusion as grey, unlit, written as-is (1 where none was baked)
};

struct TexturedDrawOptions {
  LodBands bands;
  bool geomorph = true;
  int force_lod = -1;           // >= 0: every cluster draws this LOD, unmorphed (unless force_geomorph)
  bool force_geomorph = false;  // with force_lod: still geomorph (t from the distance, as if selected)
  bool frustum_culling = true;  // false: every cluster is drawn (a brute-force baseline)
  int only_cluster = -1;        // >= 0: draw just this cluster
  TextureBlend blend = TextureBlend::kTwoFetch;
  TextureView view = TextureView::kTextured;
  bool normal_map = true;  // shade with the baked normal map (else the vertex normals)
  bool occlusion = true;   // multiply the ambient term by the AO texture, where one was baked
  vec3 to_light{0.0f, 1.0f, 0.0f};
};

class GlRenderer {
 public:
  // Uploads every cluster's LODs (pb_geometry::GlRenderer: with the ambient stream
  // where the mesh has one) and textures. `fragment_shader`: pb_texture's, or an
  // application's that reads geomorph.vert's outputs and samples the textures of
  // pbt_interface.h's units as textured.frag does (a G-buffer pass, say). Errors:
  // textures and mesh that do not match (cluster count, LOD count, sizes), more
  // than pb_geometry::kMaxLods LODs, shader errors.
  static Result<GlRenderer> create(const pb_geometry::ProgressiveMesh& mesh, const TextureSet& textures,
                                   const char* fragment_shader = "pb_texture/textured.frag");

  // Draws into the bound framebuffer (depth test on, back faces culled).
  pb_geometry::DrawStats draw(const Camera& camera, const TexturedDrawOptions& options) const;

  std::size_t vertex_bytes() const { return geometry_.vertex_bytes(); }
  std::size_t index_bytes() const { return geometry_.index_bytes(); }
  std::size_t texture_bytes() const { return texture_bytes_; }
  int lod_count() const { return geometry_.lod_count(); }
  std::size_t cluster_count() const { return clusters_.size(); }
  const Sphere& cluster_bounds(std::size_t c) const { return clusters_[c].bounds; }
  // The program draw() uses, for the fragment shader's own uniforms.
  const gl::Program& program() const { return geometry_.program(); }

 private:
  struct ClusterDraw {
    Sphere bounds;
    int texture_size = 0;
    float stretch = 1.0f;
    vec3 color{1.0f};
  };
  // pb_geometry::BeforeDraw with a DrawContext (the renderer, the options): binds
  // cluster `c`'s textures and sets its uniforms.
  struct DrawContext;
  static void bind_cluster(const void* context, std::uint32_t c, int lod);

  pb_geometry::GlRenderer geometry_;
  std::vector<ClusterDraw> clusters_;
  std::vector<gl::Texture> albedo_, normal_, occlusion_;  // occlusion_[c]: empty where none was baked
  gl::Texture white_;                                     // 1x1 R8 255: the AO of a cluster without one
  std::size_t texture_bytes_ = 0;
};

}  // namespace ictinus::pb_texture
