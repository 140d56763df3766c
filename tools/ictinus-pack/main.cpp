// ictinus-pack: mesh -> progressive-buffer package (.ipb), a thin main over
// pipeline::pack_scene (charts, LOD chain, bake, CBH, atlas, package).
//
//   ictinus-pack MESH -o OUT.ipb [--lods N] [--cluster-triangles N] [--threads N] [--report report.json]
//                [--textures [--texels N] [--max-texture-size N] [--several-charts] [--material
//                auto|marble|vertex-colors|texture] [--ao-texture RAYS]]
//
// --textures parametrizes every LOD 0 cluster as a straight-boundary chart
// (pb_texture), builds the LOD chain with those chart UVs, bakes the per-cluster
// textures and writes them into the package as one texture chunk per (cluster,
// LOD) (what streaming_sample --textured streams; docs/streaming.md) and also
// beside it as OUT.ipt (format in docs/pb_texture.md), for pb_texture_sample and
// engines that take pb_texture alone; the report then also has per-chart L2
// stretch, flipped UV triangles per LOD and the atlas efficiency. --ao-texture
// RAYS also bakes each cluster's half-resolution ambient occlusion texture
// (pb_texture's ClusterTexture::occlusion) with shlight's Embree ray caster,
// RAYS cosine-weighted rays per AO texel.
//
// --max-memory MB packs out of core (pipeline/out_of_core.hpp): the mesh is
// streamed, cut into cells sized from MB, each cell built on its own (--jobs N at
// once, in processes of their own, as many as MB holds) with its cut vertices locked, and
// the cells merged into the package; whenever the option is given (for .ply .obj
// .off, and glTF that fits; other files are loaded in core with a warning). Its
// work folder goes beside OUT and is removed. --textures bakes each cell's charts
// into the package (no .ipt beside it). --bent-normals and --ao-texture cast each
// cell's rays against the cell and its halo (the other cells' triangles within
// --ao-distance METRES of it), so out of core they need --ao-distance.
// Both paths print and report (JSON
// "peak_memory_bytes", "seconds") the peak resident memory and the time.
//
// The out-of-core pack as commands, for a farm (docs/scale_out.md):
//   ictinus-pack plan MESH -o WORK [--max-memory MB] [--cell-triangles N] [--textures ...]
//                     [--bent-normals N [--ao-texture N] --ao-distance METRES]
//   ictinus-pack cell WORK I          (I = 0 .. cells - 1; idempotent)
//   ictinus-pack settle WORK          (optional: prints the cells to build again; until it prints none)
//   ictinus-pack merge WORK -o OUT.ipb
//
// Progress goes to stderr as one rewritten line per stage; on bad input it prints
// one line naming the file and the problem and exits 1.
#include <ictinus/core/lod.hpp>
#include <ictinus/core/memory.hpp>
#include <ictinus/core/output_file.hpp>
#include <ictinus/pipeline/pack_scene.hpp>
#include <ictinus/streaming/package.hpp>

#include "slurm.hpp"

#include <CLI/CLI.hpp>
#include <cli.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>

namespace {

using namespace ictinus;
using namespace ictinus::pb_geometry;

nlohmann::json to_json(const BuildReport& report, int lod_count, float max_cluster_radius, float s) {
  nlohmann::json clusters = nlohmann::json::array();
  for (const BuildReport::Cluster& c : report.clusters) {
    nlohmann::json lods = nlohmann::json::array();
    for (const BuildReport::Lod& l : c.lods)
      lods.push_back({{"vertices", l.vertices}, {"triangles", l.triangles}, {"acmr", l.acmr}, {"atvr", l.atvr}});
    clusters.push_back({{"id", c.id}, {"radius", c.radius}, {"lods", lods}});
  }
  return {
      {"input", {{"vertices", report.input_vertices}, {"triangles", report.input_triangles}}},
      {"lod_count", lod_count},
      {"clusters", clusters},
      {"seconds",
       {{"clustering", report.clustering_seconds},
        {"charts", report.chart_seconds},
        {"simplification", report.simplification_seconds},
        {"buffers", report.buffer_seconds},
        {"total", report.total_seconds}}},
      {"peak_memory_bytes", report.peak_memory_bytes},
      {"max_cluster_radius", max_cluster_radius},
      {"lod_bands", {{"s", s}, {"min_k", LodBands::min_k(max_cluster_radius, s)}}},
  };
}

// The texture half of the report: what a reader of the package can re-check.
nlohmann::json texture_json(const pipeline::PackReport& packed) {
  nlohmann::json per_chart = nlohmann::json::array();
  double improvement = 0.0;
  for (const pipeline::PackReport::Chart& chart : packed.charts) {
    per_chart.push_back({{"cluster", chart.cluster},
                         {"triangles", chart.triangles},
                         {"corners", chart.corners},
                         {"stretch_initial", chart.stretch_initial},
                         {"stretch", chart.stretch},
                         {"levels", chart.levels},
                         {"split", chart.split},
                         {"stretch_before_split", chart.stretch_before_split},
                         {"texture_size", chart.texture_size}});
    improvement += chart.stretch_initial > 0.0 ? 1.0 - chart.stretch / chart.stretch_initial : 0.0;
  }
  return {{"charts", per_chart},
          {"input_clusters", packed.input_clusters},
          {"clusters", packed.chart_clusters},
          {"stretch_split_rounds", packed.stretch_split_rounds},
          {"mean_stretch_reduction", packed.charts.empty() ? 0.0 : improvement / double(packed.charts.size())},
          {"flipped_uv_triangles_per_lod", packed.flipped_uv_triangles},
          {"atlas_efficiency", packed.texture_efficiency},
          {"texels_per_lod", packed.texels},
          {"seconds", {{"charts", packed.chart_seconds}, {"baking", packed.bake_seconds}}}};
}

int fail(const std::string& message) {
  std::fprintf(stderr, "ictinus-pack: %s\n", message.c_str());
  return 1;
}

nlohmann::json package_json(const streaming::WriteReport& written, std::size_t input_triangles, bool quantized) {
  nlohmann::json kinds = nlohmann::json::object();
  for (int k = 0; k < streaming::kChunkKinds; ++k)
    kinds[streaming::to_string(streaming::ChunkKind(k))] = written.bytes_per_kind[k];
  return {{"file_bytes", written.file_bytes},
          {"raw_bytes", written.raw_bytes},
          {"chunks", written.chunks},
          {"quantized", quantized},
          {"bytes_per_input_triangle", double(written.file_bytes) / double(std::max<std::size_t>(input_triangles, 1))},
          // Without the texture chunks: the geometry's share (the ~14 B/triangle goal).
          {"geometry_bytes_per_input_triangle",
           double(written.file_bytes - written.bytes_per_kind[int(streaming::ChunkKind::kTexture)] -
                  written.bytes_per_kind[int(streaming::ChunkKind::kTextureOcclusion)] -
                  written.bytes_per_kind[int(streaming::ChunkKind::kCbhAtlas)]) /
               double(std::max<std::size_t>(input_triangles, 1))},
          {"bytes_per_kind", kinds}};
}

nlohmann::json frame_json(const SourceFrame& f) {
  return {{"up", std::string(to_string(f.up))}, {"meters_per_unit", f.meters_per_unit}};
}

nlohmann::json repaired_json(const ManifoldRepair& r) {
  return {{"duplicate_triangles", r.duplicate_triangles},
          {"split_vertices", r.split_vertices},
          {"detached_triangles", r.detached_triangles}};
}

// The plan's and a cell's figures, as the work folder keeps them.
nlohmann::json plan_json(const pipeline::PlanReport& r) { return nlohmann::json::parse(pipeline::to_json(r)); }
nlohmann::json cell_json(const pipeline::CellReport& r) { return nlohmann::json::parse(pipeline::to_json(r)); }

// The out-of-core pack's report: the in-core report's keys (per cluster and LOD,
// from the merged package), plus the plan and every cell.
nlohmann::json out_of_core_json(const pipeline::OutOfCoreReport& r) {
  nlohmann::json json = to_json(r.build, r.lod_count, r.max_cluster_radius, 0.5f);
  nlohmann::json cells = nlohmann::json::array();
  for (const pipeline::CellReport& c : r.cells) cells.push_back(cell_json(c));
  json["mode"] = "out-of-core";
  json["input"]["welded_vertices"] = r.plan.welded_vertices;
  json["input"]["removed_degenerate"] = r.plan.removed_degenerate;
  json["repaired"] = repaired_json(r.repaired);
  json["seams"] = {{"scheduled_collapses", r.plan.seam_collapses},
                   {"moved_ears", r.plan.moved_ears},
                   {"fixed_vertices", r.seam_exceptions},
                   {"settling_rounds", r.seam_rounds}};
  json["cluster_count"] = r.clusters;
  json["lod_triangles"] = r.lod_triangles;
  json["seconds"] = {{"plan", r.plan.total_seconds},
                     {"cells", r.cells_seconds},
                     {"merge", r.merge_seconds},
                     {"total", r.total_seconds}};
  json["peak_memory_bytes"] = r.peak_memory_bytes;
  json["max_memory_bytes"] = r.max_memory_bytes;
  json["jobs"] = r.jobs;
  json["plan"] = plan_json(r.plan);
  json["cells"] = cells;
  json["package"] = package_json(r.package, r.plan.input_triangles, r.quantized);
  return json;
}

Result<void> write_report(const std::string& path, const nlohmann::json& json) {
  if (path.empty()) return {};
  return write_file(path, json.dump(2) + "\n");
}

// --textures and its options: one set for the one-command form and `plan`.
struct TextureFlags {
  bool textures = false;
  pb_texture::ChartOptions charts;
  std::string material = "auto";
  pb_texture::MaterialSource source() const {
    return material == "marble"          ? pb_texture::MaterialSource::kMarble
           : material == "vertex-colors" ? pb_texture::MaterialSource::kVertexColors
           : material == "texture"       ? pb_texture::MaterialSource::kBaseColorTexture
                                         : pb_texture::MaterialSource::kAuto;
  }
};

void add_texture_options(CLI::App& app, TextureFlags& flags) {
  app.add_flag("--textures", flags.textures,
               "straight-boundary charts + baked per-cluster textures, written into the package (and, in core, "
               "as OUT.ipt)");
  app.add_option("--texels", flags.charts.texture.texel_budget,
                 "with --textures: about this many LOD 0 texels over all clusters")
      ->check(CLI::Range(std::int64_t(1024), std::int64_t(1) << 30));
  app.add_option("--max-texture-size", flags.charts.texture.max_size,
                 "with --textures: largest cluster texture side (a power of two); a cluster of many charts may "
                 "need more than the default")
      ->check(CLI::IsMember({16, 32, 64, 128, 256, 512, 1024, 2048, 4096, 8192}));
  app.add_flag("--several-charts", flags.charts.several_charts_per_cluster,
               "with --textures: a cluster that is not a disk keeps its triangles, its charts packed into its one "
               "texture (instead of one cluster per chart): for scenes of many small closed parts");
  app.add_option("--material", flags.material, "with --textures: auto, marble, vertex-colors or texture")
      ->check(CLI::IsMember({"auto", "marble", "vertex-colors", "texture"}));
}

// --bent-normals, --ao-texture and --ao-distance: one set for the one-command form and `plan`.
struct AoFlags {
  int bent_normal_rays = 0, ao_texture_rays = 0;
  float distance = 0.0f;
  bool any() const { return bent_normal_rays > 0 || ao_texture_rays > 0; }
};

void add_ao_options(CLI::App& app, AoFlags& flags) {
  app.add_option("--bent-normals", flags.bent_normal_rays,
                 "bake per-vertex bent normals and ambient occlusion with this many rays (shlight, Embree) into "
                 "the progressive buffers' ambient stream (0: none)")
      ->check(CLI::Range(0, 1 << 16));
  app.add_option("--ao-texture", flags.ao_texture_rays,
                 "with --textures: bake half-resolution ambient occlusion textures with this many rays per texel "
                 "(shlight, Embree; 0: none)")
      ->check(CLI::Range(0, 1 << 16));
  app.add_option("--ao-distance", flags.distance,
                 "AO rays stop at this many metres (0: unbounded); out of core it is needed, the reach of each "
                 "cell's halo (the other cells' triangles its rays can hit)")
      ->check(CLI::Range(0.0f, 1e30f));
}

// One line when the out-of-core pack is asked for AO without a bounded reach.
std::optional<std::string> check_ao_distance(const AoFlags& flags, const char* option) {
  if (flags.any() && !(flags.distance > 0.0f))
    return std::string(option) +
           ": --bent-normals and --ao-texture need --ao-distance METRES out of core (each cell casts against the "
           "triangles within that reach)";
  return std::nullopt;
}

// ---- the three steps ------------------------------------------------------------

int plan_main(int argc, char** argv) {
  CLI::App app{
      "Step 1 of the out-of-core pack: scans MESH once and writes its cells and a job list (plan.json) "
      "into WORK. Then `ictinus-pack cell WORK I` for each cell, then `ictinus-pack merge WORK -o OUT`.",
      "ictinus-pack plan"};
  cli::show_defaults(app);
  std::string input, work, report_path;
  pipeline::OutOfCoreOptions options;
  std::uint64_t max_memory_mb = 1500;
  bool lossless = false;
  app.add_option("mesh", input, "input mesh (.ply .obj .off .gltf .glb)")->required();
  app.add_option("-o,--output", work, "the work folder (created; a plan there is replaced)")->required();
  app.add_option("--max-memory", max_memory_mb,
                 "MB for the plan's passes (a quarter of it) and for one cell's build: cells are sized from it (at "
                 "most 1M triangles)")
      ->check(CLI::Range(std::uint64_t(64), std::uint64_t(1) << 24));
  app.add_option("--cell-triangles", options.cell_triangles, "triangles per cell (0: from --max-memory)")
      ->check(CLI::Range(std::size_t(0), std::size_t(1) << 31));
  app.add_option("--lods", options.build.lod_count, "static buffers per cluster")->check(CLI::Range(1, 16));
  app.add_option("--cluster-triangles", options.build.cluster_triangles, "at most this many triangles per cluster")
      ->check(CLI::Range(16, 1 << 30));
  app.add_flag("--lossless", lossless, "store vertices as 32-byte floats instead of quantized");
  app.add_option("--report", report_path, "write the plan's figures as JSON");
  TextureFlags texture_flags;
  add_texture_options(app, texture_flags);
  AoFlags ao_flags;
  add_ao_options(app, ao_flags);
  cli::add_source_frame(app, options.frame, "the input's");
  if (auto exit = cli::parse(app, argc, argv)) return *exit;
  if (ao_flags.ao_texture_rays > 0 && !texture_flags.textures)
    return fail("--ao-texture: needs --textures (it bakes into their atlas)");
  if (auto bad = check_ao_distance(ao_flags, "plan")) return fail(*bad);
  if (auto bad = cli::check_output_folder("-o", work, {input})) return fail(*bad);
  if (!report_path.empty())
    if (auto bad = cli::check_output("--report", report_path, {input})) return fail(*bad);
  options.max_memory_bytes = max_memory_mb << 20;
  options.write.quantize = !lossless;
  options.textures = texture_flags.textures;
  options.charts = texture_flags.charts;
  options.material = texture_flags.source();
  options.bent_normals.rays_per_vertex = ao_flags.bent_normal_rays;
  options.bent_normals.max_distance = ao_flags.distance;
  options.ao_texture_rays = ao_flags.ao_texture_rays;
  auto planned = pipeline::plan_cells(input, work, options, Reporter::stderr_reporter(LogLevel::kWarning, true));
  if (!planned) return fail(planned.error().message);
  if (auto written = write_report(report_path, plan_json(*planned)); !written) return fail(written.error().message);
  std::fprintf(stderr, "%s: %zu triangles -> %zu cells (largest %zu triangles), %.2f s, peak %.0f MB\n", work.c_str(),
               planned->input_triangles, planned->cells, planned->largest_cell, planned->total_seconds,
               double(planned->peak_memory_bytes) / 1048576.0);
  std::printf("%zu\n", planned->cells);  // for scripts: the cell count
  return 0;
}

int cell_main(int argc, char** argv) {
  CLI::App app{
      "Step 2 of the out-of-core pack: builds cell I of the plan in WORK (0-based). A cell already built "
      "is not built again; a cell killed half-way leaves nothing and is simply run again.",
      "ictinus-pack cell"};
  cli::show_defaults(app);
  std::string work, report_path;
  std::uint32_t cell = 0;
  int threads = 0;
  app.add_option("work", work, "the work folder of ictinus-pack plan")->required();
  app.add_option("cell", cell, "the cell, 0 to cells - 1")->required();
  app.add_option("--threads", threads, "worker threads (0: all cores)")->check(CLI::Range(0, 1024));
  app.add_option("--report", report_path, "write the cell's figures as JSON");
  if (auto exit = cli::parse(app, argc, argv)) return *exit;
  auto built = pipeline::build_cell(work, cell, threads, Reporter::stderr_reporter(LogLevel::kWarning, true));
  if (!built) return fail(built.error().message);
  if (auto written = write_report(report_path, cell_json(*built)); !written) return fail(written.error().message);
  std::fprintf(stderr, "%s: cell %u: %zu triangles -> %zu clusters, %.2f s, peak %.0f MB\n", work.c_str(), cell,
               built->triangles, built->clusters, built->seconds, double(built->peak_memory_bytes) / 1048576.0);
  return 0;
}

int settle_main(int argc, char** argv) {
  CLI::App app{
      "Between steps 2 and 3 of the out-of-core pack, to build the cells again on a farm rather than in the merge: "
      "one round of settling the seams (a seam vertex whose collapse a cell refused is fixed, and its seam scheduled "
      "again without it). Prints the cells "
      "to build again on one line (empty once settled): run `ictinus-pack cell WORK I` for each, then settle again "
      "until it prints none. The merge settles whatever is left, one cell after another.",
      "ictinus-pack settle"};
  std::string work;
  app.add_option("work", work, "the work folder of ictinus-pack plan, every cell built")->required();
  if (auto exit = cli::parse(app, argc, argv)) return *exit;
  auto settled = pipeline::settle_cells(work, Reporter::stderr_reporter(LogLevel::kWarning, true));
  if (!settled) return fail(settled.error().message);
  std::string cells;
  for (std::uint32_t c : settled->rebuild) cells += (cells.empty() ? "" : " ") + std::to_string(c);
  if (cells.empty())
    std::fprintf(stderr, "%s: seams settled (%zu seam vertices fixed)\n", work.c_str(), settled->exceptions);
  else
    std::fprintf(stderr, "%s: %zu seam vertices fixed, %zu cells to build again, then settle again\n", work.c_str(),
                 settled->fixed, settled->rebuild.size());
  std::printf("%s\n", cells.c_str());  // for scripts: the cells to build again
  return 0;
}

int merge_main(int argc, char** argv) {
  CLI::App app{"Step 3 of the out-of-core pack: merges every cell of the plan in WORK into the package OUT.",
               "ictinus-pack merge"};
  cli::show_defaults(app);
  std::string work, output, report_path;
  app.add_option("work", work, "the work folder of ictinus-pack plan")->required();
  app.add_option("-o,--output", output, "output package (.ipb)")->required();
  app.add_option("--report", report_path, "write a JSON report (the in-core report's keys, plus the plan and cells)");
  if (auto exit = cli::parse(app, argc, argv)) return *exit;
  auto plan = pipeline::read_plan(work);
  if (!plan) return fail(plan.error().message);
  if (auto bad = cli::check_output("-o", output, {plan->input.string()})) return fail(*bad);
  if (!report_path.empty())
    if (auto bad = cli::check_output("--report", report_path, {plan->input.string(), output})) return fail(*bad);
  auto merged = pipeline::merge_cells(work, output, Reporter::stderr_reporter(LogLevel::kWarning, true));
  if (!merged) return fail(merged.error().message);
  if (auto written = write_report(report_path, out_of_core_json(*merged)); !written)
    return fail(written.error().message);
  std::fprintf(stderr, "%s: %zu cells -> %zu clusters, %.2f s, peak %.0f MB\n", output.c_str(), merged->cells.size(),
               merged->clusters, merged->merge_seconds, double(merged->peak_memory_bytes) / 1048576.0);
  return 0;
}

// --slurm: the plan here, the cells and the merge as Slurm jobs (slurm.hpp).
int slurm_main(const std::string& input, const std::string& output, std::string work, const std::string& sbatch,
               const std::string& report_path, const pipeline::PackOptions& pack) {
  std::error_code ec;
  const std::filesystem::path out = std::filesystem::absolute(output, ec);
  if (work.empty()) work = (out.parent_path() / (out.stem().string() + ".work")).string();
  if (auto bad = cli::check_output_folder("--work", work, {input, output})) return fail(*bad);
  const pipeline::OutOfCoreOptions options = pipeline::out_of_core_options(pack);
  const Reporter reporter = Reporter::stderr_reporter(LogLevel::kInfo, true);
  auto planned = pipeline::plan_cells(input, work, options, reporter);
  if (!planned) return fail(planned.error().message);
  pack_tool::SlurmPack job;
  job.executable = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return fail(std::string("--slurm: cannot find this executable's path: ") + ec.message());
  job.work = std::filesystem::absolute(work, ec);
  job.output = out;
  job.cells = std::uint32_t(planned->cells);
  std::istringstream words(sbatch);
  for (std::string word; words >> word;) job.sbatch_options.push_back(word);
  if (!report_path.empty()) job.merge_arguments = {"--report", std::filesystem::absolute(report_path, ec).string()};
  job.settle = [&]() -> Result<std::vector<std::uint32_t>> {
    auto settled = pipeline::settle_cells(job.work, reporter);
    if (!settled) return settled.error();
    return std::move(settled->rebuild);
  };
  if (auto ran = pack_tool::run_slurm_pack(job, reporter); !ran) return fail(ran.error().message);
  std::fprintf(stderr, "%s: %zu triangles in %zu cells, built on Slurm; work folder %s (remove it when done)\n",
               output.c_str(), planned->input_triangles, planned->cells, work.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1) {
    const std::string_view step = argv[1];
    if (step == "plan") return plan_main(argc - 1, argv + 1);
    if (step == "cell") return cell_main(argc - 1, argv + 1);
    if (step == "settle") return settle_main(argc - 1, argv + 1);
    if (step == "merge") return merge_main(argc - 1, argv + 1);
  }
  CLI::App app{
      "Builds the progressive buffers of a mesh (Sander & Mitchell 2005) into a .ipb package.\n"
      "Out of core, as steps for a farm: ictinus-pack plan|cell|settle|merge --help.",
      "ictinus-pack"};
  cli::show_defaults(app);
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
  bool lossless = false;
  app.add_flag("--lossless", lossless, "store vertices as 32-byte floats instead of quantized (about 1.6x larger)");
  TextureFlags texture_flags;
  add_texture_options(app, texture_flags);
  AoFlags ao_flags;
  add_ao_options(app, ao_flags);
  const int& ao_texture_rays = ao_flags.ao_texture_rays;
  std::uint64_t max_memory_mb = 0;
  app.add_option("--max-memory", max_memory_mb,
                 "pack out of core within about this many MB, all jobs together: the mesh is streamed, cut into "
                 "cells sized from MB, built cell by cell and merged; always used when given")
      ->check(CLI::Range(std::uint64_t(64), std::uint64_t(1) << 24));
  std::size_t cell_triangles = 0;
  app.add_option("--cell-triangles", cell_triangles, "with --max-memory: triangles per cell (0: from MB)")
      ->check(CLI::Range(std::size_t(0), std::size_t(1) << 31));
  bool slurm = false;
  std::string sbatch, work;
  app.add_flag("--slurm", slurm,
               "with --max-memory: plan here, then build the cells as one Slurm array job, those the seams' settling "
               "lists again as array jobs, then merge in a job (sbatch), WORK and OUT on a filesystem the nodes share "
               "(docs/scale_out.md)");
  app.add_option("--sbatch", sbatch, "with --slurm: options given to every sbatch, e.g. \"--partition=big --mem=8G\"");
  app.add_option("--work", work, "with --slurm: the work folder (default: OUT's folder/OUT-stem.work)");
  int jobs = 1;
  app.add_option("--jobs", jobs,
                 "with --max-memory: cells built at once, each in a process of its own (as many as MB holds; the "
                 "package is the same whatever the number)")
      ->check(CLI::Range(1, 1024));
  pipeline::PackOptions pack;
  cli::add_source_frame(app, pack.frame, "the input's");  // the package records it
  if (auto exit = cli::parse(app, argc, argv)) return *exit;
  if (auto bad = cli::check_output("-o", output, {input})) return fail(*bad);
  if (!report_path.empty())
    if (auto bad = cli::check_output("--report", report_path, {input, output})) return fail(*bad);
  pack.build = options;
  pack.bent_normals.rays_per_vertex = ao_flags.bent_normal_rays;
  pack.bent_normals.max_distance = ao_flags.distance;
  const bool textures = texture_flags.textures;
  pack.textures = textures;
  pack.charts = texture_flags.charts;
  pack.material = texture_flags.source();
  pack.ao_texture_rays = ao_texture_rays;
  pack.quantize = !lossless;
  pack.max_memory_bytes = max_memory_mb << 20;
  pack.jobs = jobs;
  pack.cell_triangles = cell_triangles;
  if (jobs > 1 && max_memory_mb == 0) return fail("--jobs: needs --max-memory (cells are an out-of-core build's)");
  if (cell_triangles > 0 && max_memory_mb == 0) return fail("--cell-triangles: needs --max-memory");
  if (slurm && max_memory_mb == 0) return fail("--slurm: needs --max-memory (each job's memory)");
  if (!slurm && (!sbatch.empty() || !work.empty()))
    return fail(!work.empty() ? "--work: needs --slurm" : "--sbatch: needs --slurm");
  if (ao_texture_rays > 0 && !textures) return fail("--ao-texture: needs --textures (it bakes into their atlas)");
  if (max_memory_mb > 0)
    if (auto bad = check_ao_distance(ao_flags, "--max-memory")) return fail(*bad);

  if (slurm) {
    return slurm_main(input, output, work, sbatch, report_path, pack);
  }

  auto packed = pipeline::pack_scene(input, output, pack, Reporter::stderr_reporter(LogLevel::kWarning, true));
  if (!packed) return fail(packed.error().message);
  if (packed->out_of_core) {
    const pipeline::OutOfCoreReport& ooc = packed->out_of_core_report;
    if (!report_path.empty()) {
      auto json = out_of_core_json(ooc);
      json["source_frame"] = frame_json(pack.frame);
      json["seconds"]["wall"] = packed->seconds;
      if (auto written = write_report(report_path, json); !written) return fail(written.error().message);
    }
    std::fprintf(stderr,
                 "%s: %zu triangles -> %zu cells, %zu clusters x %d LODs, max cluster radius %g, %.2f s, peak %.0f "
                 "MB (budget %llu MB, %d jobs; in core about %.0f MB)\n",
                 output.c_str(), ooc.plan.input_triangles, ooc.plan.cells, ooc.clusters, options.lod_count,
                 ooc.max_cluster_radius, ooc.total_seconds, double(ooc.peak_memory_bytes) / 1048576.0,
                 static_cast<unsigned long long>(max_memory_mb), jobs,
                 double(pipeline::estimate_in_core_bytes(ooc.plan.input_triangles)) / 1048576.0);
    return 0;
  }
  if (!report_path.empty()) {
    nlohmann::json json = to_json(packed->build, packed->lod_count, packed->max_cluster_radius, 0.5f);
    if (textures) json["textures"] = texture_json(*packed);
    if (textures) json["textures"]["ao_texture_rays"] = ao_texture_rays;
    json["mode"] = "in-core";
    json["source_frame"] = frame_json(pack.frame);
    json["repaired"] = repaired_json(packed->repaired);
    json["package"] = package_json(packed->package, packed->input_triangles, !lossless);
    json["peak_memory_bytes"] = peak_resident_bytes();  // the whole run, not only the build
    json["seconds"]["wall"] = packed->seconds;
    if (auto written = write_file(report_path, json.dump(2) + "\n"); !written) return fail(written.error().message);
  }
  std::fprintf(stderr, "%s: %zu triangles -> %zu clusters x %d LODs, max cluster radius %g, %.2f s, peak %.0f MB\n",
               output.c_str(), packed->input_triangles, packed->clusters, packed->lod_count, packed->max_cluster_radius,
               packed->seconds, double(peak_resident_bytes()) / 1048576.0);
  return 0;
}
