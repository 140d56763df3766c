// ictinus-inspect: what a progressive-buffer package (.ipb) holds, and whether
// every chunk of it (texture chunks included) is sound. A thin main over
// streaming::Package.
//
//   ictinus-inspect PACKAGE [--verify] [--json] [--chunks]
//
// Exit 0 when the package is sound (with --verify: every chunk read, checksummed
// and decoded); 1 with one line naming the file and the chunk otherwise.
#include <ictinus/pipeline/package_io.hpp>
#include <ictinus/streaming/package.hpp>

#include <CLI/CLI.hpp>
#include <cli.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <string>
#include <vector>

using namespace ictinus;
using namespace ictinus::streaming;

int main(int argc, char** argv) {
  CLI::App cli(
      "Prints the table of contents of a progressive-buffer package (.ipb) and checks it.\n"
      "Exit status 0: sound; 1: truncated, corrupt or of another version (the message names the chunk).",
      "ictinus-inspect");
  cli::show_defaults(cli);
  std::string input;
  bool verify = false, json = false, chunks = false;
  cli.add_option("PACKAGE", input, "package written by ictinus-pack")->required();
  cli.add_flag("--verify", verify, "read, checksum and decode every chunk (and check indices and parents)");
  cli.add_flag("--json", json, "print the summary as JSON on stdout");
  cli.add_flag("--chunks", chunks, "list every chunk (kind, cluster, LOD, codec, bytes)");
  if (auto exit = cli::parse(cli, argc, argv)) return *exit;

  auto package = Package::open(input);
  if (!package) {
    std::fprintf(stderr, "ictinus-inspect: %s\n", package.error().message.c_str());
    return 1;
  }
  const PackageInfo& info = package->info();
  std::uint64_t stored[kChunkKinds] = {}, raw[kChunkKinds] = {}, triangles = 0;
  for (const ChunkEntry& e : package->chunks()) {
    stored[int(e.kind)] += e.stored_bytes;
    raw[int(e.kind)] += e.raw_bytes;
  }
  for (const ClusterInfo& c : info.clusters) triangles += c.lods.empty() ? 0 : c.lods[0].indices / 3;

  if (verify) {
    for (std::uint32_t c = 0; c < info.clusters.size(); ++c)
      for (int lod = 0; lod < info.lod_count; ++lod)
        if (auto r = package->read_lod(c, lod); !r) {
          std::fprintf(stderr, "ictinus-inspect: %s\n", r.error().message.c_str());
          return 1;
        }
    if (auto r = pipeline::read_cbh(*package); !r) {
      std::fprintf(stderr, "ictinus-inspect: %s\n", r.error().message.c_str());
      return 1;
    }
    if (info.cbh_atlas_size > 0)
      if (auto r = package->read_cbh_atlas(); !r) {
        std::fprintf(stderr, "ictinus-inspect: %s\n", r.error().message.c_str());
        return 1;
      }
    if (info.has_textures)
      for (std::uint32_t c = 0; c < info.clusters.size(); ++c)
        for (int lod = 0; lod < info.lod_count; ++lod)
          if (auto r = package->read_texture(c, lod); !r) {
            std::fprintf(stderr, "ictinus-inspect: %s\n", r.error().message.c_str());
            return 1;
          }
  }
  // Texture sides and texels per LOD (each LOD exactly 1/4 of the finer one).
  std::vector<std::uint64_t> texels(std::size_t(info.lod_count), 0);
  int min_side = 0, max_side = 0;
  // Per texel of the cluster textures (albedo + normal map + occlusion; the CBH atlas apart).
  std::uint64_t texture_stored = stored[int(ChunkKind::kTexture)] + stored[int(ChunkKind::kTextureOcclusion)];
  for (const ClusterInfo& c : info.clusters) {
    if (!info.has_textures) break;
    min_side = min_side == 0 ? c.texture_size : std::min(min_side, c.texture_size);
    max_side = std::max(max_side, c.texture_size);
    for (int lod = 0; lod < info.lod_count; ++lod)
      texels[std::size_t(lod)] += std::uint64_t(c.texture_size >> lod) * std::uint64_t(c.texture_size >> lod);
  }
  std::uint64_t all_texels = 0;
  for (std::uint64_t t : texels) all_texels += t;

  if (json) {
    nlohmann::json kinds = nlohmann::json::object();
    for (int k = 0; k < kChunkKinds; ++k)
      kinds[to_string(ChunkKind(k))] = {{"stored_bytes", stored[k]}, {"raw_bytes", raw[k]}};
    nlohmann::json doc = {
        {"file", input},
        {"version", info.version},
        {"file_bytes", package->file_bytes()},
        {"chunks", package->chunks().size()},
        {"clusters", info.clusters.size()},
        {"lod_count", info.lod_count},
        {"source_frame",
         {{"up", std::string(to_string(info.source_frame.up))},
          {"meters_per_unit", info.source_frame.meters_per_unit}}},
        {"triangles_lod0", triangles},
        {"bytes_per_triangle", triangles ? double(package->file_bytes()) / double(triangles) : 0.0},
        {"kinds", kinds},
        {"textures",
         {{"present", info.has_textures},
          {"occlusion_channels", info.occlusion_channels},
          {"cbh_atlas_size", info.cbh_atlas_size},
          {"min_side", min_side},
          {"max_side", max_side},
          {"texels_per_lod", texels},
          {"stored_bytes_per_texel", all_texels ? double(texture_stored) / double(all_texels) : 0.0}}},
        {"verified", verify}};
    if (chunks) {
      nlohmann::json list = nlohmann::json::array();
      for (const ChunkEntry& e : package->chunks())
        list.push_back({{"kind", to_string(e.kind)},
                        {"cluster", e.cluster == kNoCluster ? -1 : std::int64_t(e.cluster)},
                        {"lod", e.lod},
                        {"codec", e.codec},
                        {"offset", e.offset},
                        {"stored_bytes", e.stored_bytes},
                        {"raw_bytes", e.raw_bytes}});
      doc["chunk_list"] = list;
    }
    std::printf("%s\n", doc.dump(2).c_str());
    return 0;
  }

  std::printf("%s: package version %u, %llu bytes, %zu chunks\n", input.c_str(), info.version,
              static_cast<unsigned long long>(package->file_bytes()), package->chunks().size());
  std::printf("  %zu clusters x %d LODs, %llu triangles at LOD 0, %.2f bytes per triangle (all LODs)\n",
              info.clusters.size(), info.lod_count, static_cast<unsigned long long>(triangles),
              triangles ? double(package->file_bytes()) / double(triangles) : 0.0);
  if (!info.source_frame.identity())
    std::printf("  packed from a %.*s-up input in units of %g m (stored +y up, in metres)\n",
                int(to_string(info.source_frame.up).size()), to_string(info.source_frame.up).data(),
                info.source_frame.meters_per_unit);
  std::printf("  %-24s %14s %14s %7s\n", "kind", "stored bytes", "raw bytes", "ratio");
  for (int k = 0; k < kChunkKinds; ++k)
    if (raw[k])
      std::printf("  %-24s %14llu %14llu %6.2fx\n", to_string(ChunkKind(k)), static_cast<unsigned long long>(stored[k]),
                  static_cast<unsigned long long>(raw[k]),
                  double(raw[k]) / double(std::max<std::uint64_t>(stored[k], 1)));
  if (info.has_textures)
    std::printf("  textures: %d to %d texels a side at LOD 0, %llu texels in all LODs, %.3f stored bytes per texel%s\n",
                min_side, max_side, static_cast<unsigned long long>(all_texels),
                all_texels ? double(texture_stored) / double(all_texels) : 0.0,
                info.occlusion_channels ? " (with occlusion)" : "");
  else
    std::printf("  no textures\n");
  if (info.cbh_atlas_size > 0) std::printf("  CBH atlas: %d^2 texels\n", info.cbh_atlas_size);
  if (chunks)
    for (const ChunkEntry& e : package->chunks())
      std::printf("  %s: codec %u, %u -> %u bytes\n", package->describe(e).c_str(), e.codec, e.stored_bytes,
                  e.raw_bytes);
  if (verify) std::printf("  verified: every chunk reads, checksums and decodes\n");
  return 0;
}
