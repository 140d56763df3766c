// bench_draw_calls: what one draw call costs the GL, by the way it is issued. The
// same clusters (grid patches in view, `kTriangles` each) into a 640×360 target:
//
//   separate/uniforms     one vertex array per cluster, three uniforms and a glDrawElements
//                         each: GlStreamer before its buffer pages;
//   separate/base_instance one vertex array for all, per-draw data by base instance,
//                         one glDrawElementsInstancedBaseVertexBaseInstance each;
//   multi_draw_indirect   one vertex array, one glMultiDrawElementsIndirect for all;
//   probes/uniforms       occlusion probes: box uniforms, a query, 36 indices each;
//   probes/base_instance  the same with the box by base instance.
//
// Each iteration ends with glFinish, so the time includes the rasterizer's work.
// On llvmpipe the ratios say where the time goes; absolute times mean something only on a GPU.
#include <ictinus/gl/context.hpp>
#include <ictinus/gl/objects.hpp>
#include <ictinus/gl/program.hpp>

#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <vector>

namespace {

using namespace ictinus;

constexpr int kSide = 16;                      // grid cells per side
constexpr int kTriangles = 2 * kSide * kSide;  // 512, about the demo's mean per draw
constexpr int kVertices = (kSide + 1) * (kSide + 1);

struct IndirectCommand {
  GLuint count, instance_count, first_index;
  GLint base_vertex;
  GLuint base_instance;
};

const char* kVertex = R"(#version 450 core
layout(location = 0) in vec2 in_position;
layout(location = 1) in vec4 in_draw;  // per draw: offset xy, scale z
layout(location = 0) uniform vec4 u_draw;
layout(location = 1) uniform int u_by_instance;
out vec3 v_color;
void main() {
  vec4 d = u_by_instance != 0 ? in_draw : u_draw;
  v_color = vec3(fract(d.xy * 7.0), 0.5);
  gl_Position = vec4(d.xy + in_position * d.z, 0.5 + 0.4 * d.w, 1.0);
}
)";
const char* kFragment = R"(#version 450 core
in vec3 v_color;
out vec4 color;
void main() { color = vec4(v_color, 1.0); }
)";

struct Scene {
  std::unique_ptr<gl::Context> context;
  std::optional<gl::Framebuffer> target;
  gl::Program program;
  gl::Buffer vertices, indices, draws, commands;
  gl::VertexArray shared;                 // all clusters in one buffer, per-draw data by base instance
  std::vector<gl::VertexArray> separate;  // one vertex array per cluster (each its own buffers)
  std::vector<gl::Buffer> separate_buffers;
  std::vector<vec4> draw_data;
  std::vector<gl::Query> queries;
  int clusters = 0;
};

Scene* scene_for(int clusters) {
  static std::unique_ptr<Scene> s;
  if (s && s->clusters == clusters) return s.get();
  if (!s) {
    s = std::make_unique<Scene>();
    auto context = gl::Context::create({.headless = true, .debug = false});
    if (!context) {
      std::fprintf(stderr, "bench_draw_calls: %s\n", context.error().message.c_str());
      std::exit(1);
    }
    s->context = std::move(*context);
    auto target = gl::Framebuffer::create(640, 360);
    s->target.emplace(std::move(*target));
    const auto dir = std::filesystem::temp_directory_path() / "ictinus_bench_draw_calls";
    std::filesystem::create_directories(dir / "bench");
    std::ofstream(dir / "bench" / "draw.vert") << kVertex;
    std::ofstream(dir / "bench" / "draw.frag") << kFragment;
    const gl::ShaderStage stages[] = {{GL_VERTEX_SHADER, "bench/draw.vert"}, {GL_FRAGMENT_SHADER, "bench/draw.frag"}};
    const std::filesystem::path dirs[] = {dir};
    auto program = gl::Program::load(stages, {}, dirs);
    if (!program) {
      std::fprintf(stderr, "bench_draw_calls: %s\n", program.error().message.c_str());
      std::exit(1);
    }
    s->program = std::move(*program);
  }
  s->clusters = clusters;
  std::vector<vec2> grid;
  for (int y = 0; y <= kSide; ++y)
    for (int x = 0; x <= kSide; ++x) grid.push_back(vec2(x, y) / float(kSide));
  std::vector<std::uint32_t> cell;
  for (int y = 0; y < kSide; ++y)
    for (int x = 0; x < kSide; ++x) {
      const std::uint32_t i = std::uint32_t(y * (kSide + 1) + x), r = i + 1, u = i + kSide + 1;
      for (std::uint32_t v : {i, r, u, r, u + 1, u}) cell.push_back(v);
    }
  // Every cluster its own copy, as resident buffers are.
  std::vector<vec2> all_vertices;
  std::vector<std::uint32_t> all_indices;
  std::vector<IndirectCommand> commands;
  s->draw_data.clear();
  const int row = 64;
  for (int c = 0; c < clusters; ++c) {
    commands.push_back({GLuint(cell.size()), 1, GLuint(all_indices.size()), GLint(all_vertices.size()), GLuint(c)});
    all_vertices.insert(all_vertices.end(), grid.begin(), grid.end());
    all_indices.insert(all_indices.end(), cell.begin(), cell.end());
    s->draw_data.push_back(vec4(-1.0f + 2.0f * float(c % row) / row, -1.0f + 2.0f * float((c / row) % row) / row,
                                2.0f / row, float(c) / float(clusters)));
  }
  s->vertices = gl::Buffer::of<vec2>(all_vertices);
  s->indices = gl::Buffer::of<std::uint32_t>(all_indices);
  s->draws = gl::Buffer::of<vec4>(s->draw_data);
  s->commands = gl::Buffer::of<IndirectCommand>(commands);
  s->shared = gl::VertexArray::create();
  const GLuint vao = s->shared.id();
  glVertexArrayVertexBuffer(vao, 0, s->vertices.id(), 0, sizeof(vec2));
  glVertexArrayVertexBuffer(vao, 1, s->draws.id(), 0, sizeof(vec4));
  glVertexArrayBindingDivisor(vao, 1, 1);
  for (GLuint a : {0u, 1u}) {
    glEnableVertexArrayAttrib(vao, a);
    glVertexArrayAttribFormat(vao, a, a == 0 ? 2 : 4, GL_FLOAT, GL_FALSE, 0);
    glVertexArrayAttribBinding(vao, a, a);
  }
  glVertexArrayElementBuffer(vao, s->indices.id());
  s->separate.clear();
  s->separate_buffers.clear();
  s->queries.clear();
  for (int c = 0; c < clusters; ++c) {
    s->separate_buffers.push_back(gl::Buffer::of<vec2>(grid));
    s->separate_buffers.push_back(gl::Buffer::of<std::uint32_t>(cell));
    gl::VertexArray v = gl::VertexArray::create();
    glVertexArrayVertexBuffer(v.id(), 0, s->separate_buffers[std::size_t(2 * c)].id(), 0, sizeof(vec2));
    glEnableVertexArrayAttrib(v.id(), 0);
    glVertexArrayAttribFormat(v.id(), 0, 2, GL_FLOAT, GL_FALSE, 0);
    glVertexArrayAttribBinding(v.id(), 0, 0);
    glVertexArrayElementBuffer(v.id(), s->separate_buffers[std::size_t(2 * c + 1)].id());
    s->separate.push_back(std::move(v));
    s->queries.push_back(gl::Query::create(GL_ANY_SAMPLES_PASSED));
  }
  return s.get();
}

void begin(Scene& s, bool by_instance) {
  s.target->bind();
  glEnable(GL_DEPTH_TEST);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  s.program.set(1, by_instance ? 1 : 0);
  s.program.use();
}

// Microseconds per cluster draw: the iteration's time over its clusters.
void per_draw_counter(benchmark::State& state, const Scene& s) {
  state.counters["us_per_draw"] = benchmark::Counter(
      double(s.clusters), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void separate_uniforms(benchmark::State& state) {
  Scene& s = *scene_for(int(state.range(0)));
  for (auto _ : state) {
    begin(s, false);
    for (int c = 0; c < s.clusters; ++c) {
      s.program.set(0, s.draw_data[std::size_t(c)]);
      glBindVertexArray(s.separate[std::size_t(c)].id());
      glDrawElements(GL_TRIANGLES, 3 * kTriangles, GL_UNSIGNED_INT, nullptr);
    }
    glFinish();
  }
  per_draw_counter(state, s);
}

void separate_base_instance(benchmark::State& state) {
  Scene& s = *scene_for(int(state.range(0)));
  for (auto _ : state) {
    begin(s, true);
    glBindVertexArray(s.shared.id());
    for (int c = 0; c < s.clusters; ++c)
      glDrawElementsInstancedBaseVertexBaseInstance(
          GL_TRIANGLES, 3 * kTriangles, GL_UNSIGNED_INT,
          reinterpret_cast<const void*>(std::uintptr_t(c) * 3 * kTriangles * sizeof(std::uint32_t)), 1, c * kVertices,
          GLuint(c));
    glFinish();
  }
  per_draw_counter(state, s);
}

void multi_draw_indirect(benchmark::State& state) {
  Scene& s = *scene_for(int(state.range(0)));
  for (auto _ : state) {
    begin(s, true);
    glBindVertexArray(s.shared.id());
    glBindBuffer(GL_DRAW_INDIRECT_BUFFER, s.commands.id());
    glMultiDrawElementsIndirect(GL_TRIANGLES, GL_UNSIGNED_INT, nullptr, s.clusters, 0);
    glBindBuffer(GL_DRAW_INDIRECT_BUFFER, 0);
    glFinish();
  }
  per_draw_counter(state, s);
}

// Probes: the first two triangles of each cluster stand in for its box's 12 (36 indices).
void probes(benchmark::State& state, bool by_instance) {
  Scene& s = *scene_for(int(state.range(0)));
  for (auto _ : state) {
    begin(s, by_instance);
    glBindVertexArray(s.shared.id());
    glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    glDepthMask(GL_FALSE);
    for (int c = 0; c < s.clusters; ++c) {
      if (!by_instance) s.program.set(0, s.draw_data[std::size_t(c)]);
      glBeginQuery(GL_ANY_SAMPLES_PASSED, s.queries[std::size_t(c)].id());
      glDrawElementsInstancedBaseVertexBaseInstance(GL_TRIANGLES, 36, GL_UNSIGNED_INT, nullptr, 1, 0, GLuint(c));
      glEndQuery(GL_ANY_SAMPLES_PASSED);
    }
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glDepthMask(GL_TRUE);
    glFinish();
  }
  per_draw_counter(state, s);
}

void probes_uniforms(benchmark::State& state) { probes(state, false); }
void probes_base_instance(benchmark::State& state) { probes(state, true); }

}  // namespace

BENCHMARK(separate_uniforms)->Arg(2048)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(separate_base_instance)->Arg(2048)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(multi_draw_indirect)->Arg(2048)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(probes_uniforms)->Arg(2048)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(probes_base_instance)->Arg(2048)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
