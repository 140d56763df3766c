// The shadows sample's scene, shared with its GL tests: meshes with positions and
// normals in one vertex/index buffer, objects placed by model matrices, the
// G-buffer (albedo, normal + object id, depth) the resolve reads, and the two
// draws (casters into the shadow map, the scene into the G-buffer).
#pragma once

#include <shapes.hpp>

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

using Vertex = samples::ShapeVertex;
using Shape = samples::Shape;
using Object = samples::PlacedShape;  // id: 0..255, written to the normal target's alpha
using samples::place;

// samples::ShapeBuilder's shapes in GL, drawn with the shadows sample's programs.
class Geometry : public samples::ShapeBuilder {
 public:
  // Uploads the buffers and builds the vertex array (call once, after every add).
  void upload() {
    vertex_buffer_ = gl::Buffer::of<Vertex>(vertices());
    index_buffer_ = gl::Buffer::of<std::uint32_t>(indices());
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
