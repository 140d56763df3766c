// The depth pyramid in compute shaders: see include/ictinus/occlusion/gl_depth_pyramid.hpp.
#include <ictinus/occlusion/gl_depth_pyramid.hpp>

#include <ictinus/occlusion/depth_pyramid.hpp>

#include <ictinus/occlusion/occlusion_interface.h>

#include <string>

namespace ictinus::occlusion {

static_assert(kPyramidTestSpan == OCCLUSION_CULL_SPAN, "depth_pyramid.hpp and cull_boxes.comp test at one level");

namespace {

Result<gl::Program> compute(const char* file, std::span<const std::filesystem::path> dirs) {
  const gl::ShaderStage stages[] = {{GL_COMPUTE_SHADER, file}};
  return gl::Program::load(stages, {}, dirs);
}

GLuint groups(int texels, int group) { return GLuint((texels + group - 1) / group); }

}  // namespace

Result<GlDepthPyramid> GlDepthPyramid::create(ivec2 size, std::span<const std::filesystem::path> shader_dirs) {
  if (size.x < 1 || size.y < 1 || size.x > 16384 || size.y > 16384)
    return make_error("depth pyramid size " + std::to_string(size.x) + "x" + std::to_string(size.y),
                      "expected 1..16384 per side");
  auto build = compute("occlusion/pyramid.comp", shader_dirs);
  if (!build) return build.error();
  auto cull = compute("occlusion/cull_boxes.comp", shader_dirs);
  if (!cull) return cull.error();
  GlDepthPyramid p;
  p.size_ = size;
  p.levels_ = pyramid_levels(size);
  p.pyramid_ = gl::Texture::create_2d(GL_R32F, size.x, size.y, p.levels_);
  glTextureParameteri(p.pyramid_.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST_MIPMAP_NEAREST);
  glTextureParameteri(p.pyramid_.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTextureParameteri(p.pyramid_.id(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTextureParameteri(p.pyramid_.id(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  p.build_ = std::move(*build);
  p.cull_ = std::move(*cull);
  return p;
}

void GlDepthPyramid::build(GLuint depth_texture) {
  build_.use();
  for (int level = 0; level < levels_; ++level) {
    const ivec2 s = pyramid_level_size(size_, level);
    glBindTextureUnit(OCCLUSION_UNIT_PYRAMID_SOURCE, level == 0 ? depth_texture : pyramid_.id());
    glBindImageTexture(OCCLUSION_IMAGE_PYRAMID_TARGET, pyramid_.id(), level, GL_FALSE, 0, GL_WRITE_ONLY, GL_R32F);
    build_.set(OCCLUSION_UNIFORM_PYRAMID_SOURCE_LEVEL, level - 1);
    glDispatchCompute(groups(s.x, OCCLUSION_PYRAMID_GROUP), groups(s.y, OCCLUSION_PYRAMID_GROUP), 1);
    // The next level reads this one through the sampler.
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
  }
  glBindTextureUnit(OCCLUSION_UNIT_PYRAMID_SOURCE, 0);
  glBindImageTexture(OCCLUSION_IMAGE_PYRAMID_TARGET, 0, 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_R32F);
  glMemoryBarrier(GL_TEXTURE_UPDATE_BARRIER_BIT);  // for a caller that reads a level back
}

void GlDepthPyramid::test(std::span<const Aabb> boxes, const mat4& view_projection,
                          std::vector<std::uint8_t>& visible) {
  visible.assign(boxes.size(), 1);
  if (boxes.empty()) return;
  packed_.clear();
  for (const Aabb& b : boxes) packed_.insert(packed_.end(), {vec4(b.min, 0.0f), vec4(b.max, 0.0f)});
  const auto bytes = GLsizeiptr(packed_.size() * sizeof(vec4));
  if (!boxes_.id() || boxes_.size() < std::size_t(bytes)) {  // grows only
    boxes_ = gl::Buffer::uninitialized(std::size_t(bytes), GL_DYNAMIC_STORAGE_BIT);
    flags_ = gl::Buffer::uninitialized(boxes.size() * sizeof(std::uint32_t), GL_DYNAMIC_STORAGE_BIT);
  }
  glNamedBufferSubData(boxes_.id(), 0, bytes, packed_.data());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, OCCLUSION_BUFFER_BOXES, boxes_.id());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, OCCLUSION_BUFFER_VISIBLE, flags_.id());
  glBindTextureUnit(OCCLUSION_UNIT_PYRAMID, pyramid_.id());
  cull_.set(OCCLUSION_UNIFORM_CULL_VIEW_PROJECTION, view_projection);
  cull_.set(OCCLUSION_UNIFORM_CULL_COUNT, int(boxes.size()));
  glProgramUniform2i(cull_.id(), OCCLUSION_UNIFORM_CULL_SIZE, size_.x, size_.y);
  cull_.set(OCCLUSION_UNIFORM_CULL_LEVELS, levels_);
  cull_.use();
  glDispatchCompute(groups(int(boxes.size()), OCCLUSION_CULL_GROUP), 1, 1);
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  read_.resize(boxes.size());
  glGetNamedBufferSubData(flags_.id(), 0, GLsizeiptr(read_.size() * sizeof(std::uint32_t)), read_.data());
  for (std::size_t i = 0; i < read_.size(); ++i) visible[i] = read_[i] != 0 ? 1 : 0;
  glBindTextureUnit(OCCLUSION_UNIT_PYRAMID, 0);
}

}  // namespace ictinus::occlusion
