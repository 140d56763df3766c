// occlusion_sample: occlusion-query culling with probe boxes (the talk's slide
// "Occlusion Query Geometry Culling") in a scene built for occlusion: a corridor
// between two walls lined with a colonnade, heavy objects behind the walls and
// behind the end wall, and the camera walking through it (walk.json). One
// cluster per object; each wall is split into segments, each its own cluster.
// Given a mesh, copies of it replace the objects behind the walls.
//
//   occlusion_sample [MESH] [--no-occlusion] [--debug-view probes] [common options]
#include <app.hpp>

#include <ictinus/core/mesh_io.hpp>
#include <ictinus/core/mesh.hpp>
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

struct Vertex {
  vec3 position;
  vec3 normal;
};

// A shape's index range in the shared buffers and its local box.
struct Shape {
  GLsizei first = 0;
  GLsizei count = 0;
  GLint base_vertex = 0;
  Aabb box;
};

// One object: a shape placed by `model` (translation and positive scale).
struct Object {
  const Shape* shape = nullptr;
  mat4 model{1.0f};
  vec3 albedo{0.8f};
};

class ShapeBuilder {
 public:
  Shape add(const std::vector<Vertex>& vertices, const std::vector<std::uint32_t>& indices) {
    Shape s{GLsizei(indices_.size()), GLsizei(indices.size()), GLint(vertices_.size()), {}};
    for (const Vertex& v : vertices) s.box.expand(v.position);
    vertices_.insert(vertices_.end(), vertices.begin(), vertices.end());
    indices_.insert(indices_.end(), indices.begin(), indices.end());
    return s;
  }
  std::vector<Vertex> vertices_;
  std::vector<std::uint32_t> indices_;
};

// The unit cube [0,1]^3, flat-shaded.
Shape add_cube(ShapeBuilder& b) {
  std::vector<Vertex> v;
  std::vector<std::uint32_t> i;
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      vec3 n(0.0f);
      n[axis] = side ? 1.0f : -1.0f;
      const int u = (axis + 1) % 3, w = (axis + 2) % 3;
      const auto base = std::uint32_t(v.size());
      for (int c = 0; c < 4; ++c) {
        vec3 p(0.0f);
        p[axis] = float(side);
        p[u] = float(c & 1);
        p[w] = float(c >> 1);
        v.push_back({p, n});
      }
      // Counter-clockwise seen from outside.
      if (side)
        i.insert(i.end(), {base, base + 1, base + 3, base, base + 3, base + 2});
      else
        i.insert(i.end(), {base, base + 3, base + 1, base, base + 2, base + 3});
    }
  return b.add(v, i);
}

// A cylinder of radius 1 from y = 0 to 1 around the y axis, with caps.
Shape add_cylinder(ShapeBuilder& b, int segments) {
  std::vector<Vertex> v;
  std::vector<std::uint32_t> i;
  for (int s = 0; s <= segments; ++s) {
    const float a = 2.0f * std::numbers::pi_v<float> * float(s) / float(segments);
    const vec3 n(std::cos(a), 0.0f, -std::sin(a));
    v.push_back({n, n});
    v.push_back({n + vec3(0, 1, 0), n});
  }
  for (std::uint32_t s = 0; s < std::uint32_t(segments); ++s)
    i.insert(i.end(), {2 * s, 2 * s + 2, 2 * s + 1, 2 * s + 1, 2 * s + 2, 2 * s + 3});
  for (int cap = 0; cap < 2; ++cap) {
    const vec3 n(0.0f, cap ? 1.0f : -1.0f, 0.0f);
    const auto centre = std::uint32_t(v.size());
    v.push_back({vec3(0.0f, float(cap), 0.0f), n});
    for (int s = 0; s <= segments; ++s) {
      const float a = 2.0f * std::numbers::pi_v<float> * float(s) / float(segments);
      v.push_back({vec3(std::cos(a), float(cap), -std::sin(a)), n});
    }
    for (std::uint32_t s = 0; s < std::uint32_t(segments); ++s)
      if (cap)
        i.insert(i.end(), {centre, centre + 1 + s, centre + 2 + s});
      else
        i.insert(i.end(), {centre, centre + 2 + s, centre + 1 + s});
  }
  return b.add(v, i);
}

// A UV sphere of radius 1 at the origin.
Shape add_sphere(ShapeBuilder& b, int slices, int stacks) {
  std::vector<Vertex> v;
  std::vector<std::uint32_t> i;
  for (int t = 0; t <= stacks; ++t)
    for (int s = 0; s <= slices; ++s) {
      const float theta = std::numbers::pi_v<float> * float(t) / float(stacks);
      const float phi = 2.0f * std::numbers::pi_v<float> * float(s) / float(slices);
      const vec3 n(std::sin(theta) * std::cos(phi), std::cos(theta), -std::sin(theta) * std::sin(phi));
      v.push_back({n, n});
    }
  const auto row = std::uint32_t(slices + 1);
  for (std::uint32_t t = 0; t < std::uint32_t(stacks); ++t)
    for (std::uint32_t s = 0; s < std::uint32_t(slices); ++s) {
      const std::uint32_t a = t * row + s, c = a + row;
      i.insert(i.end(), {a, c, a + 1, a + 1, c, c + 1});
    }
  return b.add(v, i);
}

Shape add_mesh(ShapeBuilder& b, const Mesh& mesh) {
  std::vector<Vertex> v(mesh.vertex_count());
  for (std::size_t k = 0; k < v.size(); ++k)
    v[k] = {mesh.positions[k], mesh.normals.empty() ? vec3(0, 1, 0) : mesh.normals[k]};
  return b.add(v, mesh.indices);
}

mat4 place(const vec3& offset, const vec3& scale) { return glm::scale(glm::translate(mat4(1.0f), offset), scale); }

// The world box of an object: its shape's box corners, transformed.
Aabb world_box(const Object& o) {
  Aabb box;
  for (int c = 0; c < 8; ++c) {
    const vec3 corner = glm::mix(o.shape->box.min, o.shape->box.max, vec3(c & 1, (c >> 1) & 1, (c >> 2) & 1));
    box.expand(vec3(o.model * vec4(corner, 1.0f)));
  }
  return box;
}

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
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.cli()
      .add_option("--probe-margin", probe_margin, "probe boxes grow by this much (world units) on every side")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  if (auto exit = app.parse(argc, argv)) return *exit;

  ShapeBuilder builder;
  Shape cube = add_cube(builder), column = add_cylinder(builder, 24), filler;
  const bool procedural = app.options().input.empty();
  if (procedural) {
    filler = add_sphere(builder, 64, 32);
  } else {
    auto loaded = load_mesh(app.options().input, {}, Reporter::stderr_reporter());
    if (!loaded) return app.fail(loaded.error());
    filler = add_mesh(builder, *loaded);
  }
  const std::vector<Object> objects = build_scene(&cube, &column, &filler, procedural);
  std::vector<occlusion::ClusterInput> clusters;
  Aabb scene;
  for (std::uint32_t k = 0; k < objects.size(); ++k) {
    clusters.push_back({k, world_box(objects[k])});
    scene.expand(clusters.back().box);
  }
  if (auto started = app.start(Sphere::around(scene)); !started) return app.fail(started.error());

  const gl::Buffer vertex_buffer = gl::Buffer::of<Vertex>(builder.vertices_);
  const gl::Buffer index_buffer = gl::Buffer::of<std::uint32_t>(builder.indices_);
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
