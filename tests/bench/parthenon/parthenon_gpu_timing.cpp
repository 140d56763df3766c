// parthenon_gpu_timing: the streamed scene renderer (pipeline::GlStreamer: LOD bands,
// residency, the CBH cut) against brute force (every cluster at LOD 0, one draw each)
// on one package, headless through EGL, along the generated Parthenon's flythrough.
// It links only the runtime tiers (pipeline_gl and what it needs), so that
// tests/bench/parthenon/gpu_bundle.sh can carry it, its libraries and a package to a
// GPU machine that has none of this project's build.
//
//   parthenon_gpu_timing PACKAGE [--size 1920x1080] [--frames 24] [--pixel-error 2]
//   parthenon_gpu_timing --probe   (the GL device EGL gives, and whether it is NVIDIA's)
//
// Both shade with pb_geometry's shade.frag, untextured. Per frame, A (brute force) and then B (streamed, its buffers
// resident first: not timed) draw the same camera into a colour and depth target; the GPU time of each draw comes from
// a GL_TIME_ELAPSED query. Printed: the A/B table (frame ms mean and p95, triangles, triangles per covered pixel, draw
// calls, video memory, PSNR of B's frames against A's); then C, B through a visibility buffer (ids, then
// pipeline/shade_resolve.frag: the same shading) against B.
#include <ictinus/core/camera.hpp>
#include <ictinus/core/image.hpp>
#include <ictinus/core/lod.hpp>
#include <ictinus/gl/context.hpp>
#include <ictinus/gl/gl.hpp>
#include <ictinus/gl/objects.hpp>
#include <ictinus/pb_geometry/gl_renderer.hpp>
#include <ictinus/pipeline/gl_streamer.hpp>
#include <ictinus/pipeline/package_io.hpp>
#include <ictinus/scene/parthenon.hpp>
#include <ictinus/streaming/package.hpp>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

using namespace ictinus;

namespace {

int fail(const std::string& what) {
  std::fprintf(stderr, "parthenon_gpu_timing: %s\n", what.c_str());
  return 1;
}

// The flythrough's camera at `t` in [0, 1] of its duration: keys interpolated linearly.
Camera flythrough_camera(float t, float aspect, const Sphere& scene) {
  const auto keys = scene::parthenon_flythrough();
  const float time = keys.front().time + t * (keys.back().time - keys.front().time);
  std::size_t i = 0;
  while (i + 2 < keys.size() && keys[i + 1].time < time) ++i;
  const auto& a = keys[i];
  const auto& b = keys[std::min(i + 1, keys.size() - 1)];
  const float u = b.time > a.time ? std::clamp((time - a.time) / (b.time - a.time), 0.0f, 1.0f) : 0.0f;
  Camera c;
  c.eye = glm::mix(a.eye, b.eye, u);
  c.target = glm::mix(a.target, b.target, u);
  c.fov_y = glm::radians(glm::mix(a.fov_y_deg, b.fov_y_deg, u));
  c.aspect = aspect;
  c.fit_depth_range(scene);
  return c;
}

// The colour target, and the visibility buffer's (ids), sharing one depth and stencil.
struct Target {
  gl::Texture color, depth, ids;
  gl::FramebufferHandle framebuffer, visibility;
  ivec2 size{0};
};

Result<Target> make_target(ivec2 size) {
  Target t;
  t.size = size;
  t.color = gl::Texture::create_2d(GL_RGBA8, size.x, size.y);
  t.depth = gl::Texture::create_2d(GL_DEPTH32F_STENCIL8, size.x, size.y);
  t.ids = gl::Texture::create_2d(GL_RG32UI, size.x, size.y);
  const gl::Attachment color[] = {{GL_COLOR_ATTACHMENT0, t.color.id()}, {GL_DEPTH_STENCIL_ATTACHMENT, t.depth.id()}};
  const gl::Attachment ids[] = {{GL_COLOR_ATTACHMENT0, t.ids.id()}, {GL_DEPTH_STENCIL_ATTACHMENT, t.depth.id()}};
  auto framebuffer = gl::framebuffer_of(color, "timing target");
  if (!framebuffer) return framebuffer.error();
  auto visibility = gl::framebuffer_of(ids, "visibility target");
  if (!visibility) return visibility.error();
  t.framebuffer = std::move(*framebuffer);
  t.visibility = std::move(*visibility);
  return t;
}

struct Frame {
  double gpu_ms = 0;   // GL_TIME_ELAPSED: a GPU's own time (llvmpipe's covers only the draws' setup)
  double wall_ms = 0;  // from glFinish to glFinish: what llvmpipe's rasterizer takes
  std::uint64_t triangles = 0, draw_calls = 0, covered = 0;
  Image8 rgb;
};

// Runs `draw` into the target with a GL_TIME_ELAPSED query around it; reads the frame back.
template <class Draw>
Frame timed(const Target& target, GLuint query, Draw&& draw) {
  glBindFramebuffer(GL_FRAMEBUFFER, target.framebuffer.id());
  glViewport(0, 0, target.size.x, target.size.y);
  glClearColor(0.55f, 0.65f, 0.8f, 1.0f);
  glClearDepth(1.0);
  glDepthMask(GL_TRUE);
  glStencilMask(0xff);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);
  const GLuint no_id[4] = {0, 0, 0, 0};
  glClearNamedFramebufferuiv(target.visibility.id(), GL_COLOR, 0, no_id);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  Frame f;
  glFinish();
  const auto start = std::chrono::steady_clock::now();
  glBeginQuery(GL_TIME_ELAPSED, query);
  draw(f);
  glEndQuery(GL_TIME_ELAPSED);
  glFinish();
  f.wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  GLuint64 ns = 0;
  glGetQueryObjectui64v(query, GL_QUERY_RESULT, &ns);
  f.gpu_ms = double(ns) * 1e-6;
  const std::size_t pixels = std::size_t(target.size.x) * target.size.y;
  f.rgb = Image8(target.size.x, target.size.y, 3);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glGetTextureImage(target.color.id(), 0, GL_RGB, GL_UNSIGNED_BYTE, GLsizei(f.rgb.pixels.size()), f.rgb.pixels.data());
  std::vector<float> depth(pixels);
  glGetTextureImage(target.depth.id(), 0, GL_DEPTH_COMPONENT, GL_FLOAT, GLsizei(depth.size() * sizeof(float)),
                    depth.data());
  f.covered = std::size_t(std::count_if(depth.begin(), depth.end(), [](float d) { return d < 1.0f; }));
  return f;
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / double(v.size());
}
double p95(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, std::size_t(std::ceil(0.95 * double(v.size()))) - 1)];
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"The streamed scene renderer against brute force on one package, headless (EGL)."};
  std::string package_path, size_text = "1920x1080";
  int frames = 24;
  float pixel_error = 2.0f;
  bool probe = false;
  cli.add_option("package", package_path, "a package (.ipb), e.g. parthenon_demo's scene.ipb");
  cli.add_option("--size", size_text, "render size WxH")->capture_default_str();
  cli.add_option("--frames", frames, "frames along the flythrough")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cli.add_option("--pixel-error", pixel_error, "the LOD bands end where LOD 0's edges span this many pixels")
      ->check(CLI::Range(0.25, 64.0))
      ->capture_default_str();
  cli.add_flag("--probe", probe, "print the GL device EGL gives and exit: 0 for NVIDIA's, 3 for another");
  CLI11_PARSE(cli, argc, argv);

  ivec2 size(0);
  if (std::sscanf(size_text.c_str(), "%dx%d", &size.x, &size.y) != 2 || size.x < 16 || size.y < 16 || size.x > 8192 ||
      size.y > 8192)
    return fail("--size " + size_text + ": expected WxH, 16..8192 each");
  auto context = gl::Context::create({.headless = true, .debug = false});
  if (!context) return fail("no OpenGL 4.5 context: " + context.error().message);
  const std::string vendor = reinterpret_cast<const char*>(glGetString(GL_VENDOR));
  const std::string renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  std::printf("renderer: %s / %s / %s (%s)\n", vendor.c_str(), renderer.c_str(),
              reinterpret_cast<const char*>(glGetString(GL_VERSION)), (*context)->platform().c_str());
  if (probe) return vendor.find("NVIDIA") != std::string::npos ? 0 : 3;
  if (package_path.empty()) return fail("no package given (try --help)");

  auto package = streaming::Package::open(package_path);
  if (!package) return fail(package.error().message);
  const streaming::PackageInfo& info = package->info();
  const Sphere scene = Sphere::around(info.bounds);
  const float aspect = float(size.x) / float(size.y);

  // A: every cluster at LOD 0, one draw each. Both sides shade with pb_geometry's
  // shade.frag (untextured: the two sides' textured shaders light differently), so the
  // ratio measures LOD, residency and the CBH cut, not a shader difference.
  std::optional<pb_geometry::GlRenderer> brute;
  {
    auto mesh = pipeline::read_mesh(*package);
    if (!mesh) return fail(mesh.error().message);
    auto r = pb_geometry::GlRenderer::create(*mesh, pb_geometry::ParentSource::kCoarseBuffer);
    if (!r) return fail(r.error().message);
    brute.emplace(std::move(*r));
  }
  const std::uint64_t brute_bytes = brute->vertex_bytes() + brute->index_bytes();

  // B: streamed, with budgets a GPU holds (video 4 GB, system 8 GB).
  pipeline::StreamerOptions options;
  options.residency.video_budget = 4ull << 30;
  options.residency.system_budget = 8ull << 30;
  options.residency.upload_budget = 256ull << 20;
  auto streamer = pipeline::GlStreamer::create(*package, options);
  if (!streamer) return fail(streamer.error().message);
  // C: B through a visibility buffer, the same shading from the ids.
  pipeline::StreamerOptions visibility_options = options;
  visibility_options.visibility_tag = 1;
  visibility_options.resolve_shader = "pipeline/shade_resolve.frag";
  auto resolved = pipeline::GlStreamer::create(*package, visibility_options);
  if (!resolved) return fail(resolved.error().message);
  const float edge = pipeline::lod0_edge_length(info, (*streamer)->coarse_buffer());
  const vec3 offsets[] = {vec3(0.0f)};
  const vec3 to_light = glm::normalize(vec3(0.4f, 0.8f, 0.3f));

  auto made = make_target(size);
  if (!made) return fail(made.error().message);
  const Target& target = *made;
  GLuint query = 0;
  glGenQueries(1, &query);
  std::vector<double> a_ms, b_ms, c_ms, a_wall, b_wall, c_wall, psnrs, c_psnrs;
  double a_tris = 0, b_tris = 0, a_draws = 0, b_draws = 0, a_per_px = 0, b_per_px = 0;
  std::uint64_t b_bytes = 0;
  for (int i = 0; i < frames; ++i) {
    const Camera camera = flythrough_camera(frames > 1 ? float(i) / float(frames - 1) : 0.0f, aspect, scene);
    LodBands bands{.s = 0.5f, .lod_count = info.lod_count};
    bands.k = std::max(LodBands::min_k(info.max_cluster_radius, bands.s),
                       LodBands::screen_k(edge, camera.fov_y, size.y, pixel_error));
    const Frame a = timed(target, query, [&](Frame& f) {
      const pb_geometry::DrawStats d =
          brute->draw(camera, {.bands = bands, .force_lod = 0, .frustum_culling = false, .to_light = to_light});
      f.triangles = d.triangles;
      f.draw_calls = d.draw_calls;
    });
    (*streamer)->update(camera, bands, offsets);
    if (!(*streamer)->prefill(camera, bands, offsets, 60.0))
      std::fprintf(stderr, "parthenon_gpu_timing: frame %d: not every wanted buffer loaded in 60 s\n", i);
    const Frame b = timed(target, query, [&](Frame& f) {
      const pipeline::StreamerFrameStats s = (*streamer)->draw(camera, bands, offsets, to_light, false);
      f.triangles = s.triangles;
      f.draw_calls = s.draw_calls;
    });
    (*resolved)->update(camera, bands, offsets);
    if (!(*resolved)->prefill(camera, bands, offsets, 60.0))
      std::fprintf(stderr, "parthenon_gpu_timing: frame %d (C): not every wanted buffer loaded in 60 s\n", i);
    const Frame c = timed(target, query, [&](Frame& f) {
      glBindFramebuffer(GL_FRAMEBUFFER, target.visibility.id());
      const pipeline::StreamerFrameStats s = (*resolved)->draw(camera, bands, offsets, to_light, false);
      glBindFramebuffer(GL_FRAMEBUFFER, target.framebuffer.id());
      (*resolved)->resolve(target.ids.id(), target.size, camera);
      f.triangles = s.triangles;
      f.draw_calls = s.draw_calls;
    });
    c_ms.push_back(c.gpu_ms);
    c_wall.push_back(c.wall_ms);
    const double c_db = psnr_rgb(b.rgb, c.rgb);
    c_psnrs.push_back(std::isinf(c_db) ? 99.0 : c_db);
    a_ms.push_back(a.gpu_ms);
    b_ms.push_back(b.gpu_ms);
    a_wall.push_back(a.wall_ms);
    b_wall.push_back(b.wall_ms);
    const double db = psnr_rgb(a.rgb, b.rgb);
    psnrs.push_back(std::isinf(db) ? 99.0 : db);
    a_tris += double(a.triangles) / frames;
    b_tris += double(b.triangles) / frames;
    a_draws += double(a.draw_calls) / frames;
    b_draws += double(b.draw_calls) / frames;
    a_per_px += double(a.triangles) / double(std::max<std::uint64_t>(a.covered, 1)) / frames;
    b_per_px += double(b.triangles) / double(std::max<std::uint64_t>(b.covered, 1)) / frames;
    b_bytes = std::max(b_bytes, (*streamer)->page_bytes());
  }
  glDeleteQueries(1, &query);

  std::printf("%s: %zu clusters, %dx%d, %d frames along the flythrough (A: brute force, B: streamed)\n",
              package_path.c_str(), info.clusters.size(), size.x, size.y, frames);
  std::printf("%-26s %14s %14s %8s\n", "", "A", "B", "B/A");
  auto row = [](const char* name, double a, double b) {
    std::printf("%-26s %14.3f %14.3f %8.3f\n", name, a, b, a > 0 ? b / a : 0.0);
  };
  row("gpu_ms mean", mean(a_ms), mean(b_ms));
  row("gpu_ms p95", p95(a_ms), p95(b_ms));
  row("wall_ms mean (glFinish)", mean(a_wall), mean(b_wall));
  row("triangles (mean)", a_tris, b_tris);
  row("triangles/covered px", a_per_px, b_per_px);
  row("draw calls (mean)", a_draws, b_draws);
  row("video MB (B: max)", double(brute_bytes) / 1e6, double(b_bytes) / 1e6);
  const bool software = renderer.find("llvmpipe") != std::string::npos;
  const double a_time = software ? mean(a_wall) : mean(a_ms), b_time = software ? mean(b_wall) : mean(b_ms);
  std::printf("A/B frame time (%s): %.2fx; PSNR of B against A: mean %.2f dB, min %.2f dB (infinite counted as 99)\n",
              software ? "wall, llvmpipe" : "GPU", b_time > 0 ? a_time / b_time : 0.0, mean(psnrs),
              *std::min_element(psnrs.begin(), psnrs.end()));
  std::printf("\nC: B through a visibility buffer (ids, then one resolve pass per texture page)\n");
  std::printf("%-26s %14s %14s %8s\n", "", "B", "C", "C/B");
  row("gpu_ms mean", mean(b_ms), mean(c_ms));
  row("gpu_ms p95", p95(b_ms), p95(c_ms));
  row("wall_ms mean (glFinish)", mean(b_wall), mean(c_wall));
  const double c_time = software ? mean(c_wall) : mean(c_ms);
  std::printf("A/C frame time (%s): %.2fx; PSNR of C against B: mean %.2f dB, min %.2f dB\n",
              software ? "wall, llvmpipe" : "GPU", c_time > 0 ? a_time / c_time : 0.0, mean(c_psnrs),
              *std::min_element(c_psnrs.begin(), c_psnrs.end()));
  return 0;
}
