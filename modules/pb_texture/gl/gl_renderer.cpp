// pb_texture_gl: a textured ProgressiveMesh: pb_geometry's renderer for the
// geometry, per cluster its mipmapped textures bound before its draw.
#include <ictinus/pb_texture/gl_renderer.hpp>

#include <ictinus/pb_geometry/pb_interface.h>
#include <ictinus/pb_texture/pbt_interface.h>

namespace ictinus::pb_texture {

// pb_texture's uniforms take their range of the program family's registry (pb_interface.h).
static_assert(PBT_UNIFORM_BLEND >= PB_UNIFORM_TEXTURE_FIRST && PBT_UNIFORM_OCCLUSION < PB_UNIFORM_MORPH_STARTS,
              "PBT_UNIFORM_* must stay in 16..31");

namespace {

// An immutable texture of `levels` mip levels, level i from images[i], sampled trilinearly and clamped.
gl::Texture mipmapped(GLenum internal_format, GLenum format, int side, const std::vector<Image8>& images) {
  const int levels = static_cast<int>(images.size());
  gl::Texture t = gl::Texture::create_2d(internal_format, side, side, levels);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  for (int level = 0; level < levels; ++level) {
    const Image8& image = images[std::size_t(level)];
    glTextureSubImage2D(t.id(), level, 0, 0, image.width, image.height, format, GL_UNSIGNED_BYTE, image.pixels.data());
  }
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  t.sample_linear_clamped(levels);
  return t;
}

// Whether `images` are `lod_count` images of side (side >> lod) and `channels` channels.
bool is_chain(const std::vector<Image8>& images, int lod_count, int side, int channels) {
  if (int(images.size()) != lod_count) return false;
  for (int lod = 0; lod < lod_count; ++lod) {
    const Image8& image = images[std::size_t(lod)];
    if (image.width != side >> lod || image.height != side >> lod || image.channels != channels) return false;
  }
  return true;
}

}  // namespace

struct GlRenderer::DrawContext {
  const GlRenderer* renderer;
  bool occlusion;
};

Result<GlRenderer> GlRenderer::create(const pb_geometry::ProgressiveMesh& mesh, const TextureSet& textures,
                                      const char* fragment_shader) {
  if (textures.clusters.size() != mesh.clusters.size())
    return make_error("textures", std::to_string(textures.clusters.size()) + " cluster textures for " +
                                      std::to_string(mesh.clusters.size()) + " clusters");
  if (textures.lod_count != mesh.lod_count)
    return make_error("textures", std::to_string(textures.lod_count) + " texture LODs for a mesh of " +
                                      std::to_string(mesh.lod_count));
  for (std::size_t c = 0; c < mesh.clusters.size(); ++c) {
    const ClusterTexture& texture = textures.clusters[c];
    const std::string cluster = "cluster " + std::to_string(c);
    if (!is_chain(texture.albedo, mesh.lod_count, texture.size, 4) ||
        !is_chain(texture.normal, mesh.lod_count, texture.size, 4))
      return make_error("textures", cluster + ": its albedo and normal textures are not " +
                                        std::to_string(mesh.lod_count) + " RGBA LODs of " +
                                        std::to_string(texture.size) + "^2 halving");
    if (!texture.occlusion.empty() && ((texture.size / 2) >> (mesh.lod_count - 1) < 1 ||
                                       !is_chain(texture.occlusion, mesh.lod_count, texture.size / 2, 1)))
      return make_error("textures", cluster + ": its AO textures are not " + std::to_string(mesh.lod_count) +
                                        " one-channel LODs of " + std::to_string(texture.size / 2) +
                                        "^2 halving, at least one texel");
  }
  auto geometry = pb_geometry::GlRenderer::create(mesh, pb_geometry::ParentSource::kCoarseBuffer, fragment_shader);
  if (!geometry) return geometry.error();
  GlRenderer r;
  r.geometry_ = std::move(*geometry);
  for (std::size_t c = 0; c < mesh.clusters.size(); ++c) {
    const ClusterTexture& texture = textures.clusters[c];
    const std::uint32_t h = std::uint32_t(c) * 2654435761u;
    const vec3 color =
        vec3(float((h >> 8) & 255u), float((h >> 16) & 255u), float((h >> 24) & 255u)) / 255.0f * 0.7f + 0.3f;
    r.clusters_.push_back({mesh.clusters[c].bounds, texture.size, texture.stretch, color});
    // One mipmapped texture per cluster and kind; level i = LOD i. The AO at half the side, one channel.
    r.albedo_.push_back(mipmapped(GL_SRGB8_ALPHA8, GL_RGBA, texture.size, texture.albedo));
    r.normal_.push_back(mipmapped(GL_RGBA8, GL_RGBA, texture.size, texture.normal));
    r.occlusion_.push_back(texture.occlusion.empty() ? gl::Texture{}
                                                     : mipmapped(GL_R8, GL_RED, texture.size / 2, texture.occlusion));
    for (const auto* kind : {&texture.albedo, &texture.normal, &texture.occlusion})
      for (const Image8& image : *kind) r.texture_bytes_ += image.pixels.size();
  }
  r.white_ = mipmapped(GL_R8, GL_RED, 1, {Image8(1, 1, 1, 255)});
  return r;
}

void GlRenderer::bind_cluster(const void* context, std::uint32_t c, int /*lod*/) {
  const DrawContext& d = *static_cast<const DrawContext*>(context);
  const GlRenderer& r = *d.renderer;
  const ClusterDraw& cluster = r.clusters_[c];
  const gl::Program& p = r.program();
  p.set(PBT_UNIFORM_CHART_COLOR, cluster.color);
  p.set(PBT_UNIFORM_STRETCH, cluster.stretch);
  p.set(PBT_UNIFORM_TEXTURE_SIZE, float(cluster.texture_size));
  glBindTextureUnit(PBT_SAMPLER_ALBEDO, r.albedo_[c].id());
  glBindTextureUnit(PBT_SAMPLER_NORMAL, r.normal_[c].id());
  const bool ao = r.occlusion_[c].id() != 0;
  glBindTextureUnit(PBT_SAMPLER_OCCLUSION, ao ? r.occlusion_[c].id() : r.white_.id());
  p.set(PBT_UNIFORM_OCCLUSION, d.occlusion && ao ? 1 : 0);
}

pb_geometry::DrawStats GlRenderer::draw(const Camera& camera, const TexturedDrawOptions& options) const {
  const gl::Program& p = program();
  p.set(PBT_UNIFORM_BLEND, int(options.blend == TextureBlend::kTwoFetch   ? PBT_BLEND_TWO_FETCH
                               : options.blend == TextureBlend::kOneFetch ? PBT_BLEND_ONE_FETCH
                                                                          : PBT_BLEND_HARDWARE));
  p.set(PBT_UNIFORM_VIEW, int(options.view == TextureView::kCharts         ? PBT_VIEW_CHARTS
                              : options.view == TextureView::kStretch      ? PBT_VIEW_STRETCH
                              : options.view == TextureView::kTexelDensity ? PBT_VIEW_TEXEL_DENSITY
                              : options.view == TextureView::kAlbedo       ? PBT_VIEW_ALBEDO
                              : options.view == TextureView::kOcclusion    ? PBT_VIEW_OCCLUSION
                                                                           : PBT_VIEW_TEXTURED));
  p.set(PBT_UNIFORM_NORMAL_MAP, options.normal_map ? 1 : 0);
  const DrawContext context{this, options.occlusion};
  const pb_geometry::DrawOptions draw{.bands = options.bands,
                                      .geomorph = options.geomorph,
                                      .force_lod = options.force_lod,
                                      .force_geomorph = options.force_geomorph,
                                      .frustum_culling = options.frustum_culling,
                                      .to_light = options.to_light,
                                      .before_draw = {&GlRenderer::bind_cluster, &context}};
  if (options.only_cluster < 0) return geometry_.draw(camera, draw);
  const std::uint32_t only[] = {std::uint32_t(options.only_cluster)};
  return geometry_.draw(camera, draw, only);
}

}  // namespace ictinus::pb_texture
