// OBJ by core's parser (ictinus/core/obj.hpp), into mesh_import.hpp's importer,
// then triangulated. What the corners name is set on their vertices, as OBJ
// readers commonly do: a corner's normal (the last one wins where corners of one
// vertex differ; the importer marks it so that the loss is reported) and texture
// coordinate, and a face whose corners all have texture coordinates keeps them per
// corner (load_mesh splits vertices along UV seams). Vertex colours (v x y z r g b
// [a]) are display values in [0, 1], or 0-255 where a channel is above 1.
#include "mesh_import.hpp"

#include <ictinus/core/obj.hpp>

#include <algorithm>
#include <vector>

namespace ictinus::detail {

// The parser's errors name `path`, which load_mesh passes as the subject too.
Result<void> read_obj_polygons(const std::filesystem::path& path, std::string_view, RawMeshImporter& raw) {
  auto opened = obj::Reader::open(path);
  if (!opened) return opened.error();
  obj::Reader& in = *opened;
  std::vector<om::Vec2f> texcoords;
  std::vector<om::Vec3f> normals;
  std::vector<om::VertexHandle> handles;
  std::vector<om::Vec2f> corner_uvs;
  for (obj::Record r; in.next(r);) {
    const auto& v = r.value;
    switch (r.kind) {
      case obj::Kind::kVertex: {
        const om::VertexHandle vh = raw.add_vertex(om::Vec3f(float(v[0]), float(v[1]), float(v[2])));
        if (r.values >= 6) {
          const double scale = std::max({v[3], v[4], v[5]}) > 1.0 ? 1.0 / 255.0 : 1.0;
          const double alpha = r.values == 7 ? v[6] * scale : 1.0;
          raw.set_color(vh,
                        om::Vec4f(float(std::clamp(v[3] * scale, 0.0, 1.0)), float(std::clamp(v[4] * scale, 0.0, 1.0)),
                                  float(std::clamp(v[5] * scale, 0.0, 1.0)), float(std::clamp(alpha, 0.0, 1.0))));
        }
        break;
      }
      case obj::Kind::kTexcoord:
        texcoords.emplace_back(float(v[0]), float(v[1]));
        break;
      case obj::Kind::kNormal:
        normals.emplace_back(float(v[0]), float(v[1]), float(v[2]));
        break;
      case obj::Kind::kFace: {
        handles.clear();
        corner_uvs.clear();
        for (const obj::Corner& c : r.corners) {
          const om::VertexHandle vh(int(c.vertex));
          handles.push_back(vh);
          if (c.normal != obj::Corner::kNone) raw.set_normal(vh, normals[std::size_t(c.normal)]);
          if (c.texcoord != obj::Corner::kNone) {
            raw.set_texcoord(vh, texcoords[std::size_t(c.texcoord)]);
            corner_uvs.push_back(texcoords[std::size_t(c.texcoord)]);
          }
        }
        const om::FaceHandle fh = raw.add_face(handles);
        if (corner_uvs.size() == handles.size()) raw.add_face_texcoords(fh, handles[0], corner_uvs);
        break;
      }
    }
  }
  if (in.failed()) return in.error();
  return {};
}

}  // namespace ictinus::detail
