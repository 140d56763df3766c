// pb_texture_gl: upload of a textured ProgressiveMesh and its per-cluster draw.
#include <ictinus/pb_texture/gl_renderer.hpp>

#include "../../../shaders/pb_geometry/pb_interface.h"
#include "../../../shaders/pb_texture/pbt_interface.h"

namespace ictinus::pb_texture {

using pb_geometry::PbVertex;

Result<TexturedRenderer> TexturedRenderer::create(const pb_geometry::ProgressiveMesh& mesh,
                                                  const TextureSet& textures) {
  if (mesh.lod_count < 1 || mesh.lod_count > pb_geometry::kMaxLods)
    return make_error("progressive mesh", std::to_string(mesh.lod_count) + " LODs, the renderer draws 1 to " +
                                              std::to_string(pb_geometry::kMaxLods));
  if (textures.clusters.size() != mesh.clusters.size())
    return make_error("textures", std::to_string(textures.clusters.size()) + " cluster textures for " +
                                      std::to_string(mesh.clusters.size()) + " clusters");
  if (textures.lod_count != mesh.lod_count)
    return make_error("textures", std::to_string(textures.lod_count) + " texture LODs for a mesh of " +
                                      std::to_string(mesh.lod_count));
  TexturedRenderer r;
  r.lod_count_ = mesh.lod_count;
  std::vector<PbVertex> fine, coarse;
  std::vector<std::uint32_t> indices;
  for (std::size_t c = 0; c < mesh.clusters.size(); ++c) {
    const pb_geometry::Cluster& cluster = mesh.clusters[c];
    const ClusterTexture& texture = textures.clusters[c];
    if (int(texture.albedo.size()) != mesh.lod_count || int(texture.normal.size()) != mesh.lod_count)
      return make_error("textures", "cluster " + std::to_string(c) + " has " + std::to_string(texture.albedo.size()) +
                                        " texture LODs, not " + std::to_string(mesh.lod_count));
    ClusterDraw draw;
    draw.bounds = cluster.bounds;
    draw.texture_size = texture.size;
    draw.stretch = texture.stretch;
    const std::uint32_t h = std::uint32_t(c) * 2654435761u;
    draw.color = vec3(float((h >> 8) & 255u), float((h >> 16) & 255u), float((h >> 24) & 255u)) / 255.0f * 0.7f + 0.3f;
    for (int lod = 0; lod < mesh.lod_count; ++lod) {
      const pb_geometry::ClusterLod& l = cluster.lods[std::size_t(lod)];
      draw.lods[std::size_t(lod)] = {std::int32_t(fine.size()), std::uint32_t(indices.size()),
                                     std::uint32_t(l.indices.size())};
      fine.insert(fine.end(), l.fine.begin(), l.fine.end());
      coarse.insert(coarse.end(), l.coarse.begin(), l.coarse.end());
      indices.insert(indices.end(), l.indices.begin(), l.indices.end());
    }
    r.clusters_.push_back(draw);
    // One mipmapped texture per cluster and kind; level i = LOD i.
    for (const bool normals : {false, true}) {
      const std::vector<Image8>& levels = normals ? texture.normal : texture.albedo;
      gl::Texture t =
          gl::Texture::create_2d(normals ? GL_RGBA8 : GL_SRGB8_ALPHA8, texture.size, texture.size, mesh.lod_count);
      for (int lod = 0; lod < mesh.lod_count; ++lod) {
        const Image8& image = levels[std::size_t(lod)];
        if (image.width != texture.size >> lod || image.height != texture.size >> lod || image.channels != 4)
          return make_error("textures", "cluster " + std::to_string(c) + " LOD " + std::to_string(lod) + " is not a " +
                                            std::to_string(texture.size >> lod) + "^2 RGBA image");
        glTextureSubImage2D(t.id(), lod, 0, 0, image.width, image.height, GL_RGBA, GL_UNSIGNED_BYTE,
                            image.pixels.data());
        r.texture_bytes_ += image.pixels.size();
      }
      glTextureParameteri(t.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
      glTextureParameteri(t.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      glTextureParameteri(t.id(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
      glTextureParameteri(t.id(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
      glTextureParameteri(t.id(), GL_TEXTURE_MAX_LEVEL, mesh.lod_count - 1);
      (normals ? r.normal_ : r.albedo_).push_back(std::move(t));
    }
    // The half-resolution AO, level i = LOD i: ((size >> i) / 2)^2, one channel.
    gl::Texture ao;
    if (!texture.occlusion.empty()) {
      const int side = texture.size / 2;
      if (int(texture.occlusion.size()) != mesh.lod_count || (side >> (mesh.lod_count - 1)) < 1)
        return make_error("textures", "cluster " + std::to_string(c) + " has " +
                                          std::to_string(texture.occlusion.size()) + " AO LODs of a " +
                                          std::to_string(texture.size) + "^2 texture, not " +
                                          std::to_string(mesh.lod_count) + " of at least one texel");
      ao = gl::Texture::create_2d(GL_R8, side, side, mesh.lod_count);
      glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
      for (int lod = 0; lod < mesh.lod_count; ++lod) {
        const Image8& image = texture.occlusion[std::size_t(lod)];
        if (image.width != side >> lod || image.height != side >> lod || image.channels != 1)
          return make_error("textures", "cluster " + std::to_string(c) + " LOD " + std::to_string(lod) +
                                            " AO is not a " + std::to_string(side >> lod) + "^2 one-channel image");
        glTextureSubImage2D(ao.id(), lod, 0, 0, image.width, image.height, GL_RED, GL_UNSIGNED_BYTE,
                            image.pixels.data());
        r.texture_bytes_ += image.pixels.size();
      }
      glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
      glTextureParameteri(ao.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
      glTextureParameteri(ao.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      glTextureParameteri(ao.id(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
      glTextureParameteri(ao.id(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
      glTextureParameteri(ao.id(), GL_TEXTURE_MAX_LEVEL, mesh.lod_count - 1);
    }
    r.occlusion_.push_back(std::move(ao));
  }
  r.white_ = gl::Texture::create_2d(GL_R8, 1, 1, 1);
  {
    const std::uint8_t white = 255;
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTextureSubImage2D(r.white_.id(), 0, 0, 0, 1, 1, GL_RED, GL_UNSIGNED_BYTE, &white);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  }
  r.fine_ = gl::Buffer::of<PbVertex>(fine);
  r.coarse_ = gl::Buffer::of<PbVertex>(coarse);
  r.indices_ = gl::Buffer::of<std::uint32_t>(indices);
  r.vertex_bytes_ = r.fine_.size() + r.coarse_.size();
  r.vao_ = gl::VertexArray::create();
  const GLuint vao = r.vao_.id();
  auto attribute = [vao](GLuint location, GLuint binding, GLuint offset) {
    glEnableVertexArrayAttrib(vao, location);
    glVertexArrayAttribFormat(vao, location, 4, GL_FLOAT, GL_FALSE, offset);
    glVertexArrayAttribBinding(vao, location, binding);
  };
  glVertexArrayVertexBuffer(vao, PB_BINDING_FINE, r.fine_.id(), 0, sizeof(PbVertex));
  glVertexArrayVertexBuffer(vao, PB_BINDING_COARSE, r.coarse_.id(), 0, sizeof(PbVertex));
  attribute(PB_ATTRIB_FINE_POSITION_U, PB_BINDING_FINE, 0);
  attribute(PB_ATTRIB_FINE_NORMAL_V, PB_BINDING_FINE, 16);
  attribute(PB_ATTRIB_COARSE_POSITION_U, PB_BINDING_COARSE, 0);
  attribute(PB_ATTRIB_COARSE_NORMAL_V, PB_BINDING_COARSE, 16);
  glVertexArrayElementBuffer(vao, r.indices_.id());

  const gl::ShaderStage stages[] = {{GL_VERTEX_SHADER, "pb_geometry/geomorph.vert"},
                                    {GL_FRAGMENT_SHADER, "pb_texture/textured.frag"}};
  auto program = gl::Program::load(stages);
  if (!program) return program.error();
  r.program_ = std::move(*program);
  return r;
}

pb_geometry::DrawStats TexturedRenderer::draw(const Camera& camera, const TexturedDrawOptions& options) const {
  pb_geometry::LodBands bands = options.bands;
  bands.lod_count = lod_count_;
  const Frustum frustum = camera.frustum();
  glEnable(GL_DEPTH_TEST);
  glEnable(GL_CULL_FACE);
  const gl::Program& p = program_;
  p.set(PB_UNIFORM_VIEW_PROJECTION, camera.view_projection());
  p.set(PB_UNIFORM_EYE, camera.eye);
  p.set(PB_UNIFORM_LIGHT_DIRECTION, options.to_light);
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
  p.use();
  glBindVertexArray(vao_.id());

  pb_geometry::DrawStats stats;
  const bool forced = options.force_lod >= 0;
  for (std::size_t c = 0; c < clusters_.size(); ++c) {
    if (options.only_cluster >= 0 && std::size_t(options.only_cluster) != c) continue;
    const ClusterDraw& cluster = clusters_[c];
    if (!frustum.visible(cluster.bounds)) {
      ++stats.culled_clusters;
      continue;
    }
    const int lod =
        forced ? std::min(options.force_lod, lod_count_ - 1) : bands.cluster_lod(cluster.bounds, camera.eye);
    const bool morph = options.geomorph && (!forced || options.force_geomorph);
    const pb_geometry::LodBands::Morph m = morph ? bands.morph(lod) : pb_geometry::LodBands::Morph{0.0f, 0.0f};
    p.set(PB_UNIFORM_MORPH_START, m.morph_start);
    p.set(PB_UNIFORM_INV_ZONE, m.inv_zone);
    p.set(PB_UNIFORM_LOD, lod);
    p.set(PBT_UNIFORM_CHART_COLOR, cluster.color);
    p.set(PBT_UNIFORM_STRETCH, cluster.stretch);
    p.set(PBT_UNIFORM_TEXTURE_SIZE, float(cluster.texture_size));
    glBindTextureUnit(PBT_SAMPLER_ALBEDO, albedo_[c].id());
    glBindTextureUnit(PBT_SAMPLER_NORMAL, normal_[c].id());
    const bool ao = occlusion_[c].id() != 0;
    glBindTextureUnit(PBT_SAMPLER_OCCLUSION, ao ? occlusion_[c].id() : white_.id());
    p.set(PBT_UNIFORM_OCCLUSION, options.occlusion && ao ? 1 : 0);
    const Range& range = cluster.lods[std::size_t(lod)];
    glDrawElementsBaseVertex(GL_TRIANGLES, GLsizei(range.index_count), GL_UNSIGNED_INT,
                             reinterpret_cast<const void*>(std::uintptr_t{range.first_index} * sizeof(std::uint32_t)),
                             range.base_vertex);
    ++stats.draw_calls;
    stats.triangles += range.index_count / 3;
    ++stats.lod_histogram[std::size_t(lod)];
  }
  return stats;
}

}  // namespace ictinus::pb_texture
