// ictinus/pb_texture/texture_package.hpp: the textures of a progressive mesh in
// one file (.ipt) beside its .ipb, laid out so that each (cluster, LOD) texture is
// one contiguous block that can be read on its own (streaming).
//
// Layout (little-endian):
//   header    "IPT0", u32 version (3), u32 lod_count, u32 cluster_count,
//             u32 flags (bit 0: ambient occlusion; version 1 has no flags word)
//   clusters  per cluster: u32 size (LOD 0 side), u32 chart_texels, f32 L2 stretch
//   blocks    per cluster, per LOD: u64 offset (from the file start), u64 bytes,
//             u64 checksum of the block: XXH64, seed 0, as the .ipb's chunks
//             (versions 1 and 2: FNV-1a 64)
//   data      each block: albedo (size >> lod)^2 RGBA8 sRGB, then normals, same
//             size, then with the AO flag ((size >> lod) / 2)^2 bytes of AO
#pragma once

#include <ictinus/core/result.hpp>
#include <ictinus/pb_texture/texture_set.hpp>

#include <filesystem>
#include <utility>

namespace ictinus::pb_texture {

inline constexpr std::uint32_t kTexturePackageVersion = 3;  // also reads versions 1 and 2

// Writes `textures` to `path` (overwrites), with the AO flag if the clusters have
// occlusion textures (all or none). Errors: inconsistent sizes, the file cannot be written.
Result<void> write_texture_package(const std::filesystem::path& path, const TextureSet& textures);

// Reads the whole package. Never trusts a size it read: every count and block is
// checked against the file, every block's checksum verified; a file of another
// version gives "a.ipt: version 4, this reader reads versions 1 to 3".
Result<TextureSet> read_texture_package(const std::filesystem::path& path);

// Reads only cluster `cluster`'s LOD `lod` (albedo, normals; with `occlusion`,
// also its AO, empty if the package has none): one seek and one read.
Result<std::pair<Image8, Image8>> read_texture_lod(const std::filesystem::path& path, std::uint32_t cluster, int lod,
                                                   Image8* occlusion = nullptr);

}  // namespace ictinus::pb_texture
