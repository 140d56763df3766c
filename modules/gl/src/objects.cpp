#include <ictinus/gl/objects.hpp>

#include <string>
#include <vector>

namespace ictinus::gl {

Result<FramebufferHandle> framebuffer_of(std::span<const Attachment> attachments, const char* what) {
  GLuint id = 0;
  glCreateFramebuffers(1, &id);
  FramebufferHandle framebuffer(id);
  std::vector<GLenum> draw_buffers;
  for (const Attachment& a : attachments) {
    glNamedFramebufferTexture(id, a.point, a.texture, 0);
    if (a.point >= GL_COLOR_ATTACHMENT0 && a.point <= GL_COLOR_ATTACHMENT15) draw_buffers.push_back(a.point);
  }
  glNamedFramebufferDrawBuffers(id, GLsizei(draw_buffers.size()), draw_buffers.data());
  const GLenum status = glCheckNamedFramebufferStatus(id, GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE)
    return Error{std::string(what) + ": incomplete (status 0x" + std::to_string(status) + ")"};
  return framebuffer;
}

Result<Framebuffer> Framebuffer::create(int width, int height) {
  if (width <= 0 || height <= 0)
    return Error{"framebuffer: size " + std::to_string(width) + "x" + std::to_string(height) + " is not positive"};
  Framebuffer fb;
  fb.width_ = width;
  fb.height_ = height;
  fb.color_ = Texture::create_2d(GL_RGBA8, width, height);
  fb.depth_ = Texture::create_2d(GL_DEPTH_COMPONENT24, width, height);
  const Attachment attachments[] = {{GL_COLOR_ATTACHMENT0, fb.color_.id()}, {GL_DEPTH_ATTACHMENT, fb.depth_.id()}};
  auto framebuffer = framebuffer_of(attachments);
  if (!framebuffer) return framebuffer.error();
  fb.framebuffer_ = std::move(*framebuffer);
  return fb;
}

void Framebuffer::bind() const {
  glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_.id());
  glViewport(0, 0, width_, height_);
}

}  // namespace ictinus::gl
