// ictinus-pack: mesh -> progressive-buffer package (.ipb), a thin main over
// pb_geometry's build_progressive_mesh, cbh's coarse buffer and streaming's
// chunked write_package (plus pb_texture's charts and textures with --textures).
//
//   ictinus-pack MESH -o OUT.ipb [--lods N] [--cluster-triangles N] [--threads N] [--report report.json]
//                [--textures [--texels N] [--material auto|marble|vertex-colors|texture]]
//
// --textures parametrizes every LOD 0 cluster as a straight-boundary chart
// (pb_texture), builds the LOD chain with those chart UVs, bakes the per-cluster
// textures and writes them beside the package as OUT.ipt (format in
// docs/pb_texture.md); the report then also has per-chart L2 stretch, flipped UV
// triangles per LOD and the atlas efficiency.
//
// Progress goes to stderr as one rewritten line per stage; on bad input it prints
// one line naming the file and the problem and exits 1.
#include <ictinus/cbh/build.hpp>
#include <ictinus/core/mesh.hpp>
#include <ictinus/pb_geometry/build.hpp>
#include <ictinus/pb_geometry/lod.hpp>
#include <ictinus/pb_texture/bake.hpp>
#include <ictinus/pb_texture/charts.hpp>
#include <ictinus/pb_texture/texture_package.hpp>

#include <ictinus/shlight/bake.hpp>
#include <ictinus/streaming/package.hpp>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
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
        {"charts", report.chart_seconds},
        {"simplification", report.simplification_seconds},
        {"buffers", report.buffer_seconds},
        {"total", report.total_seconds}}},
      {"peak_memory_bytes", report.peak_memory_bytes},
      {"max_cluster_radius", mesh.max_cluster_radius},
      {"lod_bands", {{"s", s}, {"min_k", LodBands::min_k(mesh.max_cluster_radius, s)}}},
  };
}

// The texture half of the report: what a reader of the package can re-check.
nlohmann::json texture_json(const ProgressiveMesh& mesh, const pb_texture::ChartSet& charts,
                            const pb_texture::TextureSet& textures) {
  nlohmann::json per_chart = nlohmann::json::array();
  double improvement = 0.0;
  for (std::size_t c = 0; c < charts.charts.size(); ++c) {
    const pb_texture::Chart& chart = charts.charts[c];
    per_chart.push_back({{"cluster", c},
                         {"triangles", chart.triangles.size()},
                         {"corners", chart.corners.size()},
                         {"stretch_initial", chart.stretch_initial},
                         {"stretch", chart.stretch},
                         {"texture_size", textures.clusters[c].size}});
    improvement += chart.stretch_initial > 0.0 ? 1.0 - chart.stretch / chart.stretch_initial : 0.0;
  }
  // Flipped UV triangles per LOD, counted from the buffers themselves.
  nlohmann::json flipped = nlohmann::json::array();
  for (int lod = 0; lod < mesh.lod_count; ++lod) {
    std::size_t count = 0;
    for (const Cluster& cluster : mesh.clusters) {
      const ClusterLod& l = cluster.lods[std::size_t(lod)];
      for (std::size_t i = 0; i < l.indices.size(); i += 3) {
        const PbVertex &a = l.fine[l.indices[i]], &b = l.fine[l.indices[i + 1]], &d = l.fine[l.indices[i + 2]];
        count += !((b.u - a.u) * (d.v - a.v) - (b.v - a.v) * (d.u - a.u) > 0.0f);
      }
    }
    flipped.push_back(count);
  }
  nlohmann::json texels = nlohmann::json::array();
  for (int lod = 0; lod < textures.lod_count; ++lod) texels.push_back(textures.texels(lod));
  return {{"charts", per_chart},
          {"input_clusters", charts.input_clusters},
          {"mean_stretch_reduction", charts.charts.empty() ? 0.0 : improvement / double(charts.charts.size())},
          {"flipped_uv_triangles_per_lod", flipped},
          {"atlas_efficiency", textures.efficiency()},
          {"texels_per_lod", texels},
          {"seconds", {{"charts", charts.seconds}, {"baking", textures.seconds}}}};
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
  bool textures = false, lossless = false;
  int ambient_rays = 0;
  app.add_option("--bent-normals", ambient_rays,
                 "bake per-vertex bent normals and ambient occlusion with this many rays (shlight, Embree) into "
                 "the progressive buffers' ambient stream (0: none)")
      ->check(CLI::Range(0, 1 << 16));
  app.add_flag("--lossless", lossless, "store vertices as 32-byte floats instead of quantized (about 1.6x larger)");
  pb_texture::BakeOptions bake;
  std::string material = "auto";
  app.add_flag("--textures", textures, "straight-boundary charts + baked per-cluster textures, written as OUT.ipt");
  app.add_option("--texels", bake.texel_budget, "with --textures: about this many LOD 0 texels over all clusters")
      ->check(CLI::Range(std::int64_t(1024), std::int64_t(1) << 30));
  app.add_option("--material", material, "with --textures: auto, marble, vertex-colors or texture")
      ->check(CLI::IsMember({"auto", "marble", "vertex-colors", "texture"}));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 1;  // --help is not an error; anything else exits 1
  }

  auto mesh = load_mesh(input, {}, Reporter::stderr_reporter());
  if (!mesh) return fail(mesh.error().message);

  BuildReport report;
  const Reporter progress = Reporter::stderr_reporter(LogLevel::kWarning, true);
  std::vector<vec4> ambient;
  if (ambient_rays > 0) {
    auto baked_ao =
        shlight::bake_ambient_occlusion(*mesh, {.rays_per_vertex = ambient_rays, .threads = options.threads}, progress);
    if (!baked_ao) return fail(input + ": " + baked_ao.error().message);
    for (std::size_t v = 0; v < baked_ao->bent_normals.size(); ++v)
      ambient.push_back(vec4(baked_ao->bent_normals[v], baked_ao->ambient_occlusion[v]));
    options.vertex_ambient = ambient;
  }
  auto charts = std::make_shared<pb_texture::ChartSet>();
  if (textures) {
    pb_texture::ChartOptions chart_options;
    chart_options.threads = options.threads;
    options.chart_uvs = pb_texture::chart_uv_provider(charts, chart_options, progress);
  }
  auto built = build_progressive_mesh(*mesh, options, progress, &report);
  if (!built) return fail(input + ": " + built.error().message);
  pb_texture::TextureSet baked;
  if (textures) {
    bake.lod_count = built->lod_count;
    bake.threads = options.threads;
    bake.material = material == "marble"          ? pb_texture::MaterialSource::kMarble
                    : material == "vertex-colors" ? pb_texture::MaterialSource::kVertexColors
                    : material == "texture"       ? pb_texture::MaterialSource::kBaseColorTexture
                                                  : pb_texture::MaterialSource::kAuto;
    auto set = pb_texture::bake_textures(*mesh, *charts, bake, progress);
    if (!set) return fail(input + ": " + set.error().message);
    baked = std::move(*set);
  }

  auto coarse = cbh::build_coarse_buffer(*built);
  if (!coarse) return fail(input + ": " + coarse.error().message);
  streaming::WriteOptions write_options;
  write_options.quantize = !lossless;
  auto written = streaming::write_package(output, *built, *coarse, write_options, progress);
  if (!written) return fail(written.error().message);
  if (textures) {
    const std::string texture_path = std::filesystem::path(output).replace_extension(".ipt").string();
    if (auto textures_written = pb_texture::write_texture_package(texture_path, baked); !textures_written)
      return fail(textures_written.error().message);
  }
  if (!report_path.empty()) {
    std::ofstream out(report_path);
    nlohmann::json json = to_json(report, *built, 0.5f);
    if (textures) json["textures"] = texture_json(*built, *charts, baked);
    nlohmann::json kinds = nlohmann::json::object();
    for (int k = 0; k < streaming::kChunkKinds; ++k)
      kinds[streaming::to_string(streaming::ChunkKind(k))] = written->bytes_per_kind[k];
    json["package"] = {{"file_bytes", written->file_bytes},
                       {"raw_bytes", written->raw_bytes},
                       {"chunks", written->chunks},
                       {"quantized", !lossless},
                       {"bytes_per_input_triangle",
                        double(written->file_bytes) / double(std::max<std::size_t>(report.input_triangles, 1))},
                       {"bytes_per_kind", kinds}};
    out << json.dump(2) << '\n';
    if (!out) return fail(report_path + ": cannot write the report");
  }
  std::fprintf(stderr, "%s: %zu triangles -> %zu clusters x %d LODs, max cluster radius %g, %.2f s\n", output.c_str(),
               report.input_triangles, built->clusters.size(), built->lod_count, built->max_cluster_radius,
               report.total_seconds);
  return 0;
}
