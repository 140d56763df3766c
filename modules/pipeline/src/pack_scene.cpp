// The whole preprocess in one order: see include/ictinus/pipeline/pack_scene.hpp.
#include <ictinus/pipeline/pack_scene.hpp>
#include <ictinus/pipeline/package_io.hpp>

#include <ictinus/cbh/build.hpp>
#include <ictinus/core/mesh_io.hpp>
#include <ictinus/core/output_file.hpp>
#include <ictinus/pb_texture/pack.hpp>
#include <ictinus/pb_texture/texture_package.hpp>
#include <ictinus/shlight/bake.hpp>

#include <chrono>
#include <optional>
#include <string>
#include <system_error>

namespace ictinus::pipeline {
namespace {

using namespace pb_geometry;

std::vector<std::size_t> flipped_uv_triangles(const ProgressiveMesh& mesh) {
  std::vector<std::size_t> flipped;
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
  return flipped;
}

void collect_chart_report(const pb_texture::ChartSet& charts, const pb_texture::TextureSet& textures,
                          PackReport& report) {
  if (textures.clusters.empty()) return;
  for (std::size_t c = 0; c < charts.charts.size(); ++c) {
    const pb_texture::Chart& chart = charts.charts[c];
    const std::uint32_t cluster = charts.chart_cluster[c];
    report.charts.push_back({cluster, chart.triangles.size(), chart.corners.size(), chart.stretch_initial,
                             chart.stretch, chart.stretch_unsplit, chart.levels, chart.split,
                             textures.clusters[cluster].size});
  }
  report.input_clusters = charts.input_clusters;
  report.chart_clusters = charts.cluster_count();
  report.stretch_split_rounds = charts.split_rounds;
  report.chart_seconds = charts.seconds;
  for (int lod = 0; lod < textures.lod_count; ++lod) report.texels.push_back(textures.texels(lod));
  report.texture_efficiency = textures.efficiency();
  report.bake_seconds = textures.seconds;
}

Result<void> check_options(const PackOptions& options) {
  if (options.ao_texture_rays > 0 && !options.textures)
    return make_error("pack options", "ao_texture_rays needs textures (it bakes into their atlas)");
  if (options.bent_normals.rays_per_vertex < 0 || options.ao_texture_rays < 0)
    return make_error("pack options", "ray counts must be >= 0");
  return {};
}

Result<PackReport> pack_out_of_core_scene(const std::filesystem::path& input, const std::filesystem::path& output,
                                          const PackOptions& options, const Reporter& reporter) {
  OutOfCoreOptions ooc = out_of_core_options(options);
  ooc.temp_directory = output.parent_path().empty() ? std::filesystem::path(".") : output.parent_path();
  if (options.textures && options.texture_package)
    reporter.info(output.string() + ": out of core, the textures go into the package only (no .ipt beside it)");
  auto packed = pack_out_of_core(input, output, ooc, reporter);
  if (!packed) return packed.error();
  PackReport report;
  report.out_of_core = true;
  report.input_vertices = packed->plan.input_vertices;
  report.input_triangles = packed->plan.input_triangles;
  report.repaired = packed->repaired;
  report.clusters = packed->clusters;
  report.lod_count = options.build.lod_count;
  report.max_cluster_radius = packed->max_cluster_radius;
  report.package = packed->package;
  report.out_of_core_report = std::move(*packed);
  return report;
}

}  // namespace

OutOfCoreOptions out_of_core_options(const PackOptions& options) {
  OutOfCoreOptions ooc;
  ooc.max_memory_bytes = options.max_memory_bytes;
  ooc.jobs = options.jobs;
  ooc.cell_triangles = options.cell_triangles;
  ooc.textures = options.textures;
  ooc.charts = options.charts;
  ooc.material = options.material;
  ooc.build = options.build;
  ooc.write.quantize = options.quantize;
  ooc.frame = options.frame;
  ooc.bent_normals = options.bent_normals;
  ooc.ao_texture_rays = options.ao_texture_rays;
  return ooc;
}

Result<PackReport> pack_scene(const std::filesystem::path& input, const std::filesystem::path& output,
                              const PackOptions& options, const Reporter& reporter) {
  const auto start = std::chrono::steady_clock::now();
  if (auto valid = check_options(options); !valid) return valid.error();
  const std::string subject = input.string();
  // The package (or the .ipt beside it) renamed over the input would destroy it.
  const auto texture_package = std::filesystem::path(output).replace_extension(".ipt");
  if (same_file(input, output) || (options.textures && options.texture_package && same_file(input, texture_package)))
    return make_error(output.string(), "would overwrite the input " + subject + ": write the package elsewhere");
  if (options.max_memory_bytes > 0) {
    if (can_pack_out_of_core(input)) {
      auto report = pack_out_of_core_scene(input, output, options, reporter);
      if (report) report->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      return report;
    }
    reporter.warn(subject + ": not a format the out-of-core pack streams (.ply .obj .off .gltf .glb); loaded in core");
  }

  // 1. load
  MeshLoadReport loaded;
  MeshLoadOptions load;
  load.frame = options.frame;
  auto mesh = load_mesh(input, load, reporter, &loaded);
  if (!mesh) return mesh.error();
  auto report = pack_mesh(std::move(*mesh), output, options, reporter, subject);
  if (report) report->repaired = loaded.repaired;
  if (report) report->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

Result<PackReport> pack_mesh(Mesh mesh, const std::filesystem::path& output, const PackOptions& options,
                             const Reporter& reporter, std::string_view subject_view) {
  const auto start = std::chrono::steady_clock::now();
  if (auto valid = check_options(options); !valid) return valid.error();
  const std::string subject(subject_view);
  PackReport report;
  BuildOptions build = options.build;
  // 2. bent normals
  std::vector<vec4> ambient;
  if (options.bent_normals.rays_per_vertex > 0) {
    shlight::AoBakeOptions ao = options.bent_normals;
    ao.threads = build.threads;
    auto baked_ao = shlight::bake_ambient_occlusion(mesh, ao, reporter);
    if (!baked_ao) return make_error(subject, baked_ao.error().message);
    ambient = baked_ao->ambient_stream();
    build.vertex_ambient = ambient;
  }
  // 3. charts, handed to the LOD chain
  auto charts = std::make_shared<pb_texture::ChartSet>();
  if (options.textures) {
    pb_texture::ChartOptions chart_options = options.charts;
    chart_options.threads = build.threads;
    chart_options.texture.lod_count = build.lod_count;
    chart_options.texture.occlusion = options.ao_texture_rays > 0;
    build.chart_uvs = pb_texture::chart_uv_provider(charts, chart_options, reporter);
  }
  // 4. LOD chain
  auto built = build_progressive_mesh(mesh, build, reporter, &report.build);
  if (!built) return make_error(subject, built.error().message);
  // 5. bake
  pb_texture::TextureSet baked;
  if (options.textures) {
    pb_texture::BakeOptions bake;
    bake.lod_count = built->lod_count;
    bake.threads = build.threads;
    bake.material = options.material;
    std::optional<shlight::AoCaster> caster;  // outlives the bake that calls it
    if (options.ao_texture_rays > 0) {
      // The bent normals' seed, reach and bias (the same AO as out of core's cells).
      shlight::AoBakeOptions ao = options.bent_normals;
      ao.rays_per_vertex = options.ao_texture_rays;
      ao.threads = build.threads;
      auto created = shlight::AoCaster::create(mesh, ao);
      if (!created) return make_error(subject, created.error().message);
      caster.emplace(std::move(*created));
      bake.ambient_occlusion = [&caster](std::span<const vec3> points, std::span<const vec3> normals,
                                         std::uint32_t first) {
        return caster->occlusion(points, normals, nullptr, first);
      };
    }
    auto set = pb_texture::bake_textures(mesh, *charts, bake, reporter);
    if (!set) return make_error(subject, set.error().message);
    baked = std::move(*set);
  }
  // The rest needs neither the mesh nor the charts: free them before the CBH and the write.
  mesh = Mesh{};
  collect_chart_report(*charts, baked, report);
  charts.reset();
  // 6. CBH, with the coarse UVs moved into the atlas of the coarsest textures
  auto coarse = cbh::build_coarse_buffer(*built);
  if (!coarse) return make_error(subject, coarse.error().message);
  streaming::WriteOptions write_options;
  write_options.quantize = options.quantize;
  pb_texture::CoarseAtlas atlas;
  PackageTextures textures;
  if (options.textures) {
    auto built_atlas = pb_texture::build_coarse_atlas(*built, baked);
    if (!built_atlas) return make_error(subject, built_atlas.error().message);
    atlas = std::move(*built_atlas);
    if (auto r = pb_texture::rewrite_coarse_uvs(atlas, *coarse); !r) return make_error(subject, r.error().message);
    textures = {.set = &baked, .atlas_albedo = &atlas.albedo, .atlas_normal = &atlas.normal};
  }
  // 7. write: each file under a temporary name until complete (core/output_file.hpp)
  auto written = write_package(output, *built, *coarse, write_options, textures, reporter, options.frame);
  if (!written) return written.error();
  if (options.textures && options.texture_package) {
    report.texture_package = std::filesystem::path(output).replace_extension(".ipt");
    if (auto r = pb_texture::write_texture_package(report.texture_package, baked); !r) return r.error();
  }

  report.input_vertices = report.build.input_vertices;
  report.input_triangles = report.build.input_triangles;
  report.clusters = built->clusters.size();
  report.lod_count = built->lod_count;
  report.max_cluster_radius = built->max_cluster_radius;
  report.package = *written;
  if (options.textures) report.flipped_uv_triangles = flipped_uv_triangles(*built);
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace ictinus::pipeline
