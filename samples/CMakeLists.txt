add_subdirectory(common)
add_subdirectory(viewer)
add_subdirectory(pb_geometry)
add_subdirectory(occlusion)
