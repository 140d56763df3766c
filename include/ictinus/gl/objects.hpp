// ictinus/gl/objects.hpp: RAII owners of GL object names (buffers, textures,
// vertex arrays, framebuffers, queries), created with direct state access.
// Moving transfers ownership; destruction deletes the name. Requires a current context.
#pragma once

#include <ictinus/core/result.hpp>
#include <ictinus/gl/gl.hpp>

#include <cstddef>
#include <span>
#include <utility>

namespace ictinus::gl {

// Owns one GL name; Traits::destroy deletes it.
template <typename Traits>
class Handle {
 public:
  Handle() = default;
  explicit Handle(GLuint id) : id_(id) {}
  ~Handle() { reset(); }
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, 0)) {}
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, 0);
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;

  GLuint id() const { return id_; }
  explicit operator bool() const { return id_ != 0; }
  void reset() {
    if (id_) Traits::destroy(id_);
    id_ = 0;
  }

 private:
  GLuint id_ = 0;
};

namespace detail {
struct BufferTraits {
  static void destroy(GLuint id) { glDeleteBuffers(1, &id); }
};
struct TextureTraits {
  static void destroy(GLuint id) { glDeleteTextures(1, &id); }
};
struct VertexArrayTraits {
  static void destroy(GLuint id) { glDeleteVertexArrays(1, &id); }
};
struct FramebufferTraits {
  static void destroy(GLuint id) { glDeleteFramebuffers(1, &id); }
};
struct RenderbufferTraits {
  static void destroy(GLuint id) { glDeleteRenderbuffers(1, &id); }
};
struct QueryTraits {
  static void destroy(GLuint id) { glDeleteQueries(1, &id); }
};
}  // namespace detail

class Buffer : public Handle<detail::BufferTraits> {
 public:
  Buffer() = default;
  // Immutable storage (glNamedBufferStorage) holding `bytes`; `flags` as for glBufferStorage.
  static Buffer create(std::span<const std::byte> bytes, GLbitfield flags = 0) {
    return allocate(bytes.size(), bytes.empty() ? nullptr : bytes.data(), flags);
  }
  // Immutable storage of `size` bytes, undefined contents (GL_DYNAMIC_STORAGE_BIT in
  // `flags` to fill it with glNamedBufferSubData).
  static Buffer uninitialized(std::size_t size, GLbitfield flags) { return allocate(size, nullptr, flags); }
  template <typename T>
  static Buffer of(std::span<const T> items, GLbitfield flags = 0) {
    return create(std::as_bytes(items), flags);
  }
  std::size_t size() const { return size_; }

 private:
  static Buffer allocate(std::size_t size, const void* data, GLbitfield flags) {
    GLuint id = 0;
    glCreateBuffers(1, &id);
    glNamedBufferStorage(id, static_cast<GLsizeiptr>(size), data, flags);
    Buffer b;
    static_cast<Handle&>(b) = Handle(id);
    b.size_ = size;
    return b;
  }
  std::size_t size_ = 0;
};

class Texture : public Handle<detail::TextureTraits> {
 public:
  Texture() = default;
  // An immutable 2D texture with `levels` mip levels of `internal_format`.
  static Texture create_2d(GLenum internal_format, int width, int height, int levels = 1) {
    GLuint id = 0;
    glCreateTextures(GL_TEXTURE_2D, 1, &id);
    glTextureStorage2D(id, levels, internal_format, width, height);
    Texture t;
    static_cast<Handle&>(t) = Handle(id);
    t.width_ = width;
    t.height_ = height;
    return t;
  }
  // An immutable 2D texture array of `layers` layers with `levels` mip levels.
  static Texture create_2d_array(GLenum internal_format, int width, int height, int layers, int levels = 1) {
    GLuint id = 0;
    glCreateTextures(GL_TEXTURE_2D_ARRAY, 1, &id);
    glTextureStorage3D(id, levels, internal_format, width, height, layers);
    Texture t;
    static_cast<Handle&>(t) = Handle(id);
    t.width_ = width;
    t.height_ = height;
    return t;
  }
  // A buffer texture: `buffer`'s bytes as texels of `internal_format` (texelFetch on a
  // samplerBuffer), at most GL_MAX_TEXTURE_BUFFER_SIZE texels.
  static Texture create_buffer_view(GLenum internal_format, GLuint buffer) {
    GLuint id = 0;
    glCreateTextures(GL_TEXTURE_BUFFER, 1, &id);
    glTextureBuffer(id, internal_format, buffer);
    Texture t;
    static_cast<Handle&>(t) = Handle(id);
    return t;
  }
  int width() const { return width_; }
  int height() const { return height_; }
  // Sampled bilinearly (trilinearly over its first `levels` mip levels), clamped to the edge.
  void sample_linear_clamped(int levels = 1) const {
    glTextureParameteri(id(), GL_TEXTURE_MIN_FILTER, levels > 1 ? GL_LINEAR_MIPMAP_LINEAR : GL_LINEAR);
    glTextureParameteri(id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTextureParameteri(id(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTextureParameteri(id(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTextureParameteri(id(), GL_TEXTURE_MAX_LEVEL, levels - 1);
  }

 private:
  int width_ = 0;
  int height_ = 0;
};

class VertexArray : public Handle<detail::VertexArrayTraits> {
 public:
  static VertexArray create() {
    GLuint id = 0;
    glCreateVertexArrays(1, &id);
    VertexArray v;
    static_cast<Handle&>(v) = Handle(id);
    return v;
  }
};

class Query : public Handle<detail::QueryTraits> {
 public:
  Query() = default;
  static Query create(GLenum target) {
    GLuint id = 0;
    glCreateQueries(target, 1, &id);
    Query q;
    static_cast<Handle&>(q) = Handle(id);
    return q;
  }
  // Never waits: false until the GPU has the result.
  bool available() const {
    GLint ready = GL_FALSE;
    glGetQueryObjectiv(id(), GL_QUERY_RESULT_AVAILABLE, &ready);
    return ready == GL_TRUE;
  }
  GLuint64 result() const {  // waits if not available(): call after checking
    GLuint64 value = 0;
    glGetQueryObjectui64v(id(), GL_QUERY_RESULT, &value);
    return value;
  }
};

// A framebuffer of `attachments` (an attachment point, a texture's level 0 each); its
// colour attachments are its draw buffers, in the order given. Errors: incomplete
// (naming `what`).
struct Attachment {
  GLenum point;  // GL_COLOR_ATTACHMENTi, GL_DEPTH_ATTACHMENT, GL_DEPTH_STENCIL_ATTACHMENT
  GLuint texture;
};
using FramebufferHandle = Handle<detail::FramebufferTraits>;
Result<FramebufferHandle> framebuffer_of(std::span<const Attachment> attachments, const char* what = "framebuffer");

// A colour (RGBA8, sRGB-encoded values written as-is) + depth (24-bit) target of a fixed size.
class Framebuffer {
 public:
  static Result<Framebuffer> create(int width, int height);

  GLuint id() const { return framebuffer_.id(); }
  int width() const { return width_; }
  int height() const { return height_; }
  GLuint color_texture() const { return color_.id(); }
  GLuint depth_texture() const { return depth_.id(); }  // GL_DEPTH_COMPONENT24

  void bind() const;  // binds for drawing and sets the viewport to the whole target

 private:
  Handle<detail::FramebufferTraits> framebuffer_;
  Texture color_;
  Texture depth_;
  int width_ = 0;
  int height_ = 0;
};

}  // namespace ictinus::gl
