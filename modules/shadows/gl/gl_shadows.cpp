// Sun shadows in GL: see include/ictinus/shadows/gl_shadows.hpp.
#include <ictinus/shadows/gl_shadows.hpp>

#include <ictinus/shadows/reprojection.hpp>

#include <ictinus/shadows/shadows_interface.h>

#include <cmath>
#include <string>
#include <vector>

namespace ictinus::shadows {

namespace {

constexpr int kNoiseSize = 16;  // the rotation noise tiles the screen every 16 pixels

gl::Handle<gl::detail::FramebufferTraits> new_framebuffer() {
  GLuint id = 0;
  glCreateFramebuffers(1, &id);
  return gl::Handle<gl::detail::FramebufferTraits>(id);
}

Result<void> check_complete(GLuint framebuffer, const char* what) {
  const GLenum status = glCheckNamedFramebufferStatus(framebuffer, GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE)
    return make_error(what, "framebuffer incomplete (status " + std::to_string(status) + ")");
  return {};
}

Result<gl::Program> load(std::span<const std::filesystem::path> dirs, const char* vertex, const char* fragment,
                         std::span<const std::pair<std::string, std::string>> defines = {}) {
  const gl::ShaderStage stages[] = {{GL_VERTEX_SHADER, vertex}, {GL_FRAGMENT_SHADER, fragment}};
  return gl::Program::load(stages, defines, dirs);
}

void nearest_clamp(GLuint texture) {
  glTextureParameteri(texture, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTextureParameteri(texture, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTextureParameteri(texture, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTextureParameteri(texture, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
}

}  // namespace

Result<GlShadowMap> GlShadowMap::create(int resolution) {
  if (resolution < 16 || resolution > 16384)
    return make_error("shadow map resolution " + std::to_string(resolution), "expected 16..16384 texels");
  GlShadowMap m;
  m.resolution_ = resolution;
  m.depth_ = gl::Texture::create_2d(GL_DEPTH_COMPONENT32F, resolution, resolution);
  const GLuint t = m.depth_.id();
  glTextureParameteri(t, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
  glTextureParameteri(t, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
  glTextureParameteri(t, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTextureParameteri(t, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTextureParameteri(t, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_BORDER);
  glTextureParameteri(t, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_BORDER);
  const float far_border[4] = {1.0f, 1.0f, 1.0f, 1.0f};
  glTextureParameterfv(t, GL_TEXTURE_BORDER_COLOR, far_border);
  m.framebuffer_ = new_framebuffer();
  glNamedFramebufferTexture(m.framebuffer_.id(), GL_DEPTH_ATTACHMENT, t, 0);
  glNamedFramebufferDrawBuffer(m.framebuffer_.id(), GL_NONE);
  glNamedFramebufferReadBuffer(m.framebuffer_.id(), GL_NONE);
  if (auto ok = check_complete(m.framebuffer_.id(), "shadow map"); !ok) return ok.error();
  return m;
}

void GlShadowMap::render(const LightFit& fit, const CasterCallback& draw) const {
  glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_.id());
  glViewport(0, 0, resolution_, resolution_);
  glDepthMask(GL_TRUE);
  glClearDepth(1.0);
  glClear(GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  // Both faces: a ground plane or a thin wall is a caster seen from either side.
  glDisable(GL_CULL_FACE);
  if (fit.resolution == resolution_ && draw) draw(fit.view_projection);
}

Result<GlShadows> GlShadows::create(ivec2 size, int map_resolution,
                                    std::span<const std::filesystem::path> shader_dirs) {
  if (size.x <= 0 || size.y <= 0 || size.x > 16384 || size.y > 16384)
    return make_error("shadow target size " + std::to_string(size.x) + "x" + std::to_string(size.y),
                      "expected 1..16384 per side");
  auto map = GlShadowMap::create(map_resolution);
  if (!map) return map.error();
  GlShadows r;
  r.map_ = std::move(*map);
  r.size_ = size;
  auto caster = load(shader_dirs, "shadows/caster.vert", "shadows/caster.frag");
  if (!caster) return caster.error();
  auto resolve = load(shader_dirs, "shadows/fullscreen.vert", "shadows/resolve.frag");
  if (!resolve) return resolve.error();
  const std::pair<std::string, std::string> amortized[] = {{"SHADOWS_RESOLVE_AMORTIZED", "1"}};
  auto resolve_amortized = load(shader_dirs, "shadows/fullscreen.vert", "shadows/resolve.frag", amortized);
  if (!resolve_amortized) return resolve_amortized.error();
  auto mask = load(shader_dirs, "shadows/fullscreen.vert", "shadows/edge_mask.frag");
  if (!mask) return mask.error();
  auto blur = load(shader_dirs, "shadows/fullscreen.vert", "shadows/edge_blur.frag");
  if (!blur) return blur.error();
  r.caster_ = std::move(*caster);
  r.resolve_ = std::move(*resolve);
  r.resolve_amortized_ = std::move(*resolve_amortized);
  r.mask_ = std::move(*mask);
  r.blur_ = std::move(*blur);

  std::vector<vec2> noise(kNoiseSize * kNoiseSize);
  rotation_noise(noise);
  r.noise_ = gl::Texture::create_2d(GL_RG32F, kNoiseSize, kNoiseSize);
  glTextureSubImage2D(r.noise_.id(), 0, 0, 0, kNoiseSize, kNoiseSize, GL_RG, GL_FLOAT, noise.data());
  nearest_clamp(r.noise_.id());

  // Half floats: a view depth's rounding (2^-11 relative) is 20 times below the 1%
  // mismatch that rejects history, and the factors need far less.
  for (auto* textures : {&r.history_, &r.subsets_})
    for (auto& t : *textures) {
      t = gl::Texture::create_2d(GL_RGBA16F, size.x, size.y);
      nearest_clamp(t.id());
    }
  r.final_ = gl::Texture::create_2d(GL_R16F, size.x, size.y);
  nearest_clamp(r.final_.id());
  GLuint stencil = 0;
  glCreateRenderbuffers(1, &stencil);
  r.stencil_ = gl::Handle<gl::detail::RenderbufferTraits>(stencil);
  glNamedRenderbufferStorage(stencil, GL_DEPTH24_STENCIL8, size.x, size.y);

  const GLenum resolve_buffers[] = {GL_COLOR_ATTACHMENT0 + SHADOWS_OUTPUT_HISTORY,
                                    GL_COLOR_ATTACHMENT0 + SHADOWS_OUTPUT_FINAL,
                                    GL_COLOR_ATTACHMENT0 + SHADOWS_OUTPUT_SUBSETS};
  for (int i = 0; i < 2; ++i) {
    r.resolve_fbo_[i] = new_framebuffer();
    const GLuint fbo = r.resolve_fbo_[i].id();
    glNamedFramebufferTexture(fbo, GL_COLOR_ATTACHMENT0 + SHADOWS_OUTPUT_HISTORY, r.history_[i].id(), 0);
    glNamedFramebufferTexture(fbo, GL_COLOR_ATTACHMENT0 + SHADOWS_OUTPUT_FINAL, r.final_.id(), 0);
    glNamedFramebufferTexture(fbo, GL_COLOR_ATTACHMENT0 + SHADOWS_OUTPUT_SUBSETS, r.subsets_[i].id(), 0);
    glNamedFramebufferDrawBuffers(fbo, 3, resolve_buffers);
    if (auto ok = check_complete(fbo, "shadow resolve"); !ok) return ok.error();
  }
  r.blur_fbo_ = new_framebuffer();
  glNamedFramebufferTexture(r.blur_fbo_.id(), GL_COLOR_ATTACHMENT0, r.final_.id(), 0);
  glNamedFramebufferRenderbuffer(r.blur_fbo_.id(), GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER, stencil);
  if (auto ok = check_complete(r.blur_fbo_.id(), "shadow edge blur"); !ok) return ok.error();
  r.empty_vao_ = gl::VertexArray::create();
  return r;
}

Result<void> GlShadows::set_settings(const ShadowSettings& s) {
  if (!s.amortized && !supported_tap_count(s.taps))
    return make_error("pcf taps " + std::to_string(s.taps), "expected 1, 4 or 16");
  if (!(s.filter_radius_texels > 0.0f)) return make_error("filter radius", "must be positive");
  if (!(s.depth_tolerance > 0.0f && s.blur_depth_tolerance > 0.0f))
    return make_error("depth tolerance", "must be positive");
  if (!(s.bias.constant_texels >= 0.0f && s.bias.slope_texels >= 0.0f && s.bias.max_slope > 0.0f))
    return make_error("depth bias", "negative, NaN or no maximum slope");
  if (s.amortized != settings_.amortized) have_history_ = false;
  settings_ = s;
  return {};
}

void GlShadows::render_map(const LightFit& fit, const CasterCallback& draw) {
  map_timer_.begin(frame_);
  map_.render(fit, draw);
  map_timer_.end();
  map_fit_ = fit;
  map_drawn_ = true;
}

bool GlShadows::update_map(const LightFit& fit, std::uint64_t casters_version, const CasterCallback& draw) {
  if (map_drawn_ && casters_version == map_casters_version_ && map_still_serves(map_fit_, fit)) {
    map_timer_.begin(frame_);  // an empty stage: its time is the map's cost this frame
    map_timer_.end();
    return false;
  }
  render_map(fit, draw);
  map_casters_version_ = casters_version;
  return true;
}

void GlShadows::resolve(const ResolveInput& input, const LightFit& fit) {
  const int previous = current_, next = 1 - current_;
  // No history: no stored depth matches (0 is "no history"), so nothing is reused.
  if (!have_history_) glClearTexImage(history_[previous].id(), 0, GL_RGBA, GL_FLOAT, nullptr);

  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glDisable(GL_BLEND);
  glDisable(GL_STENCIL_TEST);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glBindVertexArray(empty_vao_.id());

  resolve_timer_.begin(frame_);
  glBindFramebuffer(GL_FRAMEBUFFER, resolve_fbo_[next].id());
  glViewport(0, 0, size_.x, size_.y);
  const bool amortized = settings_.amortized;
  const gl::Program& resolve = amortized ? resolve_amortized_ : resolve_;
  const std::span<const vec2> taps = poisson_disk(amortized ? 16 : settings_.taps);
  const int count = amortized ? kAmortizedTaps : int(taps.size());
  const int subset = amortized ? int(frame_ % kAmortizedSubsets) : 0;
  const int first = kAmortizedTaps * subset;
  glProgramUniform2fv(resolve.id(), SHADOWS_UNIFORM_TAPS, GLsizei(taps.size()), &taps[0].x);
  resolve.set(SHADOWS_UNIFORM_INVERSE_VIEW_PROJECTION, glm::inverse(input.view_projection));
  resolve.set(SHADOWS_UNIFORM_PREVIOUS_VIEW_PROJECTION, previous_view_projection_);
  const PreviousCamera previous_camera = shadows::previous_camera(previous_view_projection_);
  resolve.set(SHADOWS_UNIFORM_PREVIOUS_INVERSE_VIEW_PROJECTION, previous_camera.inverse_view_projection);
  resolve.set(SHADOWS_UNIFORM_PREVIOUS_EYE, previous_camera.eye);
  resolve.set(SHADOWS_UNIFORM_PREVIOUS_ROW3, previous_camera.row3);
  resolve.set(SHADOWS_UNIFORM_LIGHT_VIEW_PROJECTION, fit.view_projection);
  resolve.set(SHADOWS_UNIFORM_LIGHT_ROTATION, mat3(fit.view));
  resolve.set(SHADOWS_UNIFORM_TAP_COUNT, count);
  resolve.set(SHADOWS_UNIFORM_TAP_FIRST, first);
  resolve.set(SHADOWS_UNIFORM_FILTER_RADIUS, count == 1 ? 0.0f : settings_.filter_radius_texels);
  resolve.set(SHADOWS_UNIFORM_MAP_SIZE, float(map_.resolution()));
  resolve.set(SHADOWS_UNIFORM_BIAS,
              vec3(settings_.bias.constant_texels, settings_.bias.slope_texels, settings_.bias.max_slope));
  resolve.set(SHADOWS_UNIFORM_TEXEL_TO_WINDOW, fit.texel_world / fit.depth_range);
  resolve.set(SHADOWS_UNIFORM_TO_SUN, fit.to_sun);
  // A noise cell is the power of two at or above a texel, so that the fit's texel
  // changing a little from frame to frame keeps every point's rotation.
  resolve.set(SHADOWS_UNIFORM_NOISE_CELL, std::exp2(std::ceil(std::log2(fit.texel_world))));
  resolve.set(SHADOWS_UNIFORM_SUBSET, subset);
  resolve.set(SHADOWS_UNIFORM_DEPTH_TOLERANCE, settings_.depth_tolerance);
  const mat4& vp = input.view_projection;
  resolve.set(SHADOWS_UNIFORM_VIEW_PROJECTION_ROW3, vec4(vp[0][3], vp[1][3], vp[2][3], vp[3][3]));
  const GLuint textures[] = {input.depth_texture, input.normal_texture, map_.texture(), noise_.id(),
                             history_[previous].id()};
  glBindTextures(SHADOWS_UNIT_DEPTH, 5, textures);
  glBindTextureUnit(SHADOWS_UNIT_SUBSETS, subsets_[previous].id());
  resolve.use();
  glDrawArrays(GL_TRIANGLES, 0, 3);
  resolve_timer_.end();

  blur_timer_.begin(frame_);
  if (settings_.edge_blur) {
    glBindFramebuffer(GL_FRAMEBUFFER, blur_fbo_.id());
    glStencilMask(0xFF);
    glClearStencil(0);
    glClear(GL_STENCIL_BUFFER_BIT);
    glEnable(GL_STENCIL_TEST);
    // Mask: survivors (penumbra pixels) set the stencil; nothing else is written.
    glStencilFunc(GL_ALWAYS, 1, 0xFF);
    glStencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
    glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    const GLuint history_now[] = {history_[next].id()};
    glBindTextures(SHADOWS_UNIT_HISTORY, 1, history_now);
    mask_.set(SHADOWS_UNIFORM_EDGE_THRESHOLD, settings_.edge_threshold);
    mask_.use();
    glDrawArrays(GL_TRIANGLES, 0, 3);
    // Blur where the stencil is set; the stencil test runs before the shader.
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glStencilFunc(GL_EQUAL, 1, 0xFF);
    glStencilOp(GL_KEEP, GL_KEEP, GL_KEEP);
    blur_.set(SHADOWS_UNIFORM_BLUR_DEPTH_TOLERANCE, settings_.blur_depth_tolerance);
    blur_.use();
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glDisable(GL_STENCIL_TEST);
  }
  blur_timer_.end();

  const GLuint none[] = {0, 0, 0, 0, 0, 0, 0, 0};
  glBindTextures(SHADOWS_UNIT_DEPTH, 8, none);
  current_ = next;
  have_history_ = true;
  previous_view_projection_ = input.view_projection;
  ++frame_;
}

PassTimes GlShadows::times() {
  auto latest = [&](gl::GpuTimer& timer, double& into) {
    samples_.clear();  // keeps its capacity: no allocation after the first frames
    timer.collect(samples_);
    if (!samples_.empty()) into = samples_.back().milliseconds;
  };
  latest(map_timer_, times_.shadow_map_ms);
  latest(resolve_timer_, times_.resolve_ms);
  latest(blur_timer_, times_.edge_blur_ms);
  return times_;
}

}  // namespace ictinus::shadows
