// ictinus-scene: generates the composite demo's default scene, a thin main over
// ictinus::scene::generate_parthenon.
//
//   ictinus-scene parthenon -o DIR [--triangles N] [--seed S] [--format ply|obj]
//
// Writes DIR/parthenon.ply (binary, positions, normals, colours) or parthenon.obj,
// and DIR/scene.json: the parts (name, kind, triangle and vertex ranges, bounds), the
// scene's bounds and a suggested flythrough in the camera-path format of
// samples/common/camera_path.hpp ("normalized": false, metres). On bad input it
// prints one line naming the option and the problem and exits 1.
#include <ictinus/core/mesh.hpp>
#include <ictinus/core/mesh_io.hpp>
#include <ictinus/core/output_file.hpp>
#include <ictinus/scene/parthenon.hpp>

#include <CLI/CLI.hpp>
#include <cli.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

namespace {

using namespace ictinus;
using namespace ictinus::scene;
using nlohmann::json;

int fail(const std::string& message) {
  std::fprintf(stderr, "ictinus-scene: %s\n", message.c_str());
  return 1;
}

const char* kDescription =
    "Procedural scenes for the Ictinus demo.\n"
    "\n"
    "  parthenon   a Doric octastyle peripteral temple at real size (stylobate 30.9 x 69.5 m,\n"
    "              8 x 17 fluted columns 10.43 m high with entasis, entablature with triglyphs\n"
    "              and metopes, pediments, cella, ruined roof, fallen drums and blocks) on the\n"
    "              Acropolis rock, weathered so it looks scanned, at a triangle budget (+-10%).\n"
    "\n"
    "Output: DIR/parthenon.ply (binary PLY: positions, normals, marble colours) or .obj, and\n"
    "DIR/scene.json (parts, triangle counts, bounds, and a camera path for --camera-path:\n"
    "\"normalized\": false, metres, +Y up, the temple's long axis along Z, east at +Z, north at +X).";

json vec(const vec3& v) { return json::array({v.x, v.y, v.z}); }

json bounds_json(const Aabb& b) { return {{"min", vec(b.min)}, {"max", vec(b.max)}}; }

// The scene module's flythrough in the camera-path format.
json camera_path() {
  json frames = json::array();
  for (const FlythroughKey& k : parthenon_flythrough())
    frames.push_back({{"time", k.time}, {"eye", vec(k.eye)}, {"target", vec(k.target)}, {"fov_y_deg", k.fov_y_deg}});
  return {{"normalized", false}, {"keyframes", frames}};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{kDescription, "ictinus-scene"};
  cli::show_defaults(app);
  app.require_subcommand(1);
  std::string out_dir, format = "ply";
  std::size_t triangles = ParthenonOptions{}.triangles;
  std::uint32_t seed = ParthenonOptions{}.seed;
  bool quiet = false;
  CLI::App* parthenon = app.add_subcommand("parthenon", "generate the procedural Parthenon");
  parthenon->add_option("-o,--output", out_dir, "output directory (created if missing)")->required();
  parthenon->add_option("--triangles", triangles, "triangle budget, met within 10%")
      ->default_val(triangles)
      ->check(CLI::Range(std::size_t(50000), std::size_t(200000000)));
  parthenon->add_option("--seed", seed, "seed of the weathering, chipping, rock and ruin jitter")->default_val(seed);
  parthenon->add_option("--format", format, "mesh file format: ply (binary) or obj")->default_val(format);
  parthenon->add_flag("-q,--quiet", quiet, "no progress bar");
  if (auto exit = cli::parse(app, argc, argv)) return *exit;
  if (format != "ply" && format != "obj") return fail("--format: expected ply or obj, got '" + format + "'");

  ParthenonOptions options;
  options.triangles = triangles;
  options.seed = seed;
  ParthenonReport report;
  const Reporter reporter = Reporter::stderr_reporter(LogLevel::kWarning, !quiet);
  auto mesh = generate_parthenon(options, reporter, &report);
  if (!mesh) return fail(mesh.error().message);

  const std::filesystem::path dir(out_dir);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return fail(out_dir + ": cannot create directory: " + ec.message());
  const std::filesystem::path mesh_path = dir / ("parthenon." + format);
  const auto save_start = std::chrono::steady_clock::now();
  if (auto saved = save_mesh(mesh_path, *mesh); !saved) return fail(saved.error().message);
  const double save_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - save_start).count();

  json parts = json::array();
  for (const ScenePart& p : report.parts)
    parts.push_back({{"name", p.name},
                     {"kind", to_string(p.kind)},
                     {"first_triangle", p.first_triangle},
                     {"triangles", p.triangle_count},
                     {"first_vertex", p.first_vertex},
                     {"vertices", p.vertex_count},
                     {"closed", p.closed},
                     {"bounds", bounds_json(p.bounds)}});
  json kinds = json::object();
  for (const ScenePart& p : report.parts) {
    json& k = kinds[to_string(p.kind)];
    if (k.is_null()) k = {{"parts", 0}, {"triangles", 0}};
    k["parts"] = k["parts"].get<std::size_t>() + 1;
    k["triangles"] = k["triangles"].get<std::size_t>() + p.triangle_count;
  }
  const json scene = {{"scene", "parthenon"},
                      {"mesh", mesh_path.filename().string()},
                      {"units", "metres, +Y up, long axis Z (east +Z, north +X)"},
                      {"seed", seed},
                      {"triangle_budget", triangles},
                      {"triangles", mesh->triangle_count()},
                      {"vertices", mesh->vertex_count()},
                      {"edge_length_m", report.edge_length},
                      {"generation_seconds", report.seconds},
                      {"write_seconds", save_seconds},
                      {"bounds", bounds_json(mesh->bounds())},
                      {"kinds", kinds},
                      {"parts", parts},
                      {"camera_path", camera_path()}};
  const std::filesystem::path json_path = dir / "scene.json";
  if (auto written = write_file(json_path, scene.dump(1) + "\n"); !written) return fail(written.error().message);
  std::printf("%s: %zu triangles, %zu vertices, %zu parts\n%s\n", mesh_path.string().c_str(), mesh->triangle_count(),
              mesh->vertex_count(), report.parts.size(), json_path.string().c_str());
  return 0;
}
