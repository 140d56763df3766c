// OBJ by core's parser (ictinus/core/obj.hpp) into a PolygonSink: the one OBJ
// reader, for load_mesh (into mesh_import.hpp's soup, then triangulated) and for
// the out-of-core scan. Vertex ids are the file's v indices from 0 (the parser
// resolves relative ones and refuses a corner naming what is not yet defined).
// A face whose corners all name a texture coordinate passes them per corner
// (load_mesh sets them on the vertices and splits vertices along UV seams), and
// likewise its normals; a face naming them on only some corners passes none.
// Vertex colours (v x y z r g b [a]) are display values in [0, 1], or 0-255 where
// a channel is above 1.
#include "mesh_formats.hpp"

#include <ictinus/core/obj.hpp>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

namespace ictinus::detail {

// The parser's errors name `path`, which load_mesh passes as the subject too.
Result<void> stream_obj(const std::filesystem::path& path, std::string_view subject, PolygonSink& sink,
                        const Reporter&) {
  auto opened = obj::Reader::open(path);
  if (!opened) return opened.error();
  obj::Reader& in = *opened;
  if (auto begun = sink.begin(0, 0); !begun) return begun;
  // What faces refer to, held: the texture coordinates (flipped) and normals so far.
  std::vector<vec2> texcoords;
  std::vector<vec3> normals;
  std::vector<std::uint32_t> corners;
  std::vector<vec2> corner_uvs;
  std::vector<vec3> corner_normals;
  for (obj::Record r; in.next(r);) {
    const auto& v = r.value;
    switch (r.kind) {
      case obj::Kind::kVertex: {
        StreamVertex vertex;
        vertex.position = {float(v[0]), float(v[1]), float(v[2])};
        if (r.values >= 6) {
          const double scale = std::max({v[3], v[4], v[5]}) > 1.0 ? 1.0 / 255.0 : 1.0;
          const double alpha = r.values == 7 ? v[6] * scale : 1.0;
          vertex.color = display_to_linear(
              vec4(float(std::clamp(v[3] * scale, 0.0, 1.0)), float(std::clamp(v[4] * scale, 0.0, 1.0)),
                   float(std::clamp(v[5] * scale, 0.0, 1.0)), float(std::clamp(alpha, 0.0, 1.0))));
          vertex.attributes = StreamVertex::kHasColor;
        }
        if (auto delivered = sink.vertex(vertex); !delivered) return delivered;
        break;
      }
      case obj::Kind::kTexcoord:
        texcoords.emplace_back(float(v[0]), 1.0f - float(v[1]));
        break;
      case obj::Kind::kNormal:
        normals.emplace_back(float(v[0]), float(v[1]), float(v[2]));
        break;
      case obj::Kind::kFace: {
        corners.clear();
        corner_uvs.clear();
        corner_normals.clear();
        for (const obj::Corner& c : r.corners) {
          if (c.vertex > std::int64_t{UINT32_MAX})  // vertex ids are 32-bit
            return make_error(subject, "line " + std::to_string(in.line()) + ": more than 2^32 vertices");
          corners.push_back(static_cast<std::uint32_t>(c.vertex));
          if (c.texcoord != obj::Corner::kNone) corner_uvs.push_back(texcoords[std::size_t(c.texcoord)]);
          if (c.normal != obj::Corner::kNone) corner_normals.push_back(normals[std::size_t(c.normal)]);
        }
        if (corner_uvs.size() != corners.size()) corner_uvs.clear();
        if (corner_normals.size() != corners.size()) corner_normals.clear();
        if (auto delivered = sink.polygon(corners, corner_uvs, corner_normals); !delivered) return delivered;
        break;
      }
    }
  }
  if (in.failed()) return in.error();
  return {};
}

}  // namespace ictinus::detail
