#include <ictinus/gl/objects.hpp>

#include <string>

namespace ictinus::gl {

Result<Framebuffer> Framebuffer::create(int width, int height) {
  if (width <= 0 || height <= 0)
    return Error{"framebuffer: size " + std::to_string(width) + "x" + std::to_string(height) + " is not positive"};
  Framebuffer fb;
  fb.width_ = width;
  fb.height_ = height;
  fb.color_ = Texture::create_2d(GL_RGBA8, width, height);
  fb.depth_ = Texture::create_2d(GL_DEPTH_COMPONENT24, width, height);
  GLuint id = 0;
  glCreateFramebuffers(1, &id);
  fb.framebuffer_ = Handle<detail::FramebufferTraits>(id);
  glNamedFramebufferTexture(id, GL_COLOR_ATTACHMENT0, fb.color_.id(), 0);
  glNamedFramebufferTexture(id, GL_DEPTH_ATTACHMENT, fb.depth_.id(), 0);
  const GLenum status = glCheckNamedFramebufferStatus(id, GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE)
    return Error{"framebuffer: incomplete (status 0x" + std::to_string(status) + ")"};
  return fb;
}

void Framebuffer::bind() const {
  glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_.id());
  glViewport(0, 0, width_, height_);
}

}  // namespace ictinus::gl
