// The shadows sample's scene, shared with its GL tests: meshes with positions and
// normals in one vertex/index buffer, objects placed by model matrices, the
// G-buffer (albedo, normal + object id, depth) the resolve reads, and the two
// draws (casters into the shadow map, the scene into the G-buffer).
#pragma once

#include <ictinus/core/bounds.hpp>
#include <ictinus/core/mesh.hpp>
#include <ictinus/core/result.hpp>
#include <ictinus/gl/gl.hpp>
#include <ictinus/gl/objects.hpp>
#include <ictinus/gl/program.hpp>

#include <ictinus/shadows/shadows_interface.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <vector>

namespace ictinus::shadows_sample {

struct Vertex {
  vec3 position;
  vec3 normal;
};

// A mesh's index range in the shared buffers, and its local box.
struct Shape {
  GLsizei first = 0;
  GLsizei count = 0;
  GLint base_vertex = 0;
  Aabb box;
};

struct Object {
  const Shape* shape = nullptr;
  mat4 model{1.0f};
  vec3 albedo{0.8f};
  int id = 0;  // 0..255, written to the normal target's alpha

  Aabb world_box() const {
    Aabb b;
    for (int c = 0; c < 8; ++c)
      b.expand(
          vec3(model * vec4(glm::mix(shape->box.min, shape->box.max, vec3(c & 1, (c >> 1) & 1, (c >> 2) & 1)), 1)));
    return b;
  }
};

inline mat4 place(const vec3& offset, const vec3& scale) {
  return glm::scale(glm::translate(mat4(1.0f), offset), scale);
}

class Geometry {
 public:
  Shape add(const std::vector<Vertex>& v, const std::vector<std::uint32_t>& i) {
    Shape s{GLsizei(indices_.size()), GLsizei(i.size()), GLint(vertices_.size()), {}};
    for (const Vertex& x : v) s.box.expand(x.position);
    vertices_.insert(vertices_.end(), v.begin(), v.end());
    indices_.insert(indices_.end(), i.begin(), i.end());
    return s;
  }

  // The unit cube [0,1]^3, flat-shaded, counter-clockwise outside.
  Shape add_cube() {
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
        if (side)
          i.insert(i.end(), {base, base + 1, base + 3, base, base + 3, base + 2});
        else
          i.insert(i.end(), {base, base + 3, base + 1, base, base + 2, base + 3});
      }
    return add(v, i);
  }

  // A cylinder of radius 1 from y = 0 to 1, with caps.
  Shape add_cylinder(int segments) {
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
    return add(v, i);
  }

  // The square [-1,1] x [-1,1] at y = 0, facing +y.
  Shape add_ground() {
    const vec3 n(0, 1, 0);
    return add({{{-1, 0, -1}, n}, {{1, 0, -1}, n}, {{1, 0, 1}, n}, {{-1, 0, 1}, n}}, {0, 2, 1, 0, 3, 2});
  }

  Shape add_mesh(const Mesh& mesh) {
    std::vector<Vertex> v(mesh.vertex_count());
    for (std::size_t k = 0; k < v.size(); ++k)
      v[k] = {mesh.positions[k], mesh.normals.empty() ? vec3(0, 1, 0) : mesh.normals[k]};
    return add(v, mesh.indices);
  }

  // Uploads the buffers and builds the vertex array (call once, after every add).
  void upload() {
    vertex_buffer_ = gl::Buffer::of<Vertex>(vertices_);
    index_buffer_ = gl::Buffer::of<std::uint32_t>(indices_);
    vao_ = gl::VertexArray::create();
    glVertexArrayVertexBuffer(vao_.id(), 0, vertex_buffer_.id(), 0, sizeof(Vertex));
    glVertexArrayElementBuffer(vao_.id(), index_buffer_.id());
    const GLuint locations[] = {SHADOWS_ATTRIB_POSITION, SHADOWS_ATTRIB_NORMAL};
    const GLuint offsets[] = {GLuint(offsetof(Vertex, position)), GLuint(offsetof(Vertex, normal))};
    for (int k = 0; k < 2; ++k) {
      glEnableVertexArrayAttrib(vao_.id(), locations[k]);
      glVertexArrayAttribFormat(vao_.id(), locations[k], 3, GL_FLOAT, GL_FALSE, offsets[k]);
      glVertexArrayAttribBinding(vao_.id(), locations[k], 0);
    }
  }

  // Draws `objects` with `program` (bound here), whose uniforms follow
  // shadows_interface.h. Returns the triangles drawn.
  std::uint64_t draw(const gl::Program& program, const mat4& view_projection,
                     const std::vector<Object>& objects) const {
    program.set(SHADOWS_UNIFORM_VIEW_PROJECTION, view_projection);
    program.use();
    glBindVertexArray(vao_.id());
    std::uint64_t triangles = 0;
    for (const Object& o : objects) {
      program.set(SHADOWS_UNIFORM_MODEL, o.model);
      program.set(SHADOWS_UNIFORM_ALBEDO, o.albedo);
      program.set(SHADOWS_UNIFORM_OBJECT_ID, o.id);
      glDrawElementsBaseVertex(GL_TRIANGLES, o.shape->count, GL_UNSIGNED_INT,
                               reinterpret_cast<const void*>(std::uintptr_t(o.shape->first) * sizeof(std::uint32_t)),
                               o.shape->base_vertex);
      triangles += std::uint64_t(o.shape->count / 3);
    }
    return triangles;
  }

 private:
  std::vector<Vertex> vertices_;
  std::vector<std::uint32_t> indices_;
  gl::Buffer vertex_buffer_, index_buffer_;
  gl::VertexArray vao_;
};

// Albedo (RGBA8), normal * 0.5 + 0.5 with object id / 255 in alpha (RGBA8), depth (32F).
struct GBuffer {
  gl::Texture albedo, normal, depth;
  gl::Handle<gl::detail::FramebufferTraits> framebuffer;
  ivec2 size{0};

  static Result<GBuffer> create(ivec2 size) {
    GBuffer g;
    g.size = size;
    g.albedo = gl::Texture::create_2d(GL_RGBA8, size.x, size.y);
    g.normal = gl::Texture::create_2d(GL_RGBA8, size.x, size.y);
    g.depth = gl::Texture::create_2d(GL_DEPTH_COMPONENT32F, size.x, size.y);
    for (GLuint t : {g.albedo.id(), g.normal.id(), g.depth.id()}) {
      glTextureParameteri(t, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
      glTextureParameteri(t, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    }
    GLuint id = 0;
    glCreateFramebuffers(1, &id);
    g.framebuffer = gl::Handle<gl::detail::FramebufferTraits>(id);
    glNamedFramebufferTexture(id, GL_COLOR_ATTACHMENT0, g.albedo.id(), 0);
    glNamedFramebufferTexture(id, GL_COLOR_ATTACHMENT1, g.normal.id(), 0);
    glNamedFramebufferTexture(id, GL_DEPTH_ATTACHMENT, g.depth.id(), 0);
    const GLenum buffers[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    glNamedFramebufferDrawBuffers(id, 2, buffers);
    if (glCheckNamedFramebufferStatus(id, GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      return make_error("g-buffer", "framebuffer incomplete");
    return g;
  }

  // Binds, clears (albedo 0, normal 0, depth 1) and sets depth testing for the scene pass.
  void begin() const {
    glBindFramebuffer(GL_FRAMEBUFFER, framebuffer.id());
    glViewport(0, 0, size.x, size.y);
    const float zero[4] = {0, 0, 0, 0};
    glClearNamedFramebufferfv(framebuffer.id(), GL_COLOR, 0, zero);
    glClearNamedFramebufferfv(framebuffer.id(), GL_COLOR, 1, zero);
    const float one = 1.0f;
    glClearNamedFramebufferfv(framebuffer.id(), GL_DEPTH, 0, &one);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glDisable(GL_CULL_FACE);
  }
};

}  // namespace ictinus::shadows_sample
