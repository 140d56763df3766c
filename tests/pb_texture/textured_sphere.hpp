// A small textured progressive mesh for the CBH atlas tests (unit and GL): an
// icosphere of 5120 triangles in clusters of 256, three LODs, marble textures.
#pragma once

#include <ictinus/pb_geometry/build.hpp>
#include <ictinus/pb_texture/bake.hpp>
#include <ictinus/pb_texture/charts.hpp>

#include "../pb_geometry/test_meshes.hpp"

#include <memory>

namespace ictinus::pb_texture::atlas_testing {

struct TexturedMesh {
  pb_geometry::ProgressiveMesh pm;
  TextureSet textures;
  std::string error;  // empty on success
};

inline const TexturedMesh& textured_sphere() {
  static const TexturedMesh s = [] {
    TexturedMesh out;
    const Mesh mesh = pb_geometry::testing_meshes::icosphere(4);
    auto charts = std::make_shared<ChartSet>();
    pb_geometry::BuildOptions build;
    build.lod_count = 3;
    build.cluster_triangles = 256;
    ChartOptions chart_options;
    chart_options.texture = {.lod_count = build.lod_count, .texel_budget = 1 << 16};
    build.chart_uvs = chart_uv_provider(charts, chart_options);
    auto pm = pb_geometry::build_progressive_mesh(mesh, build);
    if (!pm) {
      out.error = pm.error().message;
      return out;
    }
    BakeOptions bake;
    bake.lod_count = pm->lod_count;
    bake.material = MaterialSource::kMarble;
    bake.threads = 2;
    auto textures = bake_textures(mesh, *charts, bake);
    if (!textures) {
      out.error = textures.error().message;
      return out;
    }
    out.pm = std::move(*pm);
    out.textures = std::move(*textures);
    return out;
  }();
  return s;
}

}  // namespace ictinus::pb_texture::atlas_testing
