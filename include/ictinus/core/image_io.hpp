// ictinus/core/image_io.hpp: the readers and writers of Image for the formats
// the SDK meets: OpenEXR (all compressions the library supports, DWAB included),
// Radiance .hdr, PNG and JPEG. Tier core_io (compiled; OpenEXR and OpenCV stay
// private to it).
#pragma once

#include <ictinus/core/image.hpp>
#include <ictinus/core/result.hpp>

#include <filesystem>

namespace ictinus {

// Reads an image as floats. EXR and .hdr give linear values as stored; PNG/JPEG
// give value / 255 (no sRGB decoding: that is the caller's choice). An EXR must
// have R, G and B channels (A optional) or a single Y channel; anything else is an
// error that names the missing channels.
// Errors: missing or unreadable file, unknown extension, corrupt data.
Result<ImageF> load_image_float(const std::filesystem::path& path);

// Reads a PNG or JPEG as 8-bit.
Result<Image8> load_image_8bit(const std::filesystem::path& path);

// Writes PNG (8-bit) and EXR (half-float RGB/RGBA, ZIP compression), each under a
// temporary name until complete (core/output_file.hpp). The name must end in .png
// or .exr respectively; creates no folders: the parent must exist.
Result<void> save_png(const std::filesystem::path& path, const Image8& image);
Result<void> save_exr(const std::filesystem::path& path, const ImageF& image);

}  // namespace ictinus
