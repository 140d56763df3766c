// Occlusion-query culling in GL: see include/ictinus/occlusion/gl_culler.hpp.
#include <ictinus/occlusion/gl_culler.hpp>

#include <ictinus/occlusion/occlusion_interface.h>

#include <array>
#include <cmath>
#include <string>

namespace ictinus::occlusion {

namespace {

// The unit cube's corners, bit i of the index giving coordinate i.
constexpr std::array<float, 24> kCorners = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 0, 0, 1, 1, 0, 1, 0, 1, 1, 1, 1, 1};
// Twelve triangles (winding does not matter: probes draw both faces), then twelve edges.
constexpr std::array<std::uint32_t, 60> kCubeIndices = {0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6,
                                                        3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5, 0, 1, 2, 3,
                                                        4, 5, 6, 7, 0, 2, 1, 3, 4, 6, 5, 7, 0, 4, 1, 5, 2, 6, 3, 7};
constexpr GLsizei kTriangleIndexCount = 36;
constexpr GLsizei kEdgeIndexCount = 24;

// The only place results are read, and only once GL says they are there: a read of
// a result not yet available (GL_QUERY_RESULT) would be a CPU wait on the GPU, and
// FrameReport::query_waits would have to count it.
bool read_if_available(const gl::Query& query, bool& any_sample_passed) {
  GLuint available = GL_FALSE;
  glGetQueryObjectuiv(query.id(), GL_QUERY_RESULT_AVAILABLE, &available);
  if (available != GL_TRUE) return false;
  GLuint passed = 0;
  // NO_WAIT (GL 4.4): returns at once whatever the driver thinks.
  glGetQueryObjectuiv(query.id(), GL_QUERY_RESULT_NO_WAIT, &passed);
  any_sample_passed = passed != 0;
  return true;
}

}  // namespace

Result<GlCuller> GlCuller::create(std::span<const ClusterInput> clusters,
                                  std::span<const std::filesystem::path> shader_dirs) {
  GlCuller c;
  for (const ClusterInput& cluster : clusters)
    if (cluster.box.empty()) return make_error("cluster " + std::to_string(cluster.id), "empty box");
  const gl::ShaderStage stages[] = {{GL_VERTEX_SHADER, "occlusion/probe.vert"},
                                    {GL_FRAGMENT_SHADER, "occlusion/probe.frag"}};
  auto program = gl::Program::load(stages, {}, shader_dirs);
  if (!program) return program.error();
  c.program_ = std::move(*program);
  c.clusters_.assign(clusters.begin(), clusters.end());
  c.boxes_.reserve(clusters.size());
  c.queries_.reserve(clusters.size());
  for (const ClusterInput& cluster : clusters) {
    c.boxes_.push_back(cluster.box);
    c.queries_.push_back(gl::Query::create(GL_ANY_SAMPLES_PASSED));
  }
  c.visibility_.reset(clusters.size());
  c.cube_vertices_ = gl::Buffer::of<float>(kCorners);
  c.cube_indices_ = gl::Buffer::of<std::uint32_t>(kCubeIndices);
  c.cube_ = gl::VertexArray::create();
  const GLuint vao = c.cube_.id();
  glVertexArrayVertexBuffer(vao, 0, c.cube_vertices_.id(), 0, 3 * sizeof(float));
  glVertexArrayElementBuffer(vao, c.cube_indices_.id());
  glEnableVertexArrayAttrib(vao, OCCLUSION_ATTRIB_CORNER);
  glVertexArrayAttribFormat(vao, OCCLUSION_ATTRIB_CORNER, 3, GL_FLOAT, GL_FALSE, 0);
  glVertexArrayAttribBinding(vao, OCCLUSION_ATTRIB_CORNER, 0);
  return c;
}

void GlCuller::poll(FrameReport& report) {
  for (std::uint32_t i = 0; i < clusters_.size(); ++i) {
    if (!visibility_.query_pending(i)) continue;
    bool passed = true;
    if (read_if_available(queries_[i], passed)) {
      visibility_.resolve(i, passed);
      ++report.results_read;
    } else {
      ++report.results_late;
    }
  }
}

std::span<const DrawEntry> GlCuller::plan(const Camera& camera, FrameReport& report,
                                          std::span<const std::uint8_t> candidates) {
  VisibilityOptions options = options_;
  // An eye closer to a box than the near plane's corners may see the near plane cut
  // the probe's front faces away: an empty query would hide a cluster in front of us.
  const float half_height = camera.z_near * std::tan(0.5f * camera.fov_y);
  const float near_half_diagonal = half_height * std::sqrt(1.0f + camera.aspect * camera.aspect);
  const float moved = has_previous_eye_ ? glm::length(camera.eye - previous_eye_) : 0.0f;
  report.probe_margin = options.probe_margin + options.motion_margin * moved;
  // The results read this frame came from probes grown by last frame's margin: a
  // move beyond it, or a cut, may uncover what they hid.
  const bool sped_up = options.motion_margin > 0.0f && moved > previous_margin_;
  const bool cut = options.cut_distance > 0.0f && moved > options.cut_distance;
  if (options.occlusion && has_previous_eye_ && (sped_up || cut)) {
    visibility_.forget();
    report.results_dropped = true;
  }
  // A cut's frame also issues no queries (every cluster in the frustum drawn in full,
  // front to back, no probes): its probes, grown by the cut's movement, would hide
  // little, and a next frame moving as far is a cut too and drops them unread. So a
  // camera that moves fast (a slow renderer flying a path) pays nothing for them.
  if (cut) options.occlusion = false;
  previous_margin_ = report.probe_margin;
  options.inside_margin =
      std::max(options.inside_margin, 1.5f * std::hypot(near_half_diagonal, camera.z_near)) + report.probe_margin;
  const std::span<const DrawEntry> draws =
      visibility_.plan(boxes_, camera.eye, camera.frustum(), options, &report.plan, candidates);
  report.queries_issued = report.plan.queries;
  return draws;
}

void GlCuller::bind_cube(const mat4& view_projection) const {
  program_.set(OCCLUSION_UNIFORM_VIEW_PROJECTION, view_projection);
  program_.use();
  glBindVertexArray(cube_.id());
}

void GlCuller::draw_probes(const mat4& view_projection, std::span<const DrawEntry> probes,
                           const FrameReport& report) const {
  if (probes.empty()) return;
  bind_cube(view_projection);
  const GLboolean cull = glIsEnabled(GL_CULL_FACE);
  glDisable(GL_CULL_FACE);  // the inside of a box near the eye must count too
  glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
  glDepthMask(GL_FALSE);
  GLint depth_func = GL_LESS;
  glGetIntegerv(GL_DEPTH_FUNC, &depth_func);
  // A box face lying on the surface drawn (a wall is its own box) must pass: ties
  // count as visible, erring on the safe side. Box corners are computed otherwise
  // than the surface's vertices, so a tie may round either way: a polygon offset
  // pulls the probe slightly in front.
  glDepthFunc(GL_LEQUAL);
  const GLboolean offset = glIsEnabled(GL_POLYGON_OFFSET_FILL);
  GLfloat offset_factor = 0.0f, offset_units = 0.0f;
  glGetFloatv(GL_POLYGON_OFFSET_FACTOR, &offset_factor);
  glGetFloatv(GL_POLYGON_OFFSET_UNITS, &offset_units);
  glEnable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(0.0f, -8.0f);  // units only: a slope factor would pull grazing boxes through walls
  for (const DrawEntry& probe : probes) {
    const Aabb& box = boxes_[probe.cluster];
    program_.set(OCCLUSION_UNIFORM_BOX_MIN, box.min - report.probe_margin);
    program_.set(OCCLUSION_UNIFORM_BOX_MAX, box.max + report.probe_margin);
    glBeginQuery(GL_ANY_SAMPLES_PASSED, queries_[probe.cluster].id());
    glDrawElements(GL_TRIANGLES, kTriangleIndexCount, GL_UNSIGNED_INT, nullptr);
    glEndQuery(GL_ANY_SAMPLES_PASSED);
  }
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glDepthMask(GL_TRUE);
  glDepthFunc(static_cast<GLenum>(depth_func));
  glPolygonOffset(offset_factor, offset_units);
  if (!offset) glDisable(GL_POLYGON_OFFSET_FILL);
  if (cull) glEnable(GL_CULL_FACE);
}

void GlCuller::draw_debug_boxes(const mat4& view_projection, const vec4& color, const vec4& active_color) const {
  bind_cube(view_projection);
  std::vector<std::uint8_t> active(clusters_.size(), 0);  // debug view only: allowed to allocate
  for (const DrawEntry& d : visibility_.draws())
    if (d.kind == DrawKind::kProbe && visibility_.state(d.cluster) == ClusterState::kOccluded) active[d.cluster] = 1;
  const void* edges = reinterpret_cast<const void*>(kTriangleIndexCount * sizeof(std::uint32_t));
  // X-ray: the active probes are behind occluders by definition.
  const GLboolean depth_test = glIsEnabled(GL_DEPTH_TEST);
  glDisable(GL_DEPTH_TEST);
  for (std::size_t i = 0; i < clusters_.size(); ++i) {
    if (!active[i] && color.w == 0.0f) continue;
    program_.set(OCCLUSION_UNIFORM_COLOR, active[i] ? active_color : color);
    program_.set(OCCLUSION_UNIFORM_BOX_MIN, boxes_[i].min);
    program_.set(OCCLUSION_UNIFORM_BOX_MAX, boxes_[i].max);
    glDrawElements(GL_LINES, kEdgeIndexCount, GL_UNSIGNED_INT, edges);
  }
  if (depth_test) glEnable(GL_DEPTH_TEST);
}

}  // namespace ictinus::occlusion
