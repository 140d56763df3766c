// GlPlayer: decoder ring -> texture array -> warp shader.
#include <ictinus/videosky/gl_player.hpp>
#include <ictinus/videosky/sidecar.hpp>

#include <ictinus/videosky/videosky_interface.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>

namespace ictinus::videosky {

namespace {

// std140 mirror of VideoskyFrame / VideoskyBlock in shaders/videosky/videosky.glsl.
struct GlSkyFrame {
  shlight::ShCartesian sh;
  vec4 reduction;      // floor, log_lo, log_hi, layer
  vec4 sun_direction;  // xyz, cos radius
  vec4 sun_radiance;
};
struct GlSkyBlock {
  GlSkyFrame frame[2];
  vec4 interp;       // t, flow layer, use flow, exposure
  vec4 attenuation;  // inner, outer, view, unused
  vec4 attenuation_sun;
};
static_assert(sizeof(GlSkyFrame) == 10 * 16, "GlSkyFrame must match VideoskyFrame (std140)");
static_assert(sizeof(GlSkyBlock) == 23 * 16, "GlSkyBlock must match VideoskyBlock (std140)");

// gl::Texture and gl::Buffer create 2D textures and filled buffers only; these wrap
// the array textures and the dynamic block made here so RAII still deletes them.
gl::Texture adopt_texture(GLuint id) {
  gl::Texture t;
  static_cast<gl::Handle<gl::detail::TextureTraits>&>(t) = gl::Handle<gl::detail::TextureTraits>(id);
  return t;
}
gl::Buffer adopt_buffer(GLuint id) {
  gl::Buffer b;
  static_cast<gl::Handle<gl::detail::BufferTraits>&>(b) = gl::Handle<gl::detail::BufferTraits>(id);
  return b;
}

GlSkyFrame gl_frame(const FrameParams& p, int layer) {
  GlSkyFrame f{};
  f.sh = shlight::sh_cartesian(p.sh);
  f.reduction = vec4(p.floor, p.log_lo, p.log_hi, float(layer));
  f.sun_direction = vec4(p.sun_direction, std::cos(p.sun_radius_deg * (kPi / 180.0f)));
  f.sun_radiance = vec4(sun_disk_radiance(p.sun_irradiance, p.sun_radius_deg), 0.0f);
  return f;
}

}  // namespace

Result<std::unique_ptr<GlPlayer>> GlPlayer::open(const std::filesystem::path& sidecar_path,
                                                 const PlayerOptions& options) {
  auto sidecar = read_sidecar(sidecar_path);
  if (!sidecar) return sidecar.error();
  std::unique_ptr<GlPlayer> p(new GlPlayer());
  p->sidecar_ = std::move(*sidecar);
  p->options_ = options;
  const Sidecar& s = p->sidecar_;
  const std::filesystem::path video = sidecar_path.parent_path() / s.video_name;
  {
    std::ifstream in(video, std::ios::binary);
    if (!in) return make_error(video.string(), "the sidecar's video is missing");
    std::vector<std::byte> bytes(std::filesystem::file_size(video));
    in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(bytes.size()));
    if (bytes.size() != s.video_bytes || crc32(bytes) != s.video_crc)
      return make_error(video.string(), "the video does not match its sidecar (size or checksum): corrupt or replaced");
  }
  auto decoder = FrameDecoder::open(video, s.frame_count, s.size, std::max(options.ring_capacity, 2));
  if (!decoder) return decoder.error();
  p->decoder_ = std::move(*decoder);

  const gl::ShaderStage stages[] = {{GL_VERTEX_SHADER, "videosky/sky.vert"}, {GL_FRAGMENT_SHADER, "videosky/sky.frag"}};
  auto screen = gl::Program::load(stages);
  if (!screen) return screen.error();
  const std::pair<std::string, std::string> paraboloid_define[] = {{"PARABOLOID_OUTPUT", "1"}};
  auto paraboloid = gl::Program::load(stages, paraboloid_define);
  if (!paraboloid) return paraboloid.error();
  p->screen_ = std::move(*screen);
  p->paraboloid_ = std::move(*paraboloid);

  // Three layers: the displayed pair and the next frame, uploaded as it arrives.
  GLuint id = 0;
  glCreateTextures(GL_TEXTURE_2D_ARRAY, 1, &id);
  glTextureStorage3D(id, 1, GL_RGB8, s.size, s.size, 3);
  p->frames_ = adopt_texture(id);
  // The flow volume (the talk's 16 x 16 x N R16G16), one layer per frame pair.
  const int pairs = std::max(s.frame_count - 1, 1);
  glCreateTextures(GL_TEXTURE_2D_ARRAY, 1, &id);
  glTextureStorage3D(id, 1, GL_RG16F, s.flow_grid, s.flow_grid, pairs);
  std::vector<std::uint32_t> halves(std::size_t(s.flow_grid) * s.flow_grid * pairs, 0u);
  for (std::size_t k = 0; k < s.flow.size(); ++k)
    for (std::size_t i = 0; i < s.flow[k].size(); ++i) halves[k * s.flow[k].size() + i] = pack_flow(s.flow[k][i]);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTextureSubImage3D(id, 0, 0, 0, 0, s.flow_grid, s.flow_grid, pairs, GL_RG, GL_HALF_FLOAT, halves.data());
  p->flow_ = adopt_texture(id);
  for (GLuint t : {p->frames_.id(), p->flow_.id()}) {
    glTextureParameteri(t, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTextureParameteri(t, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTextureParameteri(t, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTextureParameteri(t, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  }
  {
    GLuint b = 0;
    glCreateBuffers(1, &b);
    glNamedBufferStorage(b, sizeof(GlSkyBlock), nullptr, GL_DYNAMIC_STORAGE_BIT);
    p->block_ = adopt_buffer(b);
  }
  p->vao_ = gl::VertexArray::create();
  return p;
}

int GlPlayer::slot_of(int frame) const {
  for (int i = 0; i < 3; ++i)
    if (slot_frame_[i] == frame) return i;
  return -1;
}

bool GlPlayer::update(double time, std::chrono::milliseconds wait) {
  const int n = sidecar_.frame_count;
  time = std::clamp(time, 0.0, double(n - 1));
  int a = int(std::floor(time));
  float t = float(time - a);
  if (a >= n - 1) a = std::max(n - 2, 0), t = n > 1 ? 1.0f : 0.0f;
  const int b = std::min(a + 1, n - 1);
  const auto deadline = std::chrono::steady_clock::now() + wait;
  bool sought = false;
  while (slot_of(a) < 0 || slot_of(b) < 0) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    std::optional<DecodedFrame> f = left.count() > 0 ? decoder_->pop(left) : decoder_->try_pop();
    if (!f) {
      if (left.count() <= 0 || !decoder_->error().empty()) return false;  // not decoded yet: keep the last pair
      continue;
    }
    const int index = f->index;
    if (index == a || index == b || index == b + 1) {
      // Upload into a layer that holds neither a nor b.
      int slot = slot_of(index);
      for (int i = 0; i < 3 && slot < 0; ++i)
        if (slot_frame_[i] != a && slot_frame_[i] != b) slot = i;
      glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
      glTextureSubImage3D(frames_.id(), 0, 0, 0, slot, f->width, f->height, 1, GL_BGR, GL_UNSIGNED_BYTE, f->bgr.data());
      slot_frame_[slot] = index;
      ++uploads_;
    } else if (index > b + 1 && !sought) {  // the decoder is past the pair (a jump back): restart it there
      decoder_->seek(slot_of(a) < 0 ? a : b);
      sought = true;
    }  // index < a: the decoder is catching up; drop the frame
    decoder_->recycle(std::move(*f));
  }
  pair_ = a;
  t_ = t;
  shown_time_ = double(a) + t;
  return true;
}

void GlPlayer::upload_block(SkyView view, float exposure) {
  const int a = pair_, b = std::min(pair_ + 1, sidecar_.frame_count - 1);
  GlSkyBlock block{};
  block.frame[0] = gl_frame(sidecar_.frames[a], std::max(slot_of(a), 0));
  block.frame[1] = gl_frame(sidecar_.frames[b], std::max(slot_of(b), 0));
  const bool flow = options_.use_flow && sidecar_.frame_count > 1;
  block.interp = vec4(t_, float(std::min(a, int(sidecar_.flow.size()) - 1)), flow ? 1.0f : 0.0f, exposure);
  block.attenuation = vec4(sidecar_.attenuation.inner_deg, sidecar_.attenuation.outer_deg, float(int(view)), 0.0f);
  block.attenuation_sun = vec4(sun_direction(), 0.0f);
  glNamedBufferSubData(block_.id(), 0, sizeof block, &block);
  glBindBufferBase(GL_UNIFORM_BUFFER, VIDEOSKY_BLOCK, block_.id());
  glBindTextureUnit(VIDEOSKY_TEXTURE_FRAMES, frames_.id());
  glBindTextureUnit(VIDEOSKY_TEXTURE_FLOW, flow_.id());
}

void GlPlayer::draw(const mat4& inverse_view_projection, const vec3& eye, float exposure, SkyView view) {
  upload_block(view, exposure);
  screen_.use();
  screen_.set(VIDEOSKY_UNIFORM_INV_VIEW_PROJECTION, inverse_view_projection);
  screen_.set(VIDEOSKY_UNIFORM_EYE, eye);
  glBindVertexArray(vao_.id());
  glDepthFunc(GL_LEQUAL);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glDepthFunc(GL_LESS);
}

ImageF GlPlayer::render_paraboloid(int size) {
  const gl::Texture color = gl::Texture::create_2d(GL_RGBA32F, size, size);
  GLuint fbo = 0;
  glCreateFramebuffers(1, &fbo);
  glNamedFramebufferTexture(fbo, GL_COLOR_ATTACHMENT0, color.id(), 0);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glViewport(0, 0, size, size);
  glDisable(GL_DEPTH_TEST);
  upload_block(SkyView::kHdr, 1.0f);
  paraboloid_.use();
  paraboloid_.set(VIDEOSKY_UNIFORM_OUTPUT_SIZE, vec2(float(size)));
  glBindVertexArray(vao_.id());
  glDrawArrays(GL_TRIANGLES, 0, 3);
  std::vector<vec4> pixels(std::size_t(size) * size);
  glGetTextureImage(color.id(), 0, GL_RGBA, GL_FLOAT, GLsizei(pixels.size() * sizeof(vec4)), pixels.data());
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glDeleteFramebuffers(1, &fbo);
  glEnable(GL_DEPTH_TEST);
  ImageF out(size, size, 3);
  for (std::size_t i = 0; i < pixels.size(); ++i)
    for (int c = 0; c < 3; ++c) out.pixels[i * 3 + c] = pixels[i][c];  // GL row 0 = v near 0 = ImageF row 0
  return out;
}

shlight::SH9Color GlPlayer::sh() const {
  const int b = std::min(pair_ + 1, sidecar_.frame_count - 1);
  return sidecar_.frames[pair_].sh * (1.0f - t_) + sidecar_.frames[b].sh * t_;
}
vec3 GlPlayer::sun_direction() const {
  const int b = std::min(pair_ + 1, sidecar_.frame_count - 1);
  return glm::normalize(glm::mix(sidecar_.frames[pair_].sun_direction, sidecar_.frames[b].sun_direction, t_));
}
vec3 GlPlayer::sun_irradiance() const {
  const int b = std::min(pair_ + 1, sidecar_.frame_count - 1);
  return glm::mix(sidecar_.frames[pair_].sun_irradiance, sidecar_.frames[b].sun_irradiance, t_);
}

}  // namespace ictinus::videosky
