// videosky_sample: the HDR video sky (the talk's "Video Skybox") around a small
// scene lit by it: each frame's SH irradiance as ambient plus its sun as a
// directional light. The sky plays at --speed input frames per second, warped
// between frames by the optic flow (--no-flow: plain lerp). Without an input it
// generates a small default day (Athens, summer, Preetham sky with moving clouds)
// into a cache folder once.
//
//   videosky_sample [SKY.isky] [--speed F] [--time T] [--exposure E] [--no-flow]
//                   [--debug-view flow|reduced] [common options]
#include <app.hpp>
#include <cache.hpp>
#include <checks.hpp>
#include <cli.hpp>

#include <ictinus/gl/gl.hpp>
#include <ictinus/gl/objects.hpp>
#include <ictinus/gl/program.hpp>
#include <ictinus/videosky/gl_player.hpp>
#include <ictinus/videosky/preprocess.hpp>
#include <ictinus/videosky/sidecar.hpp>
#include <ictinus/videosky/sky_model.hpp>

#include <ictinus/videosky/videosky_interface.h>

#include <imgui.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace ictinus;
using namespace ictinus::videosky;

namespace {

struct Vertex {
  vec3 position, normal, albedo;
};

// An axis-aligned box from `lo` to `hi`, flat-shaded, counter-clockwise outside.
void add_box(std::vector<Vertex>& v, vec3 lo, vec3 hi, vec3 albedo) {
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      vec3 n(0.0f);
      n[axis] = side ? 1.0f : -1.0f;
      const int u = (axis + 1) % 3, w = (axis + 2) % 3;
      vec3 c[4];
      for (int k = 0; k < 4; ++k) {
        c[k][axis] = side ? hi[axis] : lo[axis];
        c[k][u] = (k & 1) ? hi[u] : lo[u];
        c[k][w] = (k >> 1) ? hi[w] : lo[w];
      }
      const int order[2][6] = {{0, 2, 3, 0, 3, 1}, {0, 1, 3, 0, 3, 2}};
      for (int i : order[side]) v.push_back({c[i], n, albedo});
    }
}

void add_sphere(std::vector<Vertex>& v, vec3 centre, float radius, vec3 albedo) {
  constexpr int kSlices = 32, kStacks = 16;
  auto at = [&](int s, int t) {
    const float theta = std::numbers::pi_v<float> * float(t) / kStacks,
                phi = 2.0f * std::numbers::pi_v<float> * s / kSlices;
    return vec3(std::sin(theta) * std::cos(phi), std::cos(theta), -std::sin(theta) * std::sin(phi));
  };
  for (int t = 0; t < kStacks; ++t)
    for (int s = 0; s < kSlices; ++s) {
      const vec3 a = at(s, t), b = at(s, t + 1), c = at(s + 1, t + 1), d = at(s + 1, t);
      for (const vec3& n : {a, b, c, a, c, d}) v.push_back({centre + radius * n, n, albedo});
    }
}

// The default day, made once into a cache folder (renamed into place, so
// concurrent runs never see half a sky).
Result<fs::path> default_sky() {
  const fs::path cache = samples::cache_root();
  const fs::path dir = cache / "videosky_default_day_v2";
  const auto sound = [](const fs::path& f) { return fs::exists(f / "sky.isky") && read_sidecar(f / "sky.isky").ok(); };
  if (sound(dir)) return dir / "sky.isky";
  std::fprintf(stderr, "videosky_sample: generating the default day into %s\n", dir.string().c_str());
  auto made = samples::build_once(dir, sound, [](const fs::path& scratch) -> Result<void> {
    DayOptions day;
    day.frames = 24;
    day.width = 256;
    day.supersample = 2;
    std::vector<ImageF> frames;
    for (int i = 0; i < day.frames; ++i) frames.push_back(render_sky_frame(day, 60.0f * float(i) * day.interval_min));
    EncodeOptions options;
    options.size = 256;
    auto report = encode_sky(frames, scratch / "sky.isky", options, {}, Reporter::stderr_reporter());
    if (!report) return report.error();
    return {};
  });
  if (!made) return made.error();
  return dir / "sky.isky";
}

}  // namespace

int main(int argc, char** argv) {
  samples::App app("videosky_sample", "HDR video sky: SH range reduction, video codec, optic-flow playback.");
  app.set_input_help("video sky sidecar (.isky from ictinus-sky encode); default: a generated day", false);
  app.set_debug_views({"flow", "reduced"});
  app.set_default_camera_path(VIDEOSKY_ORBIT_PATH);
  float speed = 4.0f, exposure = 4.0f;
  double start_time = 2.0;
  bool no_flow = false;
  using cli::finite_range;
  app.cli()
      .add_option("--speed", speed, "input frames per second of playback")
      ->check(finite_range(-1e6, 1e6))
      ->default_val(speed);
  app.cli()
      .add_option("--time", start_time, "sky time (in frames) of the first frame")
      ->check(finite_range(-1e9, 1e9))
      ->default_val(start_time);
  app.cli()
      .add_option("--exposure", exposure, "scale before tone mapping")
      ->check(finite_range(1e-6, 1e6))
      ->default_val(exposure);
  app.cli().add_flag("--no-flow", no_flow, "plain lerp between frames, no optic-flow warp");
  if (auto exit = app.parse(argc, argv)) return *exit;

  fs::path input = app.options().input;
  if (input.empty()) {
    auto made = default_sky();
    if (!made) return app.fail(made.error());
    input = *made;
  }
  if (auto sidecar = read_sidecar(input); !sidecar) return app.fail(sidecar.error());

  const Sphere scene{vec3(0.0f), 86.0f};  // the whole ground: it reaches the far plane
  if (auto started = app.start(scene); !started) return app.fail(started.error());
  auto player = GlPlayer::open(input, {.use_flow = !no_flow});
  if (!player) return app.fail(player.error());
  GlPlayer& sky = **player;
  const int frame_count = sky.sidecar().frame_count;

  std::vector<Vertex> vertices;
  add_box(vertices, vec3(-60.0f, -0.05f, -60.0f), vec3(60.0f, 0.0f, 60.0f), vec3(0.45f, 0.42f, 0.38f));  // ground
  add_box(vertices, vec3(-1.8f, 0.0f, -0.6f), vec3(-0.8f, 1.6f, 0.4f), vec3(0.8f, 0.78f, 0.72f));
  add_box(vertices, vec3(0.9f, 0.0f, -1.2f), vec3(1.7f, 0.8f, -0.4f), vec3(0.7f, 0.35f, 0.25f));
  add_sphere(vertices, vec3(0.3f, 0.6f, 0.9f), 0.6f, vec3(0.85f));
  const gl::Buffer vbo = gl::Buffer::of<Vertex>(vertices);
  const auto vao = gl::VertexArray::create();
  glVertexArrayVertexBuffer(vao.id(), 0, vbo.id(), 0, sizeof(Vertex));
  const GLint attribs[3] = {VIDEOSKY_ATTRIB_POSITION, VIDEOSKY_ATTRIB_NORMAL, VIDEOSKY_ATTRIB_ALBEDO};
  for (int i = 0; i < 3; ++i) {
    glEnableVertexArrayAttrib(vao.id(), attribs[i]);
    glVertexArrayAttribFormat(vao.id(), attribs[i], 3, GL_FLOAT, GL_FALSE, GLuint(i * sizeof(vec3)));
    glVertexArrayAttribBinding(vao.id(), attribs[i], 0);
  }
  const gl::ShaderStage stages[] = {{GL_VERTEX_SHADER, "videosky/scene.vert"},
                                    {GL_FRAGMENT_SHADER, "videosky/scene.frag"}};
  auto program = gl::Program::load(stages);
  if (!program) return app.fail(program.error());
  GLuint irradiance_buffer = 0;
  glCreateBuffers(1, &irradiance_buffer);
  glNamedBufferStorage(irradiance_buffer, sizeof(shlight::ShCartesian), nullptr, GL_DYNAMIC_STORAGE_BIT);

  const std::string& view = app.options().debug_view;
  const SkyView sky_view = view == "flow" ? SkyView::kFlow : view == "reduced" ? SkyView::kReduced : SkyView::kHdr;
  double sky_time = start_time;
  bool flow = !no_flow;
  auto last = std::chrono::steady_clock::now();
  const int code = app.run(
      [&](const samples::Frame& frame, samples::FrameStats& stats) {
        // Headless runs advance by a fixed 1/30 s per frame and wait for the decoder,
        // so captures are reproducible; windowed runs follow the clock and never wait.
        const auto now = std::chrono::steady_clock::now();
        const double dt = frame.count > 0 ? 1.0 / 30.0 : std::chrono::duration<double>(now - last).count();
        last = now;
        if (frame.index > 0) sky_time = std::fmod(sky_time + speed * dt, double(std::max(frame_count - 1, 1)));
        sky.set_use_flow(flow);
        const bool ready =
            sky.update(sky_time, frame.count > 0 ? std::chrono::seconds(10) : std::chrono::milliseconds(0));

        samples::clear_frame();
        const Camera& camera = frame.camera;
        const shlight::ShCartesian irradiance = shlight::sh_cartesian(shlight::sh_irradiance_from_radiance(sky.sh()));
        glNamedBufferSubData(irradiance_buffer, 0, sizeof irradiance, &irradiance);
        glBindBufferBase(GL_UNIFORM_BUFFER, VIDEOSKY_BLOCK_IRRADIANCE, irradiance_buffer);
        glEnable(GL_DEPTH_TEST);
        glEnable(GL_CULL_FACE);
        program->use();
        program->set(VIDEOSKY_UNIFORM_SCENE_VIEW_PROJECTION, camera.view_projection());
        program->set(VIDEOSKY_UNIFORM_SUN_DIRECTION, sky.sun_direction());
        program->set(VIDEOSKY_UNIFORM_SUN_IRRADIANCE, sky.sun_irradiance());
        program->set(VIDEOSKY_UNIFORM_EXPOSURE, exposure);
        glBindVertexArray(vao.id());
        glDrawArrays(GL_TRIANGLES, 0, GLsizei(vertices.size()));
        glDisable(GL_CULL_FACE);
        sky.draw(glm::inverse(camera.view_projection()), camera.eye, exposure, sky_view);

        stats.triangles = vertices.size() / 3 + 1;
        stats.draw_calls = 2;
        const vec3 sun = sky.sun_direction();
        stats.fields["sky_time"] = sky.displayed_time();
        stats.fields["sky_ready"] = ready;
        stats.fields["frames_uploaded"] = sky.uploads();
        stats.fields["sun_direction"] = {sun.x, sun.y, sun.z};
        stats.fields["sh_dc"] = {sky.sh()[0].x, sky.sh()[0].y, sky.sh()[0].z};
      },
      [&] {
        float t = float(sky_time);
        if (ImGui::SliderFloat("time (frames)", &t, 0.0f, float(frame_count - 1))) sky_time = t;
        ImGui::SliderFloat("speed (frames/s)", &speed, 0.0f, 30.0f);
        ImGui::SliderFloat("exposure", &exposure, 0.1f, 30.0f, "%.2f", ImGuiSliderFlags_Logarithmic);
        ImGui::Checkbox("optic flow", &flow);
        ImGui::Text("%d frames of %dx%d, %s", frame_count, sky.sidecar().size, sky.sidecar().size,
                    to_string(sky.sidecar().codec));
      });
  glDeleteBuffers(1, &irradiance_buffer);
  return code;
}
