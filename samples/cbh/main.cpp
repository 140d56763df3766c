// cbh_sample: the coarse buffer hierarchy. A scene of many clusters (a mesh, or
// a grid of its instances) where every cluster at its coarsest LOD is drawn from
// one shared coarse buffer, a whole subtree of the greedy sphere tree per draw
// call; the others draw from their progressive buffers. The default camera path
// recedes from the scene: watch draw calls fall to a handful while the cluster
// count stays. `--no-cbh` draws every cluster separately; `--debug-view cbh`
// colours each coarse draw.
#include <app.hpp>
#include <cli.hpp>
#include <screen_k.hpp>

#include <ictinus/cbh/build.hpp>
#include <ictinus/cbh/gl_renderer.hpp>
#include <ictinus/cbh/hierarchy.hpp>
#include <ictinus/core/mesh.hpp>
#include <ictinus/core/mesh_io.hpp>
#include <ictinus/pb_geometry/build.hpp>
#include <ictinus/pb_geometry/gl_renderer.hpp>
#include <ictinus/pipeline/package_io.hpp>
#include <ictinus/streaming/package.hpp>

#include <imgui.h>

#include <cmath>
#include <numeric>

using namespace ictinus;

namespace {

Result<pb_geometry::ProgressiveMesh> load_or_build(const std::string& input, const pb_geometry::BuildOptions& options,
                                                   const MeshLoadOptions& load) {
  if (std::filesystem::path(input).extension() == ".ipb") {
    auto package = streaming::Package::open(input);
    if (!package) return package.error();
    return pipeline::read_mesh(*package);
  }
  auto mesh = load_mesh(input, load, Reporter::stderr_reporter());
  if (!mesh) return mesh.error();
  return pb_geometry::build_progressive_mesh(*mesh, options,
                                             Reporter::stderr_reporter(LogLevel::kWarning, /*progress=*/true));
}

// `count` copies of `mesh` on a square grid in the ground plane (x, z), each a
// separate set of clusters: what an instanced scene looks like to the CBH.
pb_geometry::ProgressiveMesh grid_of_instances(const pb_geometry::ProgressiveMesh& mesh, int count) {
  if (count <= 1) return mesh;
  const int side = static_cast<int>(std::ceil(std::sqrt(double(count))));
  const vec3 extent = mesh.bounds.extent();
  const float spacing = 1.25f * std::max(extent.x, extent.z);
  pb_geometry::ProgressiveMesh out;
  out.lod_count = mesh.lod_count;
  out.max_cluster_radius = mesh.max_cluster_radius;
  out.has_uvs = mesh.has_uvs;
  out.clusters.reserve(mesh.clusters.size() * std::size_t(count));
  for (int i = 0; i < count; ++i) {
    const vec3 offset{spacing * (float(i % side) - 0.5f * float(side - 1)), 0.0f,
                      spacing * (float(i / side) - 0.5f * float(side - 1))};
    for (pb_geometry::Cluster cluster : mesh.clusters) {
      cluster.bounds.center += offset;
      for (pb_geometry::ClusterLod& lod : cluster.lods) {
        for (auto& v : lod.fine) v.position += offset;
        for (auto& v : lod.coarse) v.position += offset;
      }
      out.clusters.push_back(std::move(cluster));
    }
    out.bounds.expand(mesh.bounds.min + offset);
    out.bounds.expand(mesh.bounds.max + offset);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  samples::App app("cbh_sample",
                   "Coarse buffer hierarchy: every coarsest cluster in one buffer, far clusters in few draw calls.");
  app.set_input_help("mesh file (.ply .obj .off .gltf .glb) or progressive-buffer package (.ipb from ictinus-pack)");
  app.set_debug_views({"cbh", "lod"});
  app.set_default_camera_path(CBH_RECEDING_PATH);
  pb_geometry::BuildOptions build;
  build.cluster_triangles = 1024;
  int instances = 16;
  bool no_cbh = false, multi_draw = false;
  float k = 0.0f, pixel_error = 2.0f;
  CLI::App& cli = app.cli();
  cli.add_option("--instances", instances, "copies of the input on a square grid")
      ->check(CLI::Range(1, 4096))
      ->default_val(instances);
  cli.add_option("--cluster-triangles", build.cluster_triangles, "target triangles per cluster when building")
      ->check(CLI::Range(16, 1 << 20))
      ->default_val(build.cluster_triangles);
  cli.add_flag("--no-cbh", no_cbh,
               "draw every cluster from its own buffers, the coarsest ones included (the baseline)");
  cli.add_flag("--multi-draw", multi_draw, "submit the coarse draws with one glMultiDrawElementsIndirect");
  cli.add_option("--lod-k", k,
                 "LOD distance scale k: where LOD 0 ends (s is 0.5). Larger: finer LODs kept farther (more triangles "
                 "and draw calls, fewer clusters in the CBH). 0: --pixel-error's k, or the smallest safe k 2r/(1-s) "
                 "if larger; a smaller k is raised to the safe one")
      ->check(cli::finite_range(0.0, 1e9))
      ->default_val(k);
  cli.add_option("--pixel-error", pixel_error,
                 "the default k: where LOD 0 ends, its edges (the mesh's mean) span this many pixels; each coarser "
                 "LOD's are twice as long, twice as far. Smaller: finer, more triangles")
      ->check(cli::finite_range(0.01, 1e4))
      ->default_val(pixel_error);
  if (auto exit = app.parse(argc, argv)) return *exit;

  auto loaded = load_or_build(app.options().input, build, app.mesh_load_options());
  if (!loaded) return app.fail(loaded.error());
  const pb_geometry::ProgressiveMesh scene = grid_of_instances(*loaded, instances);
  auto coarse = cbh::build_coarse_buffer(scene);
  if (!coarse) return app.fail(coarse.error());
  std::fprintf(stderr, "cbh_sample: %zu clusters, %zu tree nodes, %zu coarse triangles\n", scene.clusters.size(),
               coarse->tree.nodes.size(), coarse->indices.size() / 3);

  pb_geometry::DrawOptions pb_draw;
  const float safe_k = LodBands::min_k(scene.max_cluster_radius, pb_draw.bands.s);
  pb_draw.bands.k = safe_k;  // until the first frame chooses k from its camera
  pb_draw.bands.lod_count = scene.lod_count;
  const float edge = pb_geometry::lod0_edge_length(*loaded);  // the instances' too
  // k: --lod-k raised to the safe k, else the screen's bound for the first frame's
  // camera (LOD 0's edges span --pixel-error pixels where LOD 0 ends), raised likewise.
  const auto choose_k = [&](const Camera& camera, int height) {
    if (k > 0.0f) {
      if (k >= safe_k)
        std::fprintf(stderr, "cbh_sample: k %g (--lod-k; the safe k is %g)\n", k, safe_k);
      else
        std::fprintf(stderr, "cbh_sample: k %g: --lod-k %g raised to the smallest safe k\n", safe_k, k);
      return std::max(k, safe_k);
    }
    return samples::screen_default_k("cbh_sample", edge, camera, height, pixel_error, scene.max_cluster_radius,
                                     pb_draw.bands.s);
  };
  const std::string& view = app.options().debug_view;
  pb_draw.view = view == "lod" ? pb_geometry::ViewMode::kLod : pb_geometry::ViewMode::kLit;
  cbh::DrawOptions cbh_draw{.node_colors = view == "cbh", .multi_draw_indirect = multi_draw};

  if (auto started = app.start(Sphere::around(scene.bounds)); !started) return app.fail(started.error());
  auto pb = pb_geometry::GlRenderer::create(scene);
  if (!pb) return app.fail(pb.error());
  auto cbh_renderer = cbh::GlRenderer::create(*coarse);
  if (!cbh_renderer) return app.fail(cbh_renderer.error());

  std::vector<std::uint32_t> all_clusters(scene.clusters.size());
  std::iota(all_clusters.begin(), all_clusters.end(), 0u);
  cbh::Cut cut;
  cut.reserve(coarse->tree);
  std::uint64_t last_draws = 0;
  bool use_cbh = !no_cbh;
  return app.run(
      [&](const samples::Frame& frame, samples::FrameStats& stats) {
        if (frame.index == 0) pb_draw.bands.k = choose_k(frame.camera, frame.size.y);
        samples::clear_frame();
        const Camera& camera = frame.camera;
        pb_draw.to_light = cbh_draw.to_light = samples::shoulder_light(camera);
        std::uint32_t through_cbh = 0, individually = 0;
        if (!use_cbh) {
          const pb_geometry::DrawStats s = pb->draw(camera, pb_draw, all_clusters);
          stats.triangles = s.triangles;
          stats.draw_calls = s.draw_calls;
          individually = static_cast<std::uint32_t>(s.draw_calls);
        } else {
          cbh::select_cut(coarse->tree, camera.frustum(), pb_draw.bands, camera.eye, cut);
          const cbh::DrawStats c = cbh_renderer->draw(camera.view_projection(), cut.ranges, cbh_draw);
          const pb_geometry::DrawStats s = pb->draw(camera, pb_draw, cut.fine_clusters);
          stats.triangles = c.triangles + s.triangles;
          stats.draw_calls = c.draw_calls + s.draw_calls;
          through_cbh = cut.coarse_clusters;
          individually = static_cast<std::uint32_t>(s.draw_calls);
          stats.fields["cbh_draw_calls"] = c.draw_calls;
        }
        last_draws = stats.draw_calls;
        stats.fields["clusters"] = scene.clusters.size();
        stats.fields["clusters_via_cbh"] = through_cbh;
        stats.fields["clusters_individual"] = individually;
        stats.fields["lod_k"] = pb_draw.bands.k;
        stats.fields["lod_s"] = pb_draw.bands.s;
      },
      [&] {
        ImGui::Checkbox("coarse buffer hierarchy", &use_cbh);
        ImGui::Text("%zu clusters, %llu draw calls", scene.clusters.size(),
                    static_cast<unsigned long long>(last_draws));
        ImGui::Text("via CBH: %u clusters in %zu ranges", cut.coarse_clusters, cut.ranges.size());
        ImGui::Text("individually: %zu clusters", cut.fine_clusters.size());
      });
}
