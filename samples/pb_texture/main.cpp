// pb_texture_sample: textured progressive buffers end to end. Packs a mesh once
// (pipeline::pack_scene into the cache: straight-boundary charts, per-cluster
// textures whose LOD i is mip level i) or reads a package, and draws each cluster at the LOD of its
// band with the texture blended by the vertex geomorph weight (Sander & Mitchell
// 2005; the talk's "Texture LOD"). Default input: the Stanford bunny in procedural
// marble. `--blend one-fetch` uses the talk's improvement (one fetch at mip
// LOD + t); `--debug-view charts | stretch | texel-density` shows the charts;
// `--ao-texture RAYS` also bakes the half-resolution AO textures (shlight's
// Embree caster) that scale the ambient term, `--debug-view occlusion` shows them.
#include <app.hpp>
#include <cache.hpp>
#include <cli.hpp>
#include <packages.hpp>
#include <screen_k.hpp>

#include <ictinus/pb_texture/gl_renderer.hpp>
#include <ictinus/pb_texture/texture_package.hpp>
#include <ictinus/pipeline/pack_scene.hpp>
#include <ictinus/pipeline/package_io.hpp>
#include <ictinus/streaming/package.hpp>

#include <imgui.h>

#include <cstdlib>
#include <optional>

using namespace ictinus;
using namespace ictinus::pb_texture;
namespace fs = std::filesystem;

namespace {

struct Loaded {
  pb_geometry::ProgressiveMesh mesh;
  TextureSet textures;
};

fs::path default_input() { return samples::data_root() / "meshes/bunny00.off"; }

// The progressive buffers and textures of `input`: a package's own (its texture
// chunks, else the .ipt beside it), or a mesh packed once into the cache with
// charts and baked textures, losslessly so the sample draws exactly what was built.
Result<Loaded> load(const fs::path& input, const pipeline::PackOptions& pack, const std::string& variant) {
  auto path = samples::package_of(input, pack, variant);
  if (!path) return path.error();
  auto package = streaming::Package::open(*path);
  if (!package) return package.error();
  auto mesh = pipeline::read_mesh(*package);
  if (!mesh) return mesh.error();
  Loaded out;
  out.mesh = std::move(*mesh);
  if (package->info().has_textures) {  // the package's own texture chunks (AO included where baked)
    auto set = pipeline::read_textures(*package);
    if (!set) return set.error();
    out.textures = std::move(*set);
    return out;
  }
  const fs::path textures = fs::path(*path).replace_extension(".ipt");
  if (!fs::exists(textures)) return make_error(textures.string(), "missing: write it with ictinus-pack --textures");
  auto set = read_texture_package(textures);
  if (!set) return set.error();
  out.textures = std::move(*set);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  samples::App app("pb_texture_sample",
                   "Textured progressive buffers: straight-boundary charts, per-cluster textures, texture LOD blended "
                   "by the geomorph weight.");
  app.set_input_help(
      "mesh file (.ply .obj .off .gltf .glb) or package (.ipb with its .ipt, from ictinus-pack "
      "--textures); default: the Stanford bunny in procedural marble",
      /*required=*/false);
  app.set_debug_views({"charts", "stretch", "texel-density", "occlusion"});
  pb_geometry::BuildOptions build;
  ChartOptions chart_options;
  TexturedDrawOptions draw;
  bool no_geomorph = false, no_normal_map = false;
  float k = 0.0f, pixel_error = 2.0f;
  int ao_rays = 0;
  std::string blend = "two-fetch", material = "auto";
  CLI::App& cli = app.cli();
  cli.add_flag("--no-geomorph", no_geomorph, "switch buffers without morphing geometry and texture");
  cli.add_option("--force-lod", draw.force_lod, "draw every cluster at this LOD, unmorphed")
      ->check(CLI::Range(0, pb_geometry::kMaxLods - 1));
  cli.add_option("--blend", blend, "texture LOD blend: two-fetch (the talk) or one-fetch (mip LOD + t)")
      ->check(CLI::IsMember({"two-fetch", "one-fetch"}));
  cli.add_flag("--no-normal-map", no_normal_map, "shade with vertex normals instead of the baked normal map");
  cli.add_option("--lod-k", k,
                 "LOD distance scale k: where LOD 0 ends. Larger: finer LODs kept farther (more triangles and "
                 "texels, fewer visible transitions). Default: --pixel-error's k, or the smallest safe k 2r/(1-s) if "
                 "larger")
      ->check(cli::finite_range(1e-6, 1e9));
  cli.add_option("--lod-s", draw.bands.s,
                 "morph zone: the fraction s of each band spent morphing. Larger: smoother, slower transitions, but a "
                 "larger safe k")
      ->check(cli::finite_range(0.01, 0.99))
      ->default_val(0.5f);
  cli.add_option("--pixel-error", pixel_error,
                 "the default k: where LOD 0 ends, its edges (the mesh's mean) span this many pixels; each coarser "
                 "LOD's are twice as long, twice as far. Smaller: finer, more triangles")
      ->check(cli::finite_range(0.01, 1e4))
      ->default_val(pixel_error);
  cli.add_option("--lods", build.lod_count, "LODs to build from a mesh")
      ->check(CLI::Range(1, pb_geometry::kMaxLods))
      ->default_val(build.lod_count);
  cli.add_option("--cluster-triangles", build.cluster_triangles, "target triangles per cluster when building")
      ->check(CLI::Range(16, 1 << 30))
      ->default_val(build.cluster_triangles);
  cli.add_option("--texels", chart_options.texture.texel_budget,
                 "about this many LOD 0 texels over all clusters when baking")
      ->check(CLI::Range(std::int64_t(1024), std::int64_t(1) << 30))
      ->default_val(chart_options.texture.texel_budget);
  cli.add_flag("--several-charts", chart_options.several_charts_per_cluster,
               "when building: a cluster that is not a disk keeps its triangles, its charts packed into its texture");
  cli.add_option("--material", material, "what to bake: auto, marble, vertex-colors, texture")
      ->check(CLI::IsMember({"auto", "marble", "vertex-colors", "texture"}));
  cli.add_option("--ao-texture", ao_rays,
                 "when baking: half-resolution ambient occlusion textures with this many rays per texel (0: none)")
      ->check(CLI::Range(0, 1 << 16));
  if (auto exit = app.parse(argc, argv)) return *exit;
  pipeline::PackOptions pack;
  pack.frame = app.options().frame;
  pack.build = build;
  pack.textures = true;
  pack.charts = chart_options;
  pack.material = material == "marble"          ? MaterialSource::kMarble
                  : material == "vertex-colors" ? MaterialSource::kVertexColors
                  : material == "texture"       ? MaterialSource::kBaseColorTexture
                                                : MaterialSource::kAuto;
  pack.ao_texture_rays = ao_rays;
  pack.quantize = false;
  pack.texture_package = false;
  const std::string variant = "l" + std::to_string(build.lod_count) + "_c" + std::to_string(build.cluster_triangles) +
                              "_t" + std::to_string(chart_options.texture.texel_budget) +
                              (chart_options.several_charts_per_cluster ? "_several" : "") + "_" + material + "_ao" +
                              std::to_string(ao_rays);
  const fs::path input = app.options().input.empty() ? default_input() : fs::path(app.options().input);

  auto loaded = load(input, pack, variant);
  if (!loaded) return app.fail(loaded.error());
  const pb_geometry::ProgressiveMesh& mesh = loaded->mesh;
  const float safe_k = LodBands::min_k(mesh.max_cluster_radius, draw.bands.s);
  const float edge = pb_geometry::lod0_edge_length(mesh);
  // k: --lod-k, else the screen's bound for the first frame's camera (LOD 0's edges
  // span --pixel-error pixels where LOD 0 ends), raised to the safe k.
  const auto choose_k = [&](const Camera& camera, int height) {
    if (k > 0.0f) {
      std::fprintf(stderr, "pb_texture_sample: k %g (--lod-k; the safe k is %g)\n", k, safe_k);
      return k;
    }
    return samples::screen_default_k("pb_texture_sample", edge, camera, height, pixel_error, mesh.max_cluster_radius,
                                     draw.bands.s);
  };
  draw.geomorph = !no_geomorph;
  draw.normal_map = !no_normal_map;
  draw.blend = blend == "one-fetch" ? TextureBlend::kOneFetch : TextureBlend::kTwoFetch;
  const std::string& view = app.options().debug_view;
  draw.view = view == "charts"          ? TextureView::kCharts
              : view == "stretch"       ? TextureView::kStretch
              : view == "texel-density" ? TextureView::kTexelDensity
              : view == "occlusion"     ? TextureView::kOcclusion
                                        : TextureView::kTextured;

  if (auto started = app.start(Sphere::around(mesh.bounds)); !started) return app.fail(started.error());
  auto renderer = pb_texture::GlRenderer::create(mesh, loaded->textures);
  if (!renderer) return app.fail(renderer.error());

  pb_geometry::DrawStats last;
  const double efficiency = loaded->textures.efficiency();
  float chosen_k = safe_k;  // at the first frame, from its camera
  return app.run(
      [&](const samples::Frame& frame, samples::FrameStats& stats) {
        if (frame.index == 0) draw.bands.k = chosen_k = choose_k(frame.camera, frame.size.y);
        samples::clear_frame();
        draw.to_light = samples::shoulder_light(frame.camera);
        last = renderer->draw(frame.camera, draw);
        stats.triangles = last.triangles;
        stats.draw_calls = last.draw_calls;
        stats.fields["lod_histogram"] =
            std::vector<std::uint32_t>(last.lod_histogram.begin(), last.lod_histogram.begin() + renderer->lod_count());
        stats.fields["clusters"] = renderer->cluster_count();
        stats.fields["texture_bytes"] = renderer->texture_bytes();
        stats.fields["vertex_bytes"] = renderer->vertex_bytes();
        stats.fields["atlas_efficiency"] = efficiency;
        stats.fields["ao_textures"] =
            !loaded->textures.clusters.empty() && !loaded->textures.clusters[0].occlusion.empty();
        stats.fields["lod_k"] = draw.bands.k;
        stats.fields["lod_s"] = draw.bands.s;
      },
      [&] {
        ImGui::SliderFloat("k", &draw.bands.k, 0.25f * safe_k, 8.0f * std::max(safe_k, chosen_k), "%.3f",
                           ImGuiSliderFlags_Logarithmic);
        ImGui::Checkbox("geomorph", &draw.geomorph);
        ImGui::Checkbox("normal map", &draw.normal_map);
        ImGui::Checkbox("ambient occlusion", &draw.occlusion);
        bool one_fetch = draw.blend == TextureBlend::kOneFetch;
        if (ImGui::Checkbox("one fetch (mip LOD + t)", &one_fetch))
          draw.blend = one_fetch ? TextureBlend::kOneFetch : TextureBlend::kTwoFetch;
        for (int lod = 0; lod < renderer->lod_count(); ++lod)
          ImGui::Text("LOD %d: %u clusters", lod, last.lod_histogram[std::size_t(lod)]);
        ImGui::Text("texture memory %.1f MiB, efficiency %.2f", double(renderer->texture_bytes()) / (1 << 20),
                    efficiency);
      });
}
