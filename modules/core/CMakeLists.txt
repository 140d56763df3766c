# core: the header-only base every tier shares (math on GLM, bounds, frustum,
# camera, strided views, results, progress, the LOD contract, the mesh and image
# types with their small operations), and core_io, the readers and writers of
# meshes and images behind the heavy libraries.
ictinus_add_module(NAME core
  HEADERS bounds.hpp camera.hpp frame.hpp hash.hpp image.hpp lod.hpp log.hpp math.hpp memory.hpp mesh.hpp mesh_ops.hpp output_file.hpp parallel.hpp
          bytes.hpp result.hpp strided_view.hpp
  PUBLIC glm::glm
  FIND glm)

ictinus_add_module(NAME core_io
  HEADERS mesh_io.hpp image_io.hpp obj.hpp ply.hpp polygon_stream.hpp
  SOURCES src/mesh_io.cpp src/mesh_import.cpp src/polygon_stream.cpp src/read_ply.cpp src/read_obj.cpp
          src/read_off.cpp src/read_gltf.cpp src/write_mesh.cpp src/obj.cpp src/ply.cpp src/image_io.cpp
  PUBLIC ictinus::core
  PRIVATE TinyGLTF::TinyGLTF OpenEXR::OpenEXR opencv_core opencv_imgproc opencv_imgcodecs
  FIND TinyGLTF OpenEXR OpenCV)
