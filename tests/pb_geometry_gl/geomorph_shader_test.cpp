// The geomorph vertex shaders against the CPU reference (lod.hpp): the same
// morph weights and positions for vertices spread across a morph zone, captured
// with transform feedback. Both parent sources are checked, and the optional
// ambient stream (bent normal + AO) morphs with the same weight.
#include <ictinus/core/lod.hpp>
#include <ictinus/gl/context.hpp>
#include <ictinus/gl/program.hpp>
#include <ictinus/pb_geometry/progressive_mesh.hpp>

#include <ictinus/pb_geometry/pb_interface.h>

#include <gtest/gtest.h>

#include <random>

using namespace ictinus;
using namespace ictinus::pb_geometry;

namespace {

struct MorphCase {
  std::vector<PbVertex> fine, coarse;
  std::vector<std::uint32_t> parent;  // into `parents_pool`
  std::vector<PbVertex> parents_pool;
  std::vector<vec4> fine_ambient, coarse_ambient;  // beside fine / coarse
  std::vector<vec4> ambient_pool;                  // beside parents_pool
  vec3 eye{0.3f, -0.2f, 0.1f};
  LodBands bands{0.75f, 0.5f, 5};
  int lod = 2;
};

// Vertices at distances spread over LOD 2's band and a little beyond, so the
// weights cover 0, the ramp and 1.
MorphCase make_case() {
  MorphCase s;
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  const float start = s.bands.band_start(s.lod), end = s.bands.band_start(s.lod + 1);
  for (int i = 0; i < 256; ++i) {
    const vec3 dir = glm::normalize(vec3(unit(rng), unit(rng), unit(rng)) + vec3(0.0f, 0.0f, 1e-3f));
    const float d = start + (end - start) * (0.4f + 0.7f * float(i) / 255.0f);
    const vec3 p = s.eye + dir * d;
    PbVertex f{p, unit(rng), glm::normalize(vec3(unit(rng), unit(rng), 1.0f)), unit(rng)};
    PbVertex c{p + 0.05f * vec3(unit(rng), unit(rng), unit(rng)), unit(rng),
               glm::normalize(vec3(unit(rng), 1.0f, unit(rng))), unit(rng)};
    s.fine.push_back(f);
    s.coarse.push_back(c);
    s.fine_ambient.push_back({glm::normalize(vec3(unit(rng), 1.0f, unit(rng))), 0.5f + 0.5f * unit(rng)});
    s.coarse_ambient.push_back({glm::normalize(vec3(unit(rng), 1.0f, unit(rng))), 0.5f + 0.5f * unit(rng)});
  }
  // Parent-index variant: the parents live in a shuffled pool after the fine vertices.
  std::vector<std::uint32_t> order(s.coarse.size());
  for (std::uint32_t i = 0; i < order.size(); ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  s.parents_pool = s.fine;
  s.parent.resize(order.size());
  s.parents_pool.resize(s.fine.size() * 2);
  s.ambient_pool = s.fine_ambient;
  s.ambient_pool.resize(s.fine.size() * 2);
  for (std::size_t i = 0; i < order.size(); ++i) {
    s.parents_pool[s.fine.size() + order[i]] = s.coarse[i];
    s.ambient_pool[s.fine.size() + order[i]] = s.coarse_ambient[i];
    s.parent[i] = static_cast<std::uint32_t>(s.fine.size() + order[i]);
  }
  return s;
}

std::vector<vec4> cpu_ambient(const MorphCase& s) {
  const LodBands::Morph m = s.bands.morph(s.lod);
  std::vector<vec4> out;
  for (std::size_t i = 0; i < s.fine.size(); ++i) {
    const float t = LodBands::morph_weight(m, glm::length(s.eye - s.fine[i].position));
    out.push_back(glm::mix(s.fine_ambient[i], s.coarse_ambient[i], t));
  }
  return out;
}

// What the shaders capture per vertex (xfb_offset 0 and 16 in buffer 0).
struct Captured {
  vec3 position;
  float pad;
  vec4 ambient;
};
static_assert(sizeof(Captured) == 32);

std::vector<vec3> cpu_positions(const MorphCase& s) {
  const LodBands::Morph m = s.bands.morph(s.lod);
  std::vector<vec3> out;
  for (std::size_t i = 0; i < s.fine.size(); ++i) {
    const float t = LodBands::morph_weight(m, glm::length(s.eye - s.fine[i].position));
    out.push_back(glm::mix(s.fine[i].position, s.coarse[i].position, t));
  }
  return out;
}

class GeomorphShader : public ::testing::Test {
 protected:
  void SetUp() override {
    auto context = gl::Context::create({}, Reporter::stderr_reporter());
    ASSERT_TRUE(context.ok()) << context.error().message;
    context_ = std::move(*context);
  }

  // Runs `vertex_shader` over the setup's vertices as points and captures v_position
  // and v_ambient (with the ambient stream bound when `ambient`).
  std::vector<Captured> gpu_capture(const MorphCase& s, const char* vertex_shader, bool parent_index, bool ambient) {
    const gl::ShaderStage stages[] = {{GL_VERTEX_SHADER, vertex_shader}};
    auto program = gl::Program::load(stages);
    EXPECT_TRUE(program.ok()) << program.error().message;
    if (!program.ok()) return {};
    const LodBands::Morph m = s.bands.morph(s.lod);
    program->set(PB_UNIFORM_VIEW_PROJECTION, mat4(1.0f));
    program->set(PB_UNIFORM_EYE, s.eye);
    program->set(PB_UNIFORM_MORPH_START, m.morph_start);
    program->set(PB_UNIFORM_INV_ZONE, m.inv_zone);
    program->set(PB_UNIFORM_LOD, s.lod);
    program->set(PB_UNIFORM_HAS_AMBIENT, ambient ? 1 : 0);

    const auto vao = gl::VertexArray::create();
    const gl::Buffer fine = gl::Buffer::of<PbVertex>(parent_index ? s.parents_pool : s.fine);
    const gl::Buffer coarse = gl::Buffer::of<PbVertex>(s.coarse);
    const gl::Buffer parents = gl::Buffer::of<std::uint32_t>(s.parent);
    const gl::Buffer fine_ambient = gl::Buffer::of<vec4>(parent_index ? s.ambient_pool : s.fine_ambient);
    const gl::Buffer coarse_ambient = gl::Buffer::of<vec4>(s.coarse_ambient);
    auto attribute = [&](GLuint location, GLuint binding, GLuint offset) {
      glEnableVertexArrayAttrib(vao.id(), location);
      glVertexArrayAttribFormat(vao.id(), location, 4, GL_FLOAT, GL_FALSE, offset);
      glVertexArrayAttribBinding(vao.id(), location, binding);
    };
    glVertexArrayVertexBuffer(vao.id(), PB_BINDING_FINE, fine.id(), 0, sizeof(PbVertex));
    attribute(PB_ATTRIB_FINE_POSITION_U, PB_BINDING_FINE, 0);
    attribute(PB_ATTRIB_FINE_NORMAL_V, PB_BINDING_FINE, 16);
    if (parent_index) {
      glVertexArrayVertexBuffer(vao.id(), PB_BINDING_COARSE, parents.id(), 0, sizeof(std::uint32_t));
      glEnableVertexArrayAttrib(vao.id(), PB_ATTRIB_PARENT_INDEX);
      glVertexArrayAttribIFormat(vao.id(), PB_ATTRIB_PARENT_INDEX, 1, GL_UNSIGNED_INT, 0);
      glVertexArrayAttribBinding(vao.id(), PB_ATTRIB_PARENT_INDEX, PB_BINDING_COARSE);
      glBindBufferBase(GL_SHADER_STORAGE_BUFFER, PB_STORAGE_FINE_VERTICES, fine.id());
    } else {
      glVertexArrayVertexBuffer(vao.id(), PB_BINDING_COARSE, coarse.id(), 0, sizeof(PbVertex));
      attribute(PB_ATTRIB_COARSE_POSITION_U, PB_BINDING_COARSE, 0);
      attribute(PB_ATTRIB_COARSE_NORMAL_V, PB_BINDING_COARSE, 16);
    }

    if (ambient) {
      glVertexArrayVertexBuffer(vao.id(), PB_BINDING_FINE_AMBIENT, fine_ambient.id(), 0, sizeof(vec4));
      attribute(PB_ATTRIB_FINE_AMBIENT, PB_BINDING_FINE_AMBIENT, 0);
      if (parent_index) {
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, PB_STORAGE_FINE_AMBIENT, fine_ambient.id());
      } else {
        glVertexArrayVertexBuffer(vao.id(), PB_BINDING_COARSE_AMBIENT, coarse_ambient.id(), 0, sizeof(vec4));
        attribute(PB_ATTRIB_COARSE_AMBIENT, PB_BINDING_COARSE_AMBIENT, 0);
      }
    }

    const std::size_t count = s.fine.size();
    const gl::Buffer captured = gl::Buffer::create(std::vector<std::byte>(count * sizeof(Captured)), GL_MAP_READ_BIT);
    glBindBufferBase(GL_TRANSFORM_FEEDBACK_BUFFER, 0, captured.id());
    auto target = gl::Framebuffer::create(4, 4);  // a headless context has no default framebuffer
    EXPECT_TRUE(target.ok());
    target->bind();
    glEnable(GL_RASTERIZER_DISCARD);
    program->use();
    glBindVertexArray(vao.id());
    glBeginTransformFeedback(GL_POINTS);
    glDrawArrays(GL_POINTS, 0, static_cast<GLsizei>(count));
    glEndTransformFeedback();
    glDisable(GL_RASTERIZER_DISCARD);
    std::vector<Captured> out(count);
    glGetNamedBufferSubData(captured.id(), 0, static_cast<GLsizeiptr>(count * sizeof(Captured)), out.data());
    return out;
  }
  std::vector<vec3> gpu_positions(const MorphCase& s, const char* vertex_shader, bool parent_index) {
    std::vector<vec3> out;
    for (const Captured& c : gpu_capture(s, vertex_shader, parent_index, false)) out.push_back(c.position);
    return out;
  }

  std::unique_ptr<gl::Context> context_;
};

void expect_agree(const std::vector<vec3>& cpu, const std::vector<vec3>& gpu) {
  ASSERT_EQ(cpu.size(), gpu.size());
  for (std::size_t i = 0; i < cpu.size(); ++i) EXPECT_LT(glm::length(cpu[i] - gpu[i]), 1e-5f) << "vertex " << i;
}

TEST_F(GeomorphShader, WeightsSpanTheWholeRange) {
  const MorphCase s = make_case();
  const LodBands::Morph m = s.bands.morph(s.lod);
  int zero = 0, ramp = 0, one = 0;
  for (const PbVertex& v : s.fine) {
    const float t = LodBands::morph_weight(m, glm::length(s.eye - v.position));
    zero += t == 0.0f;
    one += t == 1.0f;
    ramp += t > 0.0f && t < 1.0f;
  }
  EXPECT_GT(zero, 10);
  EXPECT_GT(ramp, 50);
  EXPECT_GT(one, 10);
}

TEST_F(GeomorphShader, CoarseBufferShaderMatchesCpu) {
  const MorphCase s = make_case();
  expect_agree(cpu_positions(s), gpu_positions(s, "pb_geometry/geomorph.vert", false));
}

TEST_F(GeomorphShader, ParentIndexShaderMatchesCpu) {
  const MorphCase s = make_case();
  expect_agree(cpu_positions(s), gpu_positions(s, "pb_geometry/geomorph_parent_index.vert", true));
}

TEST_F(GeomorphShader, AmbientStreamMorphsWithTheSameWeight) {
  const MorphCase s = make_case();
  const std::vector<vec4> cpu = cpu_ambient(s);
  for (const bool parent_index : {false, true}) {
    const char* shader = parent_index ? "pb_geometry/geomorph_parent_index.vert" : "pb_geometry/geomorph.vert";
    const auto with = gpu_capture(s, shader, parent_index, true);
    const auto without = gpu_capture(s, shader, parent_index, false);
    ASSERT_EQ(with.size(), cpu.size());
    for (std::size_t i = 0; i < cpu.size(); ++i) {
      EXPECT_LT(glm::length(with[i].ambient - cpu[i]), 1e-5f) << shader << " vertex " << i;
      // No stream: no bent normal and no occlusion.
      EXPECT_EQ(without[i].ambient, vec4(0.0f, 0.0f, 0.0f, 1.0f)) << shader << " vertex " << i;
    }
  }
}

}  // namespace
