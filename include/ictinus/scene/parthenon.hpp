// ictinus/scene/parthenon.hpp: the procedural Parthenon, the default scene of the
// composite demo (the real scan of the SIGGRAPH 2006 talk is not available).
//
// generate_parthenon() builds a Doric octastyle peripteral temple at real size on
// the Acropolis rock, as one indexed triangle mesh at a triangle budget:
//   - the crepidoma: three steps whose top (the stylobate, 30.9 x 69.5 m) rises
//     `curvature_rise` at its centre against its corners (the refinement of the
//     Parthenon's platform; every temple part follows the same curve);
//   - the peristyle: 8 x 17 = 46 Doric columns 10.43 m high (shaft with entasis and
//     20 flutes meeting at sharp arrises, echinus, square abacus), lower diameter 1.91 m;
//   - the entablature: architrave, frieze of triglyphs and (recessed) metopes, cornice;
//   - pediments (triangular gables) at both ends;
//   - the cella: side walls and cross walls, each cross wall with a doorway;
//   - a ruined roof (most slabs missing), fallen column drums and blocks;
//   - the rock: a heightfield plateau with noisy cliffs (open border).
// Every surface is weathered: noise displacement along the normal plus chipped
// edges, so it looks scanned and a simplifier has real work to do.
//
// Conventions: metres, right-handed, +Y up; the temple's long axis is Z (east at +Z,
// so north at +X),
// the stylobate centre is at the origin with its corners at y = 0 (the top of the
// stylobate rises to `curvature_rise` at x = z = 0). Counter-clockwise triangles face
// outward. Every temple and ruin part is a closed, consistently oriented 2-manifold
// (its own connected component: parts touch but are not welded); the terrain is an
// oriented open heightfield. Output is deterministic for (options, seed).
#pragma once

#include <ictinus/core/bounds.hpp>
#include <ictinus/core/log.hpp>
#include <ictinus/core/math.hpp>
#include <ictinus/core/mesh.hpp>
#include <ictinus/core/result.hpp>

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace ictinus::scene {

// Real dimensions used by the generator (metres), for tools, cameras and tests.
struct ParthenonDimensions {
  static constexpr float kStylobateWidth = 30.88f;   // x extent of the top step
  static constexpr float kStylobateLength = 69.50f;  // z extent of the top step
  static constexpr float kStepHeight = 0.51f;        // each of the three steps
  static constexpr int kStepCount = 3;
  static constexpr int kColumnsFront = 8;  // columns along each end (x)
  static constexpr int kColumnsSide = 17;  // columns along each side (z), corners included
  static constexpr int kPeristyleColumns = 2 * kColumnsFront + 2 * kColumnsSide - 4;  // 46
  // Shaft + echinus + abacus.
  static constexpr float kColumnHeight = 10.43f;
  static constexpr float kColumnLowerDiameter = 1.91f;  // at the foot of the shaft, at the arrises
  static constexpr int kFlutes = 20;
};

struct ParthenonOptions {
  // Total triangles to generate; the result is within +-10% of it. Valid range
  // [50'000, 200'000'000]. The default is the talk's model size.
  std::size_t triangles = 15'000'000;
  std::uint32_t seed = 1;         // weathering, chipping, terrain noise and the jitter of fallen pieces
  float weathering = 0.012f;      // amplitude of the surface noise along the normal (m), >= 0
  float chipping = 0.05f;         // deepest chip of an edge (m), >= 0
  float curvature_rise = 0.06f;   // stylobate rise at its centre against its corners (m), in [0, 0.5]
  float roof_missing = 0.7f;      // fraction of the roof slabs missing, in [0, 1]
  bool terrain = true;            // the Acropolis rock (an open heightfield)
  float terrain_density = 0.08f;  // triangles per m^2 of the rock relative to the temple, in (0, 1]
  bool colors = true;             // per-vertex linear RGBA from parthenon_marble / the rock
};

// The kinds of parts, in generation order.
enum class PartKind {
  kStep,
  kColumn,
  kCapital,
  kArchitrave,
  kFrieze,
  kTriglyph,
  kCornice,
  kPediment,
  kCella,
  kRoof,
  kRuin,
  kTerrain
};
const char* to_string(PartKind kind);

// One generated part: a contiguous range of vertices and of triangles of the mesh.
struct ScenePart {
  std::string name;  // unique, e.g. "column 12", "step 3", "triglyph 7", "cella wall north 2"
  PartKind kind = PartKind::kStep;
  std::size_t first_vertex = 0, vertex_count = 0;
  std::size_t first_triangle = 0, triangle_count = 0;
  Aabb bounds;          // of the generated (weathered) vertices
  bool closed = false;  // built as a closed 2-manifold (everything but the terrain)
};

struct ParthenonReport {
  std::vector<ScenePart> parts;
  float edge_length = 0.0f;  // target edge length of the temple's tessellation (m)
  double seconds = 0.0;
};

// Generates the scene. Positions, normals (area-weighted, of the weathered surface),
// indices, and with options.colors one linear RGBA colour per vertex. Progress goes
// to `reporter.progress` under the stage "generating parthenon".
// Errors: an option out of range, named with its value ("triangles: 10 is out of
// range [50000, 200000000]", "weathering: nan m is out of range [0, 0.2]", ...), or a
// budget the tessellation cannot meet within 10% ("triangles: N cannot be met ...").
// Cost: O(T) time; memory is the output arrays plus one float per vertex of the
// largest part.
Result<Mesh> generate_parthenon(const ParthenonOptions& options, const Reporter& reporter = {},
                                ParthenonReport* report = nullptr);

// One keyframe of a camera path (the format of samples/common/camera_path.hpp).
struct FlythroughKey {
  float time = 0.0f;  // seconds
  vec3 eye{0.0f}, target{0.0f};
  float fov_y_deg = 45.0f;
};
// The talk-style flythrough of the generated scene (metres): an approach from the
// north-east, along the north walkway between the peristyle and the cella, through
// the west and inner doors into the cella, up through the ruined roof, away to the
// south-west. Every segment keeps clear of the walls and columns at default options.
std::span<const FlythroughKey> parthenon_flythrough();

// A place for a statue: a box standing on the scene's surface, free of the scene's
// geometry (metres). `base` is the centre of its floor; `size` its extent (x, y up, z).
struct StatueSpot {
  vec3 base{0.0f};
  vec3 size{0.0f};
};
// The pediment floors' statue places at default options (`curvature_rise` as given):
// `per_pediment` places (1 .. 5) on each of the two pediments, the west first, spread
// over the middle of the gable, on the cornice in front of the tympanum, each as tall
// as the lowest point of the raking cornices above it allows. One size for all, so one
// statue fits every place.
std::vector<StatueSpot> pediment_statue_spots(int per_pediment, float curvature_rise = 0.06f);

// The generated rock's height at (x, z) for `seed` (the heightfield the terrain is
// triangulated from; the temple's apron is flat at -1.5).
float parthenon_ground_height(float x, float z, std::uint32_t seed);

// The procedural Pentelic marble at a point (metres, the scene's coordinates):
// linear RGB, warm white with veins from turbulence and a low-frequency golden
// patina. Deterministic and cheap (a few noise octaves); usable by texture bakers.
vec3 parthenon_marble(const vec3& position);

// The rock's colour (grey-ochre limestone with strata), linear RGB.
vec3 acropolis_rock(const vec3& position);

// Seeded 3D gradient noise (Perlin's improved noise construction), in about [-1, 1],
// and its fractal sum (octaves halving in amplitude, doubling in frequency,
// normalized by the total amplitude).
float gradient_noise(const vec3& p, std::uint32_t seed);
float fractal_noise(const vec3& p, int octaves, std::uint32_t seed);

}  // namespace ictinus::scene
