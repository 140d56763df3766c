// viewer: renders any mesh the core IO reads, lit with a light over the
// shoulder, with its base-colour texture if it has one. The debug view
// `backfaces` (no culling, back faces pure magenta) is the crack detector of the
// LOD modules: a closed mesh must show no magenta from outside.
#include <app.hpp>

#include <ictinus/core/mesh.hpp>
#include <ictinus/core/mesh_io.hpp>
#include <ictinus/gl/gl.hpp>
#include <ictinus/gl/objects.hpp>
#include <ictinus/gl/program.hpp>

#include "../../shaders/viewer/viewer_interface.h"

#include <algorithm>
#include <numeric>

using namespace ictinus;

namespace {

struct Vertex {
  vec3 position;
  vec3 normal;
  vec2 uv;
  vec4 color;
};

// One draw per material: its index range and its texture.
struct DrawRange {
  GLsizei first = 0;
  GLsizei count = 0;
  vec4 base_color{1.0f};
  gl::Texture texture;
};

std::vector<Vertex> interleave(const Mesh& mesh) {
  std::vector<Vertex> vertices(mesh.vertex_count());
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    vertices[i] = {mesh.positions[i], mesh.normals.empty() ? vec3(0, 0, 1) : mesh.normals[i],
                   mesh.uvs.empty() ? vec2(0) : mesh.uvs[i], mesh.colors.empty() ? vec4(1) : mesh.colors[i]};
  }
  return vertices;
}

gl::Texture upload_texture(const Image8& image) {
  gl::Texture texture =
      gl::Texture::create_2d(GL_SRGB8_ALPHA8, image.width, image.height,
                             1 + static_cast<int>(std::floor(std::log2(std::max(image.width, image.height)))));
  glTextureSubImage2D(texture.id(), 0, 0, 0, image.width, image.height, GL_RGBA, GL_UNSIGNED_BYTE, image.pixels.data());
  glGenerateTextureMipmap(texture.id());
  glTextureParameteri(texture.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glTextureParameteri(texture.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  return texture;
}

// Sorts triangles by material so each material is one contiguous draw.
std::vector<DrawRange> group_by_material(Mesh& mesh) {
  const std::size_t triangles = mesh.triangle_count();
  if (mesh.triangle_materials.empty() || mesh.materials.empty()) {
    std::vector<DrawRange> one(1);
    one[0].count = static_cast<GLsizei>(mesh.indices.size());
    one[0].base_color = vec4(vec3(0.8f), 1.0f);  // a light grey for meshes without materials
    return one;
  }
  std::vector<std::uint32_t> order(triangles);
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(),
                   [&](auto a, auto b) { return mesh.triangle_materials[a] < mesh.triangle_materials[b]; });
  std::vector<std::uint32_t> sorted(mesh.indices.size());
  for (std::size_t t = 0; t < triangles; ++t)
    for (int c = 0; c < 3; ++c) sorted[3 * t + c] = mesh.indices[3 * order[t] + c];
  mesh.indices = std::move(sorted);

  std::vector<DrawRange> ranges;
  for (std::size_t t = 0; t < triangles; ++t) {
    const std::uint32_t m = mesh.triangle_materials[order[t]];
    if (t == 0 || mesh.triangle_materials[order[t - 1]] != m) {
      DrawRange r;
      r.first = static_cast<GLsizei>(3 * t);
      r.base_color = mesh.materials[m].base_color;
      if (!mesh.materials[m].base_color_texture.empty())
        r.texture = upload_texture(mesh.materials[m].base_color_texture);
      ranges.push_back(std::move(r));
    }
    ranges.back().count += 3;
  }
  return ranges;
}

}  // namespace

int main(int argc, char** argv) {
  samples::App app("viewer", "Renders a mesh (PLY, OBJ, OFF, glTF), lit, framed by its bounds.");
  app.set_debug_views({"normals", "wireframe", "backfaces"});
  if (auto exit = app.parse(argc, argv)) return *exit;

  auto loaded = load_mesh(app.options().input, app.mesh_load_options(), Reporter::stderr_reporter());
  if (!loaded) return app.fail(loaded.error());
  Mesh& mesh = *loaded;
  const Sphere bounds = Sphere::around(mesh.bounds());  // as every sample frames its scene

  if (auto started = app.start(bounds); !started) return app.fail(started.error());

  const std::vector<DrawRange> draws = group_by_material(mesh);
  const std::vector<Vertex> vertices = interleave(mesh);
  const gl::Buffer vertex_buffer = gl::Buffer::of<Vertex>(vertices);
  const gl::Buffer index_buffer = gl::Buffer::of<std::uint32_t>(mesh.indices);
  const gl::VertexArray vao = gl::VertexArray::create();
  glVertexArrayVertexBuffer(vao.id(), 0, vertex_buffer.id(), 0, sizeof(Vertex));
  glVertexArrayElementBuffer(vao.id(), index_buffer.id());
  auto attribute = [&](GLuint location, GLint size, std::size_t offset) {
    glEnableVertexArrayAttrib(vao.id(), location);
    glVertexArrayAttribFormat(vao.id(), location, size, GL_FLOAT, GL_FALSE, static_cast<GLuint>(offset));
    glVertexArrayAttribBinding(vao.id(), location, 0);
  };
  attribute(VIEWER_ATTRIB_POSITION, 3, offsetof(Vertex, position));
  attribute(VIEWER_ATTRIB_NORMAL, 3, offsetof(Vertex, normal));
  attribute(VIEWER_ATTRIB_UV, 2, offsetof(Vertex, uv));
  attribute(VIEWER_ATTRIB_COLOR, 4, offsetof(Vertex, color));

  const std::string& view = app.options().debug_view;
  const bool backfaces = view == "backfaces";
  std::vector<gl::ShaderStage> stages = {{GL_VERTEX_SHADER, "viewer/mesh.vert"},
                                         {GL_FRAGMENT_SHADER, "viewer/mesh.frag"}};
  std::vector<std::pair<std::string, std::string>> defines;
  if (backfaces) {
    stages.push_back({GL_GEOMETRY_SHADER, "viewer/backfaces.geom"});
    defines.emplace_back("BACKFACES_VIEW", "1");
  }
  auto program = gl::Program::load(stages, defines);
  if (!program) return app.fail(program.error());
  program->set(VIEWER_UNIFORM_VIEW_MODE, view == "normals" ? VIEWER_MODE_NORMALS : VIEWER_MODE_LIT);

  return app.run([&](const samples::Frame& frame, samples::FrameStats& stats) {
    samples::clear_frame();
    glEnable(GL_DEPTH_TEST);
    // The backfaces view decides facing itself (common/facing.glsl): no culling.
    if (backfaces)
      glDisable(GL_CULL_FACE);
    else
      glEnable(GL_CULL_FACE);
    glPolygonMode(GL_FRONT_AND_BACK, view == "wireframe" ? GL_LINE : GL_FILL);

    const Camera& camera = frame.camera;
    program->set(VIEWER_UNIFORM_VIEW_PROJECTION, camera.view_projection());
    program->set(VIEWER_UNIFORM_LIGHT_DIRECTION, samples::shoulder_light(camera));
    program->set(VIEWER_UNIFORM_EYE, camera.eye);
    program->use();
    glBindVertexArray(vao.id());
    auto submit = [&] {
      for (const DrawRange& draw : draws) {
        program->set(VIEWER_UNIFORM_BASE_COLOR, draw.base_color);
        program->set(VIEWER_UNIFORM_HAS_TEXTURE, draw.texture ? 1 : 0);
        if (draw.texture) glBindTextureUnit(VIEWER_TEXTURE_BASE_COLOR, draw.texture.id());
        glDrawElements(GL_TRIANGLES, draw.count, GL_UNSIGNED_INT,
                       reinterpret_cast<const void*>(static_cast<std::uintptr_t>(draw.first) * sizeof(std::uint32_t)));
      }
    };
    submit();
    if (backfaces) {
      // Back faces after all front faces: one shows only where it is strictly nearer.
      program->set(VIEWER_UNIFORM_BACKFACE_PASS, 1);
      glEnable(GL_POLYGON_OFFSET_FILL);
      glPolygonOffset(2.0f, 4.0f);
      submit();
      glDisable(GL_POLYGON_OFFSET_FILL);
      program->set(VIEWER_UNIFORM_BACKFACE_PASS, 0);
    }
    for (const DrawRange& draw : draws) stats.triangles += static_cast<std::uint64_t>(draw.count / 3);
    stats.draw_calls = draws.size() * (backfaces ? 2 : 1);
    glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
  });
}
