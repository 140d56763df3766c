// ictinus-pack: mesh -> progressive-buffer package (.ipb), a thin main over
// pb_geometry's build_progressive_mesh and write_package.
//
//   ictinus-pack MESH -o OUT.ipb [--lods N] [--cluster-triangles N] [--threads N] [--report report.json]
//
// Progress goes to stderr as one rewritten line per stage; on bad input it prints
// one line naming the file and the problem and exits 1.
#include <ictinus/core/mesh.hpp>
#include <ictinus/pb_geometry/build.hpp>
#include <ictinus/pb_geometry/lod.hpp>
#include <ictinus/pb_geometry/package.hpp>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <string>

namespace {

using namespace ictinus;
using namespace ictinus::pb_geometry;

nlohmann::json to_json(const BuildReport& report, const ProgressiveMesh& mesh, float s) {
  nlohmann::json clusters = nlohmann::json::array();
  for (const BuildReport::Cluster& c : report.clusters) {
    nlohmann::json lods = nlohmann::json::array();
    for (const BuildReport::Lod& l : c.lods)
      lods.push_back({{"vertices", l.vertices}, {"triangles", l.triangles}, {"acmr", l.acmr}, {"atvr", l.atvr}});
    clusters.push_back({{"id", c.id}, {"radius", c.radius}, {"lods", lods}});
  }
  return {
      {"input", {{"vertices", report.input_vertices}, {"triangles", report.input_triangles}}},
      {"lod_count", mesh.lod_count},
      {"clusters", clusters},
      {"seconds",
       {{"clustering", report.clustering_seconds},
        {"simplification", report.simplification_seconds},
        {"buffers", report.buffer_seconds},
        {"total", report.total_seconds}}},
      {"peak_memory_bytes", report.peak_memory_bytes},
      {"max_cluster_radius", mesh.max_cluster_radius},
      {"lod_bands", {{"s", s}, {"min_k", LodBands::min_k(mesh.max_cluster_radius, s)}}},
  };
}

int fail(const std::string& message) {
  std::fprintf(stderr, "ictinus-pack: %s\n", message.c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Builds the progressive buffers of a mesh (Sander & Mitchell 2005) into a .ipb package."};
  std::string input, output, report_path;
  BuildOptions options;
  app.add_option("mesh", input, "input mesh (.ply .obj .off .gltf .glb)")->required();
  app.add_option("-o,--output", output, "output package (.ipb)")->required();
  app.add_option("--lods", options.lod_count, "static buffers per cluster")->check(CLI::Range(1, 16));
  app.add_option("--cluster-triangles", options.cluster_triangles, "at most this many triangles per cluster")
      ->check(CLI::Range(16, 1 << 30));
  app.add_option("--threads", options.threads, "worker threads for per-cluster work (0: all cores)")
      ->check(CLI::Range(0, 1024));
  app.add_option("--report", report_path, "write a JSON report (sizes, ACMR/ATVR, times, memory, min k)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 1;  // --help is not an error; anything else exits 1
  }

  auto mesh = load_mesh(input, {}, Reporter::stderr_reporter());
  if (!mesh) return fail(mesh.error().message);

  BuildReport report;
  auto built = build_progressive_mesh(*mesh, options, Reporter::stderr_reporter(LogLevel::kWarning, true), &report);
  if (!built) return fail(input + ": " + built.error().message);

  if (auto written = write_package(output, *built); !written) return fail(written.error().message);
  if (!report_path.empty()) {
    std::ofstream out(report_path);
    out << to_json(report, *built, 0.5f).dump(2) << '\n';
    if (!out) return fail(report_path + ": cannot write the report");
  }
  std::fprintf(stderr, "%s: %zu triangles -> %zu clusters x %d LODs, max cluster radius %g, %.2f s\n", output.c_str(),
               report.input_triangles, built->clusters.size(), built->lod_count, built->max_cluster_radius,
               report.total_seconds);
  return 0;
}
