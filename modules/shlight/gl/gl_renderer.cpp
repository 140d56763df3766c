// The talk's SH ambient, sun, haze, cloud shadows and cross-fade in GL: see
// include/ictinus/shlight/gl_renderer.hpp.
#include <ictinus/core/mesh_ops.hpp>
#include <ictinus/shlight/envmap.hpp>
#include <ictinus/shlight/gl_renderer.hpp>

#include <ictinus/shlight/shlight_interface.h>

#include <cmath>
#include <string>

namespace ictinus::shlight {

static_assert(sizeof(LightingBlock) == SHL_LIGHTING_BYTES);

namespace {

// Vertex layout: (position, ao), (bent normal, 0), (normal, 0).
struct ShadedVertex {
  vec4 position_ao;
  vec4 bent_normal;
  vec4 normal;
};

// A tiling height map: value noise (random lattice values, smoothstep-interpolated,
// the lattice wrapping so the tile repeats seamlessly) in four octaves; the bump
// detail of the sun's shading, like weathered stone.
gl::Texture make_detail_texture() {
  const int size = 256;
  std::vector<float> height(std::size_t(size) * size, 0.0f);
  std::uint32_t state = 12345u;
  auto next = [&state] {
    state = state * 1664525u + 1013904223u;
    return float(state >> 8) / float(1u << 24);
  };
  float amplitude = 0.5f;
  for (int cells = 8; cells <= 64; cells *= 2, amplitude *= 0.5f) {
    std::vector<float> lattice(std::size_t(cells) * cells);
    for (float& v : lattice) v = next();
    auto at = [&](int i, int j) { return lattice[std::size_t((j % cells) * cells + (i % cells))]; };
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        const float fx = float(x) * cells / size, fy = float(y) * cells / size;
        const int ix = int(fx), iy = int(fy);
        const float tx = fx - ix, ty = fy - iy;
        const float sx = tx * tx * (3 - 2 * tx), sy = ty * ty * (3 - 2 * ty);
        const float top = at(ix, iy) + (at(ix + 1, iy) - at(ix, iy)) * sx;
        const float bottom = at(ix, iy + 1) + (at(ix + 1, iy + 1) - at(ix, iy + 1)) * sx;
        height[std::size_t(y) * size + x] += amplitude * (top + (bottom - top) * sy);
      }
  }
  gl::Texture t = gl::Texture::create_2d(GL_R32F, size, size, 9);  // mips: far detail fades instead of aliasing
  glTextureSubImage2D(t.id(), 0, 0, 0, size, size, GL_RED, GL_FLOAT, height.data());
  glGenerateTextureMipmap(t.id());
  glTextureParameteri(t.id(), GL_TEXTURE_WRAP_S, GL_REPEAT);
  glTextureParameteri(t.id(), GL_TEXTURE_WRAP_T, GL_REPEAT);
  glTextureParameteri(t.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glTextureParameteri(t.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  return t;
}

Result<gl::Texture> make_sky_texture(const ImageF& sky, std::string_view subject) {
  if (auto valid = validate_environment(sky, EnvLayout::kLatlong, subject); !valid) return valid.error();
  std::vector<float> rgb(std::size_t(sky.width) * sky.height * 3);
  for (int y = 0; y < sky.height; ++y)
    for (int x = 0; x < sky.width; ++x)
      for (int c = 0; c < 3; ++c)
        rgb[(std::size_t(y) * sky.width + x) * 3 + c] = sky.at(x, y, sky.channels == 1 ? 0 : c);
  gl::Texture t = gl::Texture::create_2d(GL_RGB32F, sky.width, sky.height);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTextureSubImage2D(t.id(), 0, 0, 0, sky.width, sky.height, GL_RGB, GL_FLOAT, rgb.data());
  glTextureParameteri(t.id(), GL_TEXTURE_WRAP_S, GL_REPEAT);
  glTextureParameteri(t.id(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glTextureParameteri(t.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTextureParameteri(t.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  return t;
}

LightingBlockCondition pack(const LightingCondition& c) {
  return {sh_cartesian(sh_irradiance_from_radiance(c.sky)), sh_cartesian(c.sky), vec4(c.sun_direction, 0.0f),
          vec4(c.sun_irradiance, 0.0f)};
}

}  // namespace

LightingBlock make_lighting_block(const ShadeOptions& o) {
  LightingBlock b{};
  b.condition[0] = pack(o.a);
  b.condition[1] = pack(o.b);
  b.albedo_exposure = vec4(o.albedo, o.exposure);
  b.haze = vec4(o.haze_density, o.haze_start, o.horizon_haze, std::clamp(o.fade, 0.0f, 1.0f));
  b.clouds = vec4(o.cloud_height, o.cloud_strength, o.cloud_start, 0.0f);
  b.detail = vec4(std::max(o.detail_scale, 1e-6f), o.detail_strength, 0.0f, 0.0f);
  return b;
}

Result<GlRenderer> GlRenderer::create(std::span<const std::filesystem::path> shader_dirs) {
  GlRenderer r;
  const gl::ShaderStage shade[] = {{GL_VERTEX_SHADER, "shlight/shade.vert"},
                                   {GL_FRAGMENT_SHADER, "shlight/shade.frag"}};
  auto program = gl::Program::load(shade, {}, shader_dirs);
  if (!program) return program.error();
  r.shade_ = std::move(*program);
  const gl::ShaderStage sky[] = {{GL_VERTEX_SHADER, "shlight/sky.vert"}, {GL_FRAGMENT_SHADER, "shlight/sky.frag"}};
  auto sky_program = gl::Program::load(sky, {}, shader_dirs);
  if (!sky_program) return sky_program.error();
  r.sky_ = std::move(*sky_program);
  r.detail_ = make_detail_texture();
  r.lighting_ = gl::Buffer::create(std::vector<std::byte>(sizeof(LightingBlock)), GL_DYNAMIC_STORAGE_BIT);
  r.empty_ = gl::VertexArray::create();
  const ImageF black(2, 1, 3, 0.0f);
  if (auto skies = r.set_skies(black, black); !skies) return skies.error();
  return r;
}

Result<int> GlRenderer::upload(const Mesh& mesh, const AoBake& bake, std::string_view subject) {
  if (auto valid = validate_mesh(mesh, subject); !valid) return valid.error();
  if (mesh.normals.size() != mesh.vertex_count()) return make_error(subject, "needs one normal per vertex");
  if (bake.ambient_occlusion.size() != mesh.vertex_count() || bake.bent_normals.size() != mesh.vertex_count())
    return make_error(subject, "the AO bake has " + std::to_string(bake.ambient_occlusion.size()) +
                                   " vertices, the mesh " + std::to_string(mesh.vertex_count()));
  std::vector<ShadedVertex> vertices(mesh.vertex_count());
  for (std::size_t i = 0; i < vertices.size(); ++i)
    vertices[i] = {vec4(mesh.positions[i], bake.ambient_occlusion[i]), vec4(bake.bent_normals[i], 0.0f),
                   vec4(mesh.normals[i], 0.0f)};
  GpuMesh m;
  m.vertices = gl::Buffer::of<ShadedVertex>(vertices);
  m.indices = gl::Buffer::of<std::uint32_t>(mesh.indices);
  m.index_count = GLsizei(mesh.indices.size());
  m.vao = gl::VertexArray::create();
  const GLuint vao = m.vao.id();
  glVertexArrayVertexBuffer(vao, 0, m.vertices.id(), 0, sizeof(ShadedVertex));
  glVertexArrayElementBuffer(vao, m.indices.id());
  const GLuint attributes[] = {SHL_ATTRIB_POSITION_AO, SHL_ATTRIB_BENT_NORMAL, SHL_ATTRIB_NORMAL};
  for (int k = 0; k < 3; ++k) {
    glEnableVertexArrayAttrib(vao, attributes[k]);
    glVertexArrayAttribFormat(vao, attributes[k], k == 0 ? 4 : 3, GL_FLOAT, GL_FALSE, GLuint(k * sizeof(vec4)));
    glVertexArrayAttribBinding(vao, attributes[k], 0);
  }
  meshes_.push_back(std::move(m));
  return int(meshes_.size() - 1);
}

Result<void> GlRenderer::set_skies(const ImageF& sky_a, const ImageF& sky_b) {
  auto a = make_sky_texture(sky_a, "sky A");
  if (!a) return a.error();
  auto b = make_sky_texture(sky_b, "sky B");
  if (!b) return b.error();
  sky_a_ = std::move(*a);
  sky_b_ = std::move(*b);
  return {};
}

void GlRenderer::bind_lighting(const ShadeOptions& options) const {
  const LightingBlock block = make_lighting_block(options);
  glNamedBufferSubData(lighting_.id(), 0, sizeof block, &block);
  glBindBufferBase(GL_UNIFORM_BUFFER, SHL_BINDING_LIGHTING, lighting_.id());
  glBindTextureUnit(SHL_TEXTURE_SKY, sky_a_.id());
  glBindTextureUnit(SHL_TEXTURE_SKY_B, sky_b_.id());
  glBindTextureUnit(SHL_TEXTURE_DETAIL, detail_.id());
}

void GlRenderer::draw_sky(const Camera& camera, const ShadeOptions& options) const {
  bind_lighting(options);
  sky_.set(SHL_UNIFORM_INV_VIEW_PROJECTION, glm::inverse(camera.view_projection()));
  sky_.set(SHL_UNIFORM_EYE, camera.eye);
  sky_.use();
  glDisable(GL_DEPTH_TEST);
  glDepthMask(GL_FALSE);
  glBindVertexArray(empty_.id());
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glDepthMask(GL_TRUE);
  glEnable(GL_DEPTH_TEST);
}

void GlRenderer::draw(int id, const Camera& camera, const mat4& model, const ShadeOptions& options) const {
  const GpuMesh& m = meshes_[id];
  bind_lighting(options);
  shade_.set(SHL_UNIFORM_VIEW_PROJECTION, camera.view_projection());
  shade_.set(SHL_UNIFORM_MODEL, model);
  shade_.set(SHL_UNIFORM_EYE, camera.eye);
  shade_.set(SHL_UNIFORM_VIEW_MODE, int(options.view));
  shade_.use();
  glEnable(GL_DEPTH_TEST);
  glBindVertexArray(m.vao.id());
  glDrawElements(GL_TRIANGLES, m.index_count, GL_UNSIGNED_INT, nullptr);
}

}  // namespace ictinus::shlight
