// ictinus/pb_geometry/package.hpp: a simple single-file package of a
// ProgressiveMesh (.ipb), until the streaming module's chunked format replaces it.
//
// Layout (little-endian):
//   header   "IPB0", u32 version (1), u32 flags (bit 0: has UVs), u32 lod_count,
//            u32 cluster_count, f32 max_cluster_radius, f32 bounds min[3], max[3],
//            u64 payload_bytes, u64 FNV-1a 64 checksum of the payload
//   payload  per cluster: f32 center[3], f32 radius, then per LOD: u32 vertex_count,
//            u32 index_count, f32 acmr, f32 atvr, fine[vertex_count] (32 bytes each),
//            coarse[vertex_count], indices[index_count] (u32), parent[vertex_count] (u32)
#pragma once

#include <ictinus/core/result.hpp>
#include <ictinus/pb_geometry/progressive_mesh.hpp>

#include <filesystem>

namespace ictinus::pb_geometry {

inline constexpr std::uint32_t kPackageVersion = 1;

// Writes `mesh` to `path` (overwrites). Errors: the file cannot be written.
Result<void> write_package(const std::filesystem::path& path, const ProgressiveMesh& mesh);

// Reads a package written by write_package. Never trusts a size it read: every
// count is checked against the bytes left, every index against its buffer, and
// the checksum over the payload, so a truncated or corrupted file gives an error
// naming the file and the problem ("a.ipb: cluster 3 LOD 1: 812 vertices need
// 26 KiB, 1 KiB left"), never a crash or an allocation beyond the file's size.
Result<ProgressiveMesh> read_package(const std::filesystem::path& path);

}  // namespace ictinus::pb_geometry
