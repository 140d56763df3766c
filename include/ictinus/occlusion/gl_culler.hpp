// ictinus/occlusion/gl_culler.hpp: occlusion-query culling of caller-drawn
// clusters in OpenGL 4.5: one GL_ANY_SAMPLES_PASSED query per cluster, probe
// boxes from one unit-cube vertex array and a tiny shader (shaders/occlusion/probe.*),
// results polled with GL_QUERY_RESULT_AVAILABLE only, so the CPU never waits on
// the GPU (docs/architecture.md, "nothing blocks"). The per-cluster logic is the GL-free
// VisibilitySet of visibility.hpp; this class maps its draw list to GL.
//
//   auto culler = occlusion::GlCuller::create(clusters);   // {id, world box} each
//   each frame, with the depth buffer cleared:
//     FrameReport r = culler->render(camera, [&](std::uint32_t id) { draw_cluster(id); });
#pragma once

#include <ictinus/core/bounds.hpp>
#include <ictinus/core/camera.hpp>
#include <ictinus/core/result.hpp>
#include <ictinus/gl/objects.hpp>
#include <ictinus/gl/program.hpp>
#include <ictinus/occlusion/visibility.hpp>

#include <cstdint>
#include <filesystem>
#include <span>
#include <type_traits>
#include <vector>

namespace ictinus::occlusion {

// One cluster as the caller knows it: its id (passed back to the draw callback)
// and its world-space bounding box (what the probe draws, so it must hold every
// triangle of the cluster).
struct ClusterInput {
  std::uint32_t id = 0;
  Aabb box;
};

// What one render() did.
struct FrameReport {
  std::uint32_t clusters_drawn = 0;  // full draws (the callback's calls)
  std::uint32_t probes_drawn = 0;
  std::uint32_t queries_issued = 0;
  std::uint32_t results_read = 0;  // pending queries whose result had arrived
  std::uint32_t results_late = 0;  // pending queries still in flight: state kept
  // Reads of a result not yet available (CPU waits on the GPU). 0: the culler reads a
  // result only after GL_QUERY_RESULT_AVAILABLE said yes, with GL_QUERY_RESULT_NO_WAIT.
  std::uint32_t query_waits = 0;
  float probe_margin = 0.0f;     // how much the probe boxes grew this frame (world units)
  bool results_dropped = false;  // a cut, or a move beyond the last probes' growth: every cluster drawn
  PlanCounts plan;
};

class GlCuller {
 public:
  // Creates one query per cluster, the unit-cube probe geometry and the probe
  // program (from `shader_dirs`, default gl::default_shader_dirs()). Needs a
  // current context. Errors: an empty box ("cluster <id>: empty box"), a shader
  // that does not compile.
  static Result<GlCuller> create(std::span<const ClusterInput> clusters,
                                 std::span<const std::filesystem::path> shader_dirs = {});

  void set_options(const VisibilityOptions& options) { options_ = options; }
  const VisibilityOptions& options() const { return options_; }
  const VisibilitySet& visibility() const { return visibility_; }
  std::span<const ClusterInput> clusters() const { return clusters_; }

  // One frame into the bound framebuffer, whose depth the caller has cleared:
  // reads every result that has arrived, plans, calls draw(id) for each visible
  // cluster front to back (each inside a query unless one is pending), then draws
  // the probes, colour and depth writes off. `draw` may change the program and
  // vertex-array bindings; it must leave colour and depth writes on and not start
  // a query. No allocation (the callback is taken by reference).
  // `candidates`: as VisibilitySet::plan (empty: every cluster).
  // A caller that batches its draws passes draw(id, queried) and flush(): a draw
  // with queried false may be deferred until flush(), which render() calls once
  // after the full draws and before the probes (they test against their depth).
  template <typename Draw, typename Flush = void (*)()>
  FrameReport render(
      const Camera& camera, Draw&& draw, std::span<const std::uint8_t> candidates = {}, Flush&& flush = [] {}) {
    FrameReport report;
    poll(report);
    const std::span<const DrawEntry> draws = plan(camera, report, candidates);
    std::size_t i = 0;
    for (; i < draws.size() && draws[i].kind == DrawKind::kFull; ++i) {
      if (draws[i].query) glBeginQuery(GL_ANY_SAMPLES_PASSED, queries_[draws[i].cluster].id());
      if constexpr (std::is_invocable_v<Draw&, std::uint32_t, bool>)
        draw(clusters_[draws[i].cluster].id, draws[i].query);
      else
        draw(clusters_[draws[i].cluster].id);
      if (draws[i].query) glEndQuery(GL_ANY_SAMPLES_PASSED);
      ++report.clusters_drawn;
    }
    flush();
    draw_probes(camera.view_projection(), draws.subspan(i), report);
    report.probes_drawn = static_cast<std::uint32_t>(draws.size() - i);
    previous_eye_ = camera.eye;
    has_previous_eye_ = true;
    return report;
  }

  // The debug view: every cluster's box as wireframe in `color`, the boxes of the
  // clusters that the last render() only probed in `active_color`, drawn over the
  // scene without depth test (the active ones are hidden by definition). A `color`
  // with alpha 0 draws the active probes only.
  void draw_debug_boxes(const mat4& view_projection, const vec4& color, const vec4& active_color) const;

 private:
  void poll(FrameReport& report);
  std::span<const DrawEntry> plan(const Camera& camera, FrameReport& report, std::span<const std::uint8_t> candidates);
  void draw_probes(const mat4& view_projection, std::span<const DrawEntry> probes, const FrameReport& report) const;
  void bind_cube(const mat4& view_projection) const;

  std::vector<ClusterInput> clusters_;
  std::vector<Aabb> boxes_;
  std::vector<gl::Query> queries_;
  VisibilitySet visibility_;
  VisibilityOptions options_;
  vec3 previous_eye_{0.0f};
  bool has_previous_eye_ = false;
  float previous_margin_ = 0.0f;  // the probes' growth last frame
  gl::Program program_;
  gl::Buffer cube_vertices_;
  gl::Buffer cube_indices_;  // 36 triangle indices, then 24 edge indices
  gl::VertexArray cube_;
};

}  // namespace ictinus::occlusion
