// occlusion_sample: occlusion-query culling with probe boxes (the talk's slide
// "Occlusion Query Geometry Culling") in a scene built for occlusion: a corridor
// between two walls lined with a colonnade, heavy objects behind the walls and
// behind the end wall, and the camera walking through it (walk.json). One
// cluster per object; each wall is split into segments, each its own cluster.
// Given a mesh, copies of it replace the objects behind the walls.
//
//   occlusion_sample [MESH] [--no-occlusion] [--debug-view probes] [common options]
#include <app.hpp>
#include <cli.hpp>
#include <shapes.hpp>

#include <ictinus/core/mesh.hpp>
#include <ictinus/core/mesh_io.hpp>
#include <ictinus/gl/gl.hpp>
#include <ictinus/gl/objects.hpp>
#include <ictinus/gl/program.hpp>
#include <ictinus/occlusion/gl_culler.hpp>

#include <ictinus/occlusion/occlusion_interface.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

using namespace ictinus;

namespace {

using Vertex = samples::ShapeVertex;
using samples::place;
using samples::Shape;
using Object = samples::PlacedShape;

// The corridor: x in [-kCorridor, kCorridor], z from 0 to -kLength.
constexpr float kCorridor = 4.0f, kLength = 60.0f, kWallHeight = 5.0f, kWallThickness = 0.4f;

// Places a box-shaped object spanning [lo, hi].
Object slab(const Shape* cube, const vec3& lo, const vec3& hi, const vec3& albedo) {
  return {cube, place(lo, hi - lo), albedo};
}

// The scene. `filler` is what stands behind the walls: a sphere, or the user's
// mesh (placed on the floor, fitted into a 2.8 m cube).
std::vector<Object> build_scene(const Shape* cube, const Shape* column, const Shape* filler, bool filler_is_sphere) {
  std::vector<Object> objects;
  const vec3 stone(0.62f, 0.55f, 0.45f), marble(0.85f, 0.84f, 0.80f);
  objects.push_back(slab(cube, {-40, -0.2f, -80}, {40, 0, 20}, vec3(0.35f, 0.36f, 0.33f)));  // the floor
  // Side walls in 5 m segments, each a cluster. Every other segment's inner face is
  // set back 2 cm: the end faces of two abutting segments would otherwise be
  // coplanar, and which one wins that depth tie depends on the draw order, which
  // culling changes (the image must not). The walls are closed: a doorway lets a
  // column's silhouette open a one-pixel crack onto what is behind, which no probe
  // can see a frame ahead (see README.md).
  for (int side = -1; side <= 1; side += 2) {
    int segment = 0;
    for (float z = 0.0f; z < kLength; z += 5.0f, ++segment) {
      const float inner = kCorridor + 0.02f * float(segment % 2), outer = kCorridor + kWallThickness;
      const float x0 = side < 0 ? -outer : inner, x1 = side < 0 ? -inner : outer;
      const float end =
          z + 5.0f >= kLength ? kLength + kWallThickness : z + 5.0f;  // the last reaches the end wall's back
      objects.push_back(slab(cube, {x0, 0, -end}, {x1, kWallHeight, -z}, stone));
    }
  }
  // The end wall, between the side walls (no face coplanar with theirs).
  objects.push_back(slab(cube, {-kCorridor, 0, -kLength - kWallThickness}, {kCorridor, kWallHeight, -kLength}, stone));
  for (int side = -1; side <= 1; side += 2)  // the colonnade
    for (float z = 2.5f; z < kLength; z += 3.0f)
      objects.push_back({column, place({side * 3.0f, 0, -z}, {0.3f, kWallHeight, 0.3f}), marble});

  // Fillers: a fitted copy of `filler` at each slot behind the walls and the end wall.
  const vec3 extent = filler->box.extent();
  const float fit = 2.8f / std::max({extent.x, extent.y, extent.z, 1e-6f});
  auto add_filler = [&](float x, float z, int k) {
    const vec3 base = filler_is_sphere ? vec3(x, 1.4f, z) : vec3(x, 0, z);
    const vec3 offset =
        filler_is_sphere ? base : base - fit * vec3(filler->box.center().x, filler->box.min.y, filler->box.center().z);
    const vec3 albedo(0.4f + 0.5f * float(k % 3) / 2.0f, 0.35f + 0.4f * float(k % 5) / 4.0f,
                      0.8f - 0.5f * float(k % 4) / 3.0f);
    objects.push_back({filler, place(offset, vec3(filler_is_sphere ? 1.4f : fit)), albedo});
  };
  int k = 0;
  for (int side = -1; side <= 1; side += 2)
    for (float x : {7.0f, 11.0f, 15.0f})
      for (float z = 3.0f; z < kLength; z += 5.0f) add_filler(side * x, -z, k++);
  for (float x : {-3.0f, 0.0f, 3.0f})
    for (float z : {64.0f, 68.0f}) add_filler(x, -z, k++);
  return objects;
}

}  // namespace

int main(int argc, char** argv) {
  samples::App app("occlusion_sample", "Occlusion-query culling with probe boxes: a walk through a walled colonnade.");
  app.set_debug_views({"probes"});
  app.set_input_help("mesh placed behind the walls (.ply .obj .off .gltf .glb); default: procedural spheres",
                     /*required=*/false);
  app.set_default_camera_path(OCCLUSION_WALK_PATH);
  bool no_occlusion = false;
  app.cli().add_flag("--no-occlusion", no_occlusion, "draw every cluster in the frustum (the reference image)");
  bool talk_queries = false;
  app.cli().add_flag("--talk-queries", talk_queries, "query visible clusters with their own draw (the talk's scheme)");
  // Defaults measured on walk.json (docs in README.md): the fewest wrong pixels for
  // the least lost culling. 0.25 m is a walking step per frame at 30 fps: it covers
  // the first frame of a movement, which no past movement predicts.
  float motion_margin = 4.0f, probe_margin = 0.25f;
  app.cli()
      .add_option("--motion-margin", motion_margin, "probe boxes grow by this times the eye's movement per frame")
      ->check(cli::finite_range(0.0, 1e3))
      ->capture_default_str();
  app.cli()
      .add_option("--probe-margin", probe_margin, "probe boxes grow by this much (world units) on every side")
      ->check(cli::finite_range(0.0, 1e6))
      ->capture_default_str();
  if (auto exit = app.parse(argc, argv)) return *exit;

  samples::ShapeBuilder builder;
  Shape cube = builder.add_cube(), column = builder.add_cylinder(24), filler;
  const bool procedural = app.options().input.empty();
  if (procedural) {
    filler = builder.add_sphere(64, 32);
  } else {
    auto loaded = load_mesh(app.options().input, app.mesh_load_options(), Reporter::stderr_reporter());
    if (!loaded) return app.fail(loaded.error());
    filler = builder.add_mesh(*loaded);
  }
  const std::vector<Object> objects = build_scene(&cube, &column, &filler, procedural);
  std::vector<occlusion::ClusterInput> clusters;
  Aabb scene;
  for (std::uint32_t k = 0; k < objects.size(); ++k) {
    clusters.push_back({k, objects[k].world_box()});
    scene.expand(clusters.back().box);
  }
  if (auto started = app.start(Sphere::around(scene)); !started) return app.fail(started.error());

  const gl::Buffer vertex_buffer = gl::Buffer::of<Vertex>(builder.vertices());
  const gl::Buffer index_buffer = gl::Buffer::of<std::uint32_t>(builder.indices());
  const gl::VertexArray vao = gl::VertexArray::create();
  glVertexArrayVertexBuffer(vao.id(), 0, vertex_buffer.id(), 0, sizeof(Vertex));
  glVertexArrayElementBuffer(vao.id(), index_buffer.id());
  for (auto [location, offset] : {std::pair{OCCLUSION_ATTRIB_POSITION, offsetof(Vertex, position)},
                                  std::pair{OCCLUSION_ATTRIB_NORMAL, offsetof(Vertex, normal)}}) {
    glEnableVertexArrayAttrib(vao.id(), location);
    glVertexArrayAttribFormat(vao.id(), location, 3, GL_FLOAT, GL_FALSE, GLuint(offset));
    glVertexArrayAttribBinding(vao.id(), location, 0);
  }
  const gl::ShaderStage stages[] = {{GL_VERTEX_SHADER, "occlusion/scene.vert"},
                                    {GL_FRAGMENT_SHADER, "occlusion/scene.frag"}};
  auto program = gl::Program::load(stages);
  if (!program) return app.fail(program.error());
  auto culler = occlusion::GlCuller::create(clusters);
  if (!culler) return app.fail(culler.error());
  // Probes of visible clusters too: see VisibilityOptions::probe_visible (--talk-queries: off).
  culler->set_options({.occlusion = !no_occlusion,
                       .probe_margin = probe_margin,
                       .motion_margin = motion_margin,
                       .probe_visible = !talk_queries});
  const bool probes_view = app.options().debug_view == "probes";

  return app.run([&](const samples::Frame& frame, samples::FrameStats& stats) {
    samples::clear_frame();
    glEnable(GL_DEPTH_TEST);
    glEnable(GL_CULL_FACE);
    const Camera& camera = frame.camera;
    program->set(OCCLUSION_UNIFORM_SCENE_VIEW_PROJECTION, camera.view_projection());
    program->set(OCCLUSION_UNIFORM_LIGHT_DIRECTION, samples::shoulder_light(camera));
    std::uint64_t triangles = 0;
    // The callback rebinds the scene program: probes of the previous frame left theirs bound.
    const occlusion::FrameReport report = culler->render(camera, [&](std::uint32_t id) {
      const Object& o = objects[id];
      program->set(OCCLUSION_UNIFORM_MODEL, o.model);
      program->set(OCCLUSION_UNIFORM_ALBEDO, o.albedo);
      program->use();
      glBindVertexArray(vao.id());
      glDrawElementsBaseVertex(GL_TRIANGLES, o.shape->count, GL_UNSIGNED_INT,
                               reinterpret_cast<const void*>(std::uintptr_t(o.shape->first) * sizeof(std::uint32_t)),
                               o.shape->base_vertex);
      triangles += std::uint64_t(o.shape->count / 3);
    });
    if (probes_view)
      culler->draw_debug_boxes(camera.view_projection(), {0.3f, 0.5f, 0.9f, 1.0f}, {1.0f, 0.85f, 0.1f, 1.0f});
    stats.triangles = triangles + 12u * report.probes_drawn;  // a probe box is 12 triangles
    stats.draw_calls = report.clusters_drawn + report.probes_drawn;
    const vec3 eye = camera.eye;
    stats.fields = {{"clusters_drawn", report.clusters_drawn},
                    {"probes_drawn", report.probes_drawn},
                    {"query_waits", report.query_waits},
                    {"results_late", report.results_late},
                    {"probe_margin", report.probe_margin},
                    {"clusters_in_frustum", objects.size() - report.plan.outside},
                    {"inside_colonnade", std::abs(eye.x) < kCorridor && eye.z < -1.0f && eye.z > -kLength}};
  });
}
