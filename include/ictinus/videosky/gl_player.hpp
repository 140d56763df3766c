// ictinus/videosky/gl_player.hpp: video-sky playback in OpenGL 4.5 (the talk's
// "Video Playback"): a FrameDecoder thread fills a ring of decoded frames, the
// render thread uploads the two it needs into a texture array, and the warp shader
// (shaders/videosky/sky.frag, math in videosky.glsl = playback.hpp) warps frame i
// forward by t * flow and frame i+1 back by (1 - t) * flow, lerps, restores HDR with
// each frame's SH and adds the sun disk. ictinus::videosky_gl; needs a current context.
//
// Nothing blocks by default: update() uploads what the decoder has and keeps
// showing the last complete pair until the wanted one is decoded.
#pragma once

#include <ictinus/core/image.hpp>
#include <ictinus/core/result.hpp>
#include <ictinus/gl/objects.hpp>
#include <ictinus/gl/program.hpp>
#include <ictinus/videosky/decoder.hpp>
#include <ictinus/videosky/sidecar.hpp>

#include <array>
#include <chrono>
#include <filesystem>
#include <memory>

namespace ictinus::videosky {

enum class SkyView { kHdr = 0, kFlow = 1, kReduced = 2 };  // as VIDEOSKY_VIEW_* in the shader

struct PlayerOptions {
  int ring_capacity = 8;  // decoded frames the decoder may run ahead
  bool use_flow = true;   // false: plain lerp between frames
};

class GlPlayer {
 public:
  // Reads the sidecar, checks the video against it (size and checksum), uploads the
  // flow volume, compiles the shaders and starts the decoder.
  // Errors: as read_sidecar / open_sky, shader compile errors.
  static Result<std::unique_ptr<GlPlayer>> open(const std::filesystem::path& sidecar,
                                                const PlayerOptions& options = {});

  // Makes frames floor(time) and floor(time) + 1 current (time in frames, clamped to
  // [0, frame_count - 1]). Uploads decoded frames as they arrive; returns true when
  // the pair for `time` is on the GPU. `wait` > 0: waits up to that long for it.
  bool update(double time, std::chrono::milliseconds wait = std::chrono::milliseconds(0));

  // Draws the sky into the bound framebuffer as a full-screen triangle at the far
  // plane (depth test GL_LEQUAL), exposed by `exposure` and tone-mapped.
  void draw(const mat4& inverse_view_projection, const vec3& eye, float exposure, SkyView view = SkyView::kHdr);

  // Binds the current frame pair's textures and uniform block (VIDEOSKY_TEXTURE_*,
  // VIDEOSKY_BLOCK) for an application shader that includes videosky/videosky.glsl
  // and looks the HDR sky up itself (videosky_view(videosky_paraboloid_uv(d))): for
  // cloud shadows, say.
  void bind(float exposure = 1.0f) { upload_block(SkyView::kHdr, exposure); }

  // The HDR paraboloid map at the current time as the GPU computes it (size x size,
  // RGB floats, rows as ImageF: row 0 at v = 0): what the GL test compares with
  // decode_sky(). Waits for the GPU.
  ImageF render_paraboloid(int size);

  const Sidecar& sidecar() const { return sidecar_; }
  // The SH and sun at the displayed time (lerp of the two frames' records): what a
  // scene is lit with. Valid after a successful update().
  shlight::SH9Color sh() const;
  vec3 sun_direction() const;
  vec3 sun_irradiance() const;
  double displayed_time() const { return shown_time_; }
  int uploads() const { return uploads_; }
  void set_use_flow(bool use) { options_.use_flow = use; }

 private:
  GlPlayer() = default;
  void upload_block(SkyView view, float exposure);
  int slot_of(int frame) const;

  Sidecar sidecar_;
  PlayerOptions options_;
  std::unique_ptr<FrameDecoder> decoder_;
  gl::Texture frames_, flow_;
  gl::Buffer block_;
  gl::VertexArray vao_;
  gl::Program screen_, paraboloid_;
  std::array<int, 3> slot_frame_{-1, -1, -1};  // which frame each texture layer holds
  int pair_ = 0;                               // frames pair_, pair_ + 1 are displayed
  float t_ = 0.0f;
  double shown_time_ = 0.0;
  int uploads_ = 0;
};

}  // namespace ictinus::videosky
