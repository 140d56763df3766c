// samples/parthenon/lighting.hpp: the demo's lighting pass (shaders/parthenon/
// composite.frag): its uniform block, and the museum's lighting condition the
// statues cross-fade from (the talk's "Fading in the sculptures").
#pragma once

#include <ictinus/core/image_io.hpp>
#include <ictinus/core/result.hpp>
#include <ictinus/gl/objects.hpp>
#include <ictinus/gl/program.hpp>
#include <ictinus/shlight/sh.hpp>
#include <ictinus/shlight/sun.hpp>

#include "../../shaders/parthenon/parthenon_interface.h"

#include <algorithm>
#include <array>
#include <filesystem>

namespace ictinus::parthenon {

namespace fs = std::filesystem;

// A lighting condition's mean irradiance over all normal directions (luminance):
// the SH's over the six axes, plus a quarter of the directional light's.
inline float mean_irradiance(const shlight::SH9Color& irradiance, const vec3& light) {
  const vec3 axes[] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  vec3 sum(0.0f);
  for (const vec3& a : axes) sum += glm::max(shlight::sh_evaluate(irradiance, a), vec3(0.0f)) / 6.0f;
  sum += 0.25f * light;
  return glm::dot(sum, vec3(0.2126f, 0.7152f, 0.0722f));
}

// The museum's lighting: an HDR interior's SH (its brightest light removed) and that
// light, as shlight::extract_sun finds them; or, without the file, an even grey.
struct Museum {
  shlight::SH9Color irradiance;
  vec3 to_light{0.0f, 1.0f, 0.0f};
  vec3 light{0.0f};
  float mean = 1.0f;

  static Result<Museum> load(const fs::path& exr) {
    Museum m;
    if (!fs::exists(exr)) {
      m.irradiance[0] = vec3(1.0f / shlight::kShY00);  // 1 in every direction: mean 1
      return m;
    }
    auto image = load_image_float(exr);
    if (!image) return image.error();
    auto lit = shlight::extract_sun(*image, {}, exr.string());
    if (!lit) return lit.error();
    m.irradiance = shlight::sh_irradiance_from_radiance(lit->sky_without_sun);
    m.to_light = lit->sun.direction;
    m.light = lit->sun.irradiance;
    m.mean = std::max(mean_irradiance(m.irradiance, m.light), 1e-6f);
    return m;
  }
};

// The full-screen lighting pass over the G-buffer: SH ambient at the bent normal x
// AO, the sun x shadow x cloud shadow, haze toward the sky colour.
class LightingPass {
 public:
  static Result<LightingPass> create() {
    const gl::ShaderStage stages[] = {{GL_VERTEX_SHADER, "shadows/fullscreen.vert"},
                                      {GL_FRAGMENT_SHADER, "parthenon/composite.frag"}};
    auto program = gl::Program::load(stages);
    if (!program) return program.error();
    LightingPass pass;
    pass.program_ = std::move(*program);
    const std::array<std::byte, sizeof(CompositeBlock)> zeros{};
    pass.block_ = gl::Buffer::create(zeros, GL_DYNAMIC_STORAGE_BIT);
    pass.empty_vao_ = gl::VertexArray::create();
    return pass;
  }

  // Into the bound framebuffer: `textures` are the G-buffer's depth, albedo, normal,
  // bent normal and the resolved shadows, `mode` a PARTHENON_MODE_*. Writes the
  // G-buffer's depth, so a sky drawn after it shows only where nothing was drawn.
  void draw(const CompositeBlock& lighting, const std::array<GLuint, 5>& textures, const mat4& inverse_view_projection,
            const vec3& eye, int mode) const {
    glNamedBufferSubData(block_.id(), 0, sizeof lighting, &lighting);
    glBindBufferBase(GL_UNIFORM_BUFFER, PARTHENON_BLOCK_LIGHTING, block_.id());
    glBindTextures(PARTHENON_UNIT_DEPTH, GLsizei(textures.size()), textures.data());
    program_.set(PARTHENON_UNIFORM_INVERSE_VIEW_PROJECTION, inverse_view_projection);
    program_.set(PARTHENON_UNIFORM_EYE, eye);
    program_.set(PARTHENON_UNIFORM_MODE, mode);
    program_.use();
    glBindVertexArray(empty_vao_.id());
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_ALWAYS);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glDepthFunc(GL_LESS);
  }

 private:
  gl::Program program_;
  gl::Buffer block_;
  gl::VertexArray empty_vao_;
};

}  // namespace ictinus::parthenon
