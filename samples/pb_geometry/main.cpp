// pb_geometry_sample: progressive buffers end to end. Builds (or reads) a
// progressive mesh, then draws every cluster at the LOD of its distance band,
// geomorphed per vertex (Sander & Mitchell 2005). `--debug-view lod` colours
// LODs red (finest) to green (coarsest) blended by the geomorph weight, as in
// the talk's picture; `--no-geomorph` shows the popping the morph removes.
#include <app.hpp>
#include <cli.hpp>
#include <screen_k.hpp>

#include <ictinus/core/mesh.hpp>
#include <ictinus/core/mesh_io.hpp>
#include <ictinus/pb_geometry/build.hpp>
#include <ictinus/pb_geometry/gl_renderer.hpp>
#include <ictinus/pipeline/package_io.hpp>
#include <ictinus/streaming/package.hpp>

#include <imgui.h>

using namespace ictinus;
using namespace ictinus::pb_geometry;
namespace streaming = ictinus::streaming;

namespace {

Result<ProgressiveMesh> load_or_build(const std::string& input, const BuildOptions& options,
                                      const MeshLoadOptions& load) {
  if (std::filesystem::path(input).extension() == ".ipb") {
    auto package = streaming::Package::open(input);
    if (!package) return package.error();
    return pipeline::read_mesh(*package);
  }
  auto mesh = load_mesh(input, load, Reporter::stderr_reporter());
  if (!mesh) return mesh.error();
  return build_progressive_mesh(*mesh, options, Reporter::stderr_reporter(LogLevel::kWarning, /*progress=*/true));
}

}  // namespace

int main(int argc, char** argv) {
  samples::App app("pb_geometry_sample",
                   "Progressive buffers: per-cluster continuous LOD with geomorphing, no cracks, no popping.");
  app.set_input_help("mesh file (.ply .obj .off .gltf .glb) or progressive-buffer package (.ipb from ictinus-pack)");
  app.set_debug_views({"lod", "backfaces", "wireframe"});
  BuildOptions build;
  DrawOptions draw;
  bool no_geomorph = false, parent_index = false;
  float k = 0.0f, pixel_error = 2.0f;
  CLI::App& cli = app.cli();
  cli.add_flag("--no-geomorph", no_geomorph, "switch buffers without morphing (shows the popping it removes)");
  cli.add_option("--force-lod", draw.force_lod, "draw every cluster at this LOD, unmorphed")
      ->check(CLI::Range(0, kMaxLods - 1));
  cli.add_option("--lod-k", k,
                 "LOD distance scale k: where LOD 0 ends. Larger: finer LODs kept farther (more triangles, fewer "
                 "visible transitions). Default: --pixel-error's k, or the smallest safe k 2r/(1-s) if larger")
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
      ->check(CLI::Range(1, kMaxLods))
      ->default_val(build.lod_count);
  cli.add_option("--cluster-triangles", build.cluster_triangles, "target triangles per cluster when building")
      ->check(CLI::Range(16, 1 << 30))
      ->default_val(build.cluster_triangles);
  cli.add_flag("--parent-index", parent_index, "fetch parents through an index instead of a duplicated coarse buffer");
  if (auto exit = app.parse(argc, argv)) return *exit;

  auto mesh = load_or_build(app.options().input, build, app.mesh_load_options());
  if (!mesh) return app.fail(mesh.error());
  const float safe_k = LodBands::min_k(mesh->max_cluster_radius, draw.bands.s);
  if (k > 0.0f && k < safe_k)
    std::fprintf(stderr,
                 "pb_geometry_sample: warning: --lod-k %g is below the safe %g for clusters of radius %g: cracks and "
                 "pops may show\n",
                 k, safe_k, mesh->max_cluster_radius);
  const float edge = lod0_edge_length(*mesh);
  // k: --lod-k, else the screen's bound for the first frame's camera (LOD 0's edges
  // span --pixel-error pixels where LOD 0 ends), raised to the safe k.
  const auto choose_k = [&](const Camera& camera, int height) {
    if (k > 0.0f) {
      std::fprintf(stderr, "pb_geometry_sample: k %g (--lod-k; the safe k is %g)\n", k, safe_k);
      return k;
    }
    return samples::screen_default_k("pb_geometry_sample", edge, camera, height, pixel_error, mesh->max_cluster_radius,
                                     draw.bands.s);
  };
  draw.geomorph = !no_geomorph;
  const std::string& view = app.options().debug_view;
  draw.view = view == "lod" ? ViewMode::kLod : view == "backfaces" ? ViewMode::kBackfaces : ViewMode::kLit;
  draw.wireframe = view == "wireframe";

  if (auto started = app.start(Sphere::around(mesh->bounds)); !started) return app.fail(started.error());
  auto renderer = GlRenderer::create(*mesh, parent_index ? ParentSource::kParentIndex : ParentSource::kCoarseBuffer);
  if (!renderer) return app.fail(renderer.error());

  DrawStats last;
  float chosen_k = safe_k;  // at the first frame, from its camera
  return app.run(
      [&](const samples::Frame& frame, samples::FrameStats& stats) {
        if (frame.index == 0) draw.bands.k = chosen_k = choose_k(frame.camera, frame.size.y);
        samples::clear_frame();
        const Camera& camera = frame.camera;
        draw.to_light = samples::shoulder_light(camera);
        last = renderer->draw(camera, draw);
        stats.triangles = last.triangles;
        stats.draw_calls = last.draw_calls;
        stats.fields["lod_histogram"] =
            std::vector<std::uint32_t>(last.lod_histogram.begin(), last.lod_histogram.begin() + renderer->lod_count());
        stats.fields["culled_clusters"] = last.culled_clusters;
        stats.fields["vertex_bytes"] = renderer->vertex_bytes();
        stats.fields["index_bytes"] = renderer->index_bytes();
        stats.fields["lod_k"] = draw.bands.k;
        stats.fields["lod_s"] = draw.bands.s;
      },
      [&] {
        ImGui::SliderFloat("k", &draw.bands.k, 0.25f * safe_k, 8.0f * std::max(safe_k, chosen_k), "%.3f",
                           ImGuiSliderFlags_Logarithmic);
        ImGui::SliderFloat("s", &draw.bands.s, 0.05f, 0.95f);
        ImGui::Checkbox("geomorph", &draw.geomorph);
        for (int lod = 0; lod < renderer->lod_count(); ++lod)
          ImGui::Text("LOD %d: %u clusters", lod, last.lod_histogram[lod]);
        ImGui::Text("vertex memory %.1f MiB", double(renderer->vertex_bytes()) / (1 << 20));
      });
}
