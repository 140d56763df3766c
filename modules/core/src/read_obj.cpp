// OBJ through OpenMesh's OBJReader, into mesh_import.hpp's importer (not an
// OpenMesh mesh, whose add_face drops non-manifold faces), then triangulated.
#include "mesh_import.hpp"

#include <OpenMesh/Core/IO/Options.hh>
#include <OpenMesh/Core/IO/reader/OBJReader.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <exception>
#include <mutex>

namespace ictinus::detail {
namespace {

// OpenMesh's readers are process-wide singletons that may keep per-file state,
// and its omerr/omlog/omout streams are process-wide too: reads take turns, and
// the streams are muted while one runs (the SDK speaks through the Reporter).
std::mutex& openmesh_mutex() {
  static std::mutex mutex;
  return mutex;
}

class MutedOpenMeshStreams {
 public:
  MutedOpenMeshStreams() : err_(omerr().is_enabled()), log_(omlog().is_enabled()), out_(omout().is_enabled()) {
    omerr().disable();
    omlog().disable();
    omout().disable();
  }
  ~MutedOpenMeshStreams() {
    if (err_) omerr().enable();
    if (log_) omlog().enable();
    if (out_) omout().enable();
  }
  MutedOpenMeshStreams(const MutedOpenMeshStreams&) = delete;
  MutedOpenMeshStreams& operator=(const MutedOpenMeshStreams&) = delete;

 private:
  bool err_, log_, out_;
};

}  // namespace

// Runs OBJReader over the file into `raw`; the error says why it failed.
Result<void> read_obj_polygons(const std::filesystem::path& path, std::string_view subject, RawMeshImporter& raw) {
  om::IO::BaseReader& reader = om::IO::OBJReader();
  om::IO::Options wanted;
  wanted += om::IO::Options::VertexNormal;
  wanted += om::IO::Options::VertexTexCoord;
  wanted += om::IO::Options::VertexColor;
  wanted += om::IO::Options::FaceTexCoord;
  const std::string file = path.string();

  std::lock_guard lock(openmesh_mutex());
  MutedOpenMeshStreams muted;
  bool ok = false;
  try {
    if (!reader.can_u_read(file)) return make_error(subject, "not a valid obj file (unreadable header)");
    // Read by name, so that the reader finds .mtl files next to it.
    ok = reader.read(file, raw, wanted);
  } catch (const std::exception& e) {
    return make_error(subject, std::string("OpenMesh: ") + e.what());
  }
  if (!ok) return make_error(subject, "OpenMesh could not read it as obj");
  if ((raw.declared_vertices && raw.positions.size() < *raw.declared_vertices) ||
      (raw.declared_faces && raw.face_count() < *raw.declared_faces))
    return make_error(subject, describe_truncation(raw));
  return {};
}

}  // namespace ictinus::detail
