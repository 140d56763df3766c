# pb_geometry: progressive buffers.
#   pb_geometry       runtime: the static buffers' data (PbVertex, clusters, LODs), chart UVs handed in
#   pb_geometry_bake  clustering, constrained decimation (own half-edge collapses),
#                     buffers in vertex-cache order (meshoptimizer), reports
#   pb_geometry_gl    upload, per-frame LOD selection, geomorph draw, the one PbVertex vertex format
# The LOD bands themselves are core's (ictinus/core/lod.hpp); packages are streaming's.
ictinus_add_module(NAME pb_geometry
  HEADERS progressive_mesh.hpp chart_uvs.hpp
  PUBLIC ictinus::core)

ictinus_add_module(NAME pb_geometry_bake
  HEADERS build.hpp
  SOURCES src/clustering.cpp src/simplify.cpp src/buffers.cpp src/build.cpp
  PUBLIC ictinus::pb_geometry
  PRIVATE meshoptimizer::meshoptimizer
  FIND meshoptimizer)

ictinus_add_module(NAME pb_geometry_gl
  HEADERS gl_renderer.hpp gl_vertex_format.hpp shaders/pb_geometry/pb_interface.h
  SOURCES gl/gl_renderer.cpp gl/vertex_format.cpp
  PUBLIC ictinus::pb_geometry ictinus::gl)
