// samples/parthenon/renderers.hpp: the demo's geometry passes beside the
// streamer: the brute-force baseline, the instanced statues, the G-buffer.
#pragma once

#include <ictinus/cbh/gl_renderer.hpp>
#include <ictinus/core/camera.hpp>
#include <ictinus/core/lod.hpp>
#include <ictinus/core/result.hpp>
#include <ictinus/pb_geometry/gl_renderer.hpp>
#include <ictinus/pb_texture/gl_renderer.hpp>
#include <ictinus/pipeline/gl_streamer.hpp>
#include <ictinus/pipeline/package_io.hpp>
#include <ictinus/streaming/package.hpp>

#include <ictinus/pb_geometry/pb_interface.h>

#include <checks.hpp>
#include "../../shaders/parthenon/parthenon_interface.h"

#include <cmath>
#include <initializer_list>
#include <memory>
#include <optional>
#include <vector>

namespace ictinus::parthenon {

static_assert(PARTHENON_UNIFORM_MATERIAL >= PB_UNIFORM_APPLICATION &&
                  PARTHENON_UNIFORM_MATERIAL < PB_UNIFORM_APPLICATION_END,
              "the G-buffer's uniforms take the application's locations of pb_interface.h's registry");

// The baseline's renderer of a package: every cluster at LOD 0, one draw each, no
// culling; with the package's textures where it has them (all of LOD 0's, mip-mapped
// by the hardware: the reference the texture LOD approximates).
struct BruteForce {
  std::optional<pb_geometry::GlRenderer> plain;
  std::optional<pb_texture::GlRenderer> textured;

  static Result<void> create(BruteForce& b, const streaming::Package& package) {
    auto pm = pipeline::read_mesh(package);
    if (!pm) return pm.error();
    if (package.info().has_textures) {
      auto textures = pipeline::read_textures(package);
      if (!textures) return textures.error();
      auto renderer = pb_texture::GlRenderer::create(*pm, *textures, "parthenon/gbuffer_textured.frag");
      if (!renderer) return renderer.error();
      b.textured.emplace(std::move(*renderer));
      return {};
    }
    auto renderer =
        pb_geometry::GlRenderer::create(*pm, pb_geometry::ParentSource::kCoarseBuffer, "parthenon/gbuffer.frag");
    if (!renderer) return renderer.error();
    b.plain.emplace(std::move(*renderer));
    return {};
  }
  explicit operator bool() const { return plain || textured; }
  const gl::Program& program() const { return plain ? plain->program() : textured->program(); }
  // Into the G-buffer; `lod_colors` is the LOD view (untextured only: the textured one shows its albedo).
  pb_geometry::DrawStats draw(const Camera& camera, const LodBands& bands, bool lod_colors) const {
    if (textured)
      return textured->draw(
          camera,
          {.bands = bands, .force_lod = 0, .frustum_culling = false, .blend = pb_texture::TextureBlend::kHardware});
    pb_geometry::DrawOptions draw{.bands = bands, .force_lod = 0, .frustum_culling = false};
    draw.view = lod_colors ? pb_geometry::ViewMode::kLod : pb_geometry::ViewMode::kLit;
    return plain->draw(camera, draw);
  }
  std::uint64_t video_bytes() const {
    return plain ? plain->vertex_bytes() + plain->index_bytes()
                 : textured->vertex_bytes() + textured->index_bytes() + textured->texture_bytes();
  }
};

// The statues: one package at many places, streamed (the demo) or all of LOD 0
// resident (the baseline), in the G-buffer with the statue material.
struct Statues {
  std::vector<vec3> offsets;
  LodBands bands;
  std::unique_ptr<pipeline::GlStreamer> streamer;
  BruteForce brute;
  std::optional<cbh::CoarseBuffer> coarse;
  std::optional<cbh::GlRenderer> casters;

  static Result<void> create(Statues& s, const streaming::Package& package, std::vector<vec3> offsets, bool brute_force,
                             pipeline::StreamerOptions options) {
    s.offsets = std::move(offsets);
    const streaming::PackageInfo& info = package.info();
    s.bands = {.s = 0.5f, .lod_count = info.lod_count};
    s.bands.k = LodBands::min_k(info.max_cluster_radius, s.bands.s);
    if (brute_force) {
      if (auto made = BruteForce::create(s.brute, package); !made) return made.error();
      s.brute.program().set(PARTHENON_UNIFORM_MATERIAL, PARTHENON_MATERIAL_STATUE);
      auto cb = pipeline::read_cbh(package);
      if (!cb) return cb.error();
      s.coarse.emplace(std::move(*cb));
      auto cr = cbh::GlRenderer::create(*s.coarse);  // casters only: depth
      if (!cr) return cr.error();
      s.casters.emplace(std::move(*cr));
      return {};
    }
    auto streamer = pipeline::GlStreamer::create(package, options);
    if (!streamer) return streamer.error();
    s.streamer = std::move(*streamer);
    s.streamer->for_each_program(
        [](const gl::Program& p) { p.set(PARTHENON_UNIFORM_MATERIAL, PARTHENON_MATERIAL_STATUE); });
    return {};
  }

  void update(const Camera& camera) {
    if (streamer) streamer->update(camera, bands, offsets);
  }
  bool prefill(const Camera& camera, double seconds) {
    return !streamer || streamer->prefill(camera, bands, offsets, seconds);
  }
  // Shadow casters: each statue's coarse buffer in one draw.
  std::uint64_t draw_casters(const mat4& light_view_projection) const {
    for (const vec3& offset : offsets) {
      const mat4 vp = light_view_projection * glm::translate(mat4(1.0f), offset);
      streamer ? streamer->draw_casters(vp) : void(casters->draw_casters(vp));
    }
    return offsets.size();
  }
  // Into the G-buffer; adds the triangles and draws.
  void draw(const Camera& camera, const vec3& to_sun, bool lod_colors, std::uint64_t& triangles,
            std::uint64_t& draw_calls) const {
    if (brute) {
      for (const vec3& offset : offsets) {
        Camera moved = camera;  // each instance in its own space: the eye moves, the geometry does not
        moved.eye -= offset;
        moved.target -= offset;
        const pb_geometry::DrawStats d = brute.draw(moved, bands, lod_colors);
        triangles += d.triangles;
        draw_calls += d.draw_calls;
      }
      return;
    }
    if (!streamer) return;  // no statues
    const pipeline::StreamerFrameStats d = streamer->draw(camera, bands, offsets, to_sun, lod_colors);
    triangles += d.triangles;
    draw_calls += d.draw_calls;
  }
};

// The G-buffer, and the visibility buffer the streamed geometry draws into first
// (its ids and the G-buffer's depth and stencil; the streamers' resolve() then writes
// the G-buffer, testing the stencil).
struct GBuffer {
  gl::Texture albedo, normal, bent, depth, ids;
  gl::FramebufferHandle framebuffer, visibility;

  static Result<GBuffer> create(ivec2 size) {
    GBuffer g;
    g.albedo = gl::Texture::create_2d(GL_RGBA8, size.x, size.y);
    g.normal = gl::Texture::create_2d(GL_RGBA8, size.x, size.y);
    g.bent = gl::Texture::create_2d(GL_RGBA8, size.x, size.y);
    g.depth = gl::Texture::create_2d(GL_DEPTH32F_STENCIL8, size.x, size.y);  // sampled: the depth
    g.ids = gl::Texture::create_2d(GL_RG32UI, size.x, size.y);
    const gl::Attachment visibility[] = {{GL_COLOR_ATTACHMENT0, g.ids.id()},
                                         {GL_DEPTH_STENCIL_ATTACHMENT, g.depth.id()}};
    auto vis = gl::framebuffer_of(visibility, "visibility buffer");
    if (!vis) return vis.error();
    g.visibility = std::move(*vis);
    const gl::Attachment targets[] = {{GL_COLOR_ATTACHMENT0 + PARTHENON_OUT_ALBEDO, g.albedo.id()},
                                      {GL_COLOR_ATTACHMENT0 + PARTHENON_OUT_NORMAL, g.normal.id()},
                                      {GL_COLOR_ATTACHMENT0 + PARTHENON_OUT_BENT, g.bent.id()},
                                      {GL_DEPTH_STENCIL_ATTACHMENT, g.depth.id()}};
    auto framebuffer = gl::framebuffer_of(targets, "g-buffer");
    if (!framebuffer) return framebuffer.error();
    g.framebuffer = std::move(*framebuffer);
    return g;
  }
  // Cleared, and bound: the visibility buffer (ids 0: nothing) or the G-buffer.
  void begin(ivec2 size, bool visibility_buffer) const {
    glBindFramebuffer(GL_FRAMEBUFFER, framebuffer.id());
    glViewport(0, 0, size.x, size.y);
    glClearColor(0, 0, 0, 0);
    glClearDepth(1.0);
    glClearStencil(0);
    glStencilMask(0xff);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    if (!visibility_buffer) return;
    glBindFramebuffer(GL_FRAMEBUFFER, visibility.id());
    const GLuint none[4] = {0, 0, 0, 0};
    glClearBufferuiv(GL_COLOR, 0, none);
  }
  // The visibility buffer's pixels into the G-buffer (bound after this); returns the passes.
  int resolve(ivec2 size, const Camera& camera, std::initializer_list<pipeline::GlStreamer*> streamers) const {
    glBindFramebuffer(GL_FRAMEBUFFER, framebuffer.id());
    int passes = 0;
    for (pipeline::GlStreamer* s : streamers)
      if (s) passes += s->resolve(ids.id(), size, camera);
    return passes;
  }
};

// The demo's failed loads (the scene's streamer and the statues'), each printed
// once as it happens; report() returns how many there were so far.
struct LoadFailures {
  std::size_t printed[2] = {};
  std::size_t report(const pipeline::GlStreamer* scene, const pipeline::GlStreamer* statues) {
    const pipeline::GlStreamer* streamers[] = {scene, statues};
    std::size_t all = 0;
    for (int i = 0; i < 2; ++i) {
      if (!streamers[i]) continue;
      samples::report_load_failures("parthenon_demo", streamers[i]->load_failures(), printed[i]);
      all += streamers[i]->load_failures().size();
    }
    return all;
  }
};

}  // namespace ictinus::parthenon
