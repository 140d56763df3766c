// Ambient occlusion and bent normals by ray casting (Landis 2002) with Embree 3:
// cosine-weighted Hammersley rays per vertex, Cranley-Patterson rotated by a hash of
// the vertex (or point) index, cast with rtcOccluded1 from std::thread workers.
// AoCaster holds the Embree scene; bake_ambient_occlusion queries it at the vertices.
#include <ictinus/core/hash.hpp>
#include <ictinus/core/mesh_ops.hpp>
#include <ictinus/core/parallel.hpp>
#include <ictinus/shlight/bake.hpp>

#include <embree3/rtcore.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <thread>

namespace ictinus::shlight {

namespace {

// Van der Corput radical inverse in base 2.
float radical_inverse(std::uint32_t bits) {
  bits = (bits << 16u) | (bits >> 16u);
  bits = ((bits & 0x55555555u) << 1u) | ((bits & 0xAAAAAAAAu) >> 1u);
  bits = ((bits & 0x33333333u) << 2u) | ((bits & 0xCCCCCCCCu) >> 2u);
  bits = ((bits & 0x0F0F0F0Fu) << 4u) | ((bits & 0xF0F0F0F0u) >> 4u);
  bits = ((bits & 0x00FF00FFu) << 8u) | ((bits & 0xFF00FF00u) >> 8u);
  return float(bits) * 2.3283064365386963e-10f;
}

// An orthonormal basis around unit n (Duff et al., "Building an Orthonormal Basis,
// Revisited", JCGT 2017).
void basis(const vec3& n, vec3& t, vec3& b) {
  const float sign = std::copysign(1.0f, n.z);
  const float a = -1.0f / (sign + n.z);
  const float c = n.x * n.y * a;
  t = vec3(1.0f + sign * n.x * n.x * a, sign * c, -sign * n.x);
  b = vec3(c, sign + n.y * n.y * a, -n.y);
}

struct EmbreeScene {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  ~EmbreeScene() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

std::string device_error(RTCDevice device) {
  switch (device ? rtcGetDeviceError(device) : RTC_ERROR_UNKNOWN) {
    case RTC_ERROR_NONE:
      return "no error";
    case RTC_ERROR_INVALID_ARGUMENT:
      return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION:
      return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY:
      return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU:
      return "unsupported CPU";
    case RTC_ERROR_CANCELLED:
      return "cancelled";
    default:
      return "unknown error";
  }
}

}  // namespace

struct AoCaster::Impl {
  EmbreeScene embree;
  AoBakeOptions options;
  unsigned threads = 1;
  float offset = 0.0f;  // ray origin offset along the normal, world units
  float far = 0.0f;
};

AoCaster::AoCaster() = default;
AoCaster::AoCaster(AoCaster&&) noexcept = default;
AoCaster& AoCaster::operator=(AoCaster&&) noexcept = default;
AoCaster::~AoCaster() = default;

Result<AoCaster> AoCaster::create(const Mesh& mesh, const AoBakeOptions& options) {
  if (auto valid = validate_mesh(mesh, "mesh"); !valid) return valid.error();
  if (mesh.triangle_count() == 0) return make_error("mesh", "has no triangles to cast rays against");
  if (options.rays_per_vertex < 1)
    return make_error("rays_per_vertex", "must be at least 1, got " + std::to_string(options.rays_per_vertex));
  AoCaster caster;
  caster.impl_ = std::make_unique<Impl>();
  Impl& impl = *caster.impl_;
  impl.options = options;
  impl.threads = unsigned(worker_threads(options.threads));
  EmbreeScene& embree = impl.embree;
  const std::string config = "threads=" + std::to_string(impl.threads);
  embree.device = rtcNewDevice(config.c_str());
  if (!embree.device) return make_error("embree", "cannot create a device: " + device_error(nullptr));
  embree.scene = rtcNewScene(embree.device);
  RTCGeometry geometry = rtcNewGeometry(embree.device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                               3 * sizeof(float), mesh.vertex_count()));
  auto* indices = static_cast<std::uint32_t*>(rtcSetNewGeometryBuffer(
      geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(std::uint32_t), mesh.triangle_count()));
  if (!vertices || !indices) {
    rtcReleaseGeometry(geometry);
    return make_error("embree", "cannot allocate the geometry: " + device_error(embree.device));
  }
  for (std::size_t i = 0; i < mesh.vertex_count(); ++i)
    for (int k = 0; k < 3; ++k) vertices[3 * i + k] = mesh.positions[i][k];
  std::copy(mesh.indices.begin(), mesh.indices.end(), indices);
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(embree.scene, geometry);
  rtcReleaseGeometry(geometry);
  rtcCommitScene(embree.scene);
  if (rtcGetDeviceError(embree.device) != RTC_ERROR_NONE)
    return make_error("embree", "cannot build the scene: " + device_error(embree.device));
  const float diagonal = options.bias_diagonal > 0.0f ? options.bias_diagonal : glm::length(mesh.bounds().extent());
  impl.offset = options.bias * std::max(diagonal, 1e-30f);
  impl.far = options.max_distance > 0.0f ? options.max_distance : std::numeric_limits<float>::infinity();
  return caster;
}

Result<std::vector<float>> AoCaster::occlusion(std::span<const vec3> points, std::span<const vec3> normals,
                                               std::vector<vec3>* bent, std::uint32_t first_index,
                                               const Reporter& reporter, std::span<const std::uint32_t> indices) const {
  if (!impl_) return make_error("ao caster", "is empty (moved from)");
  if (points.size() != normals.size())
    return make_error("points",
                      std::to_string(points.size()) + " points but " + std::to_string(normals.size()) + " normals");
  if (!indices.empty() && indices.size() != points.size())
    return make_error("indices",
                      std::to_string(indices.size()) + " indices for " + std::to_string(points.size()) + " points");
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!is_finite(points[i])) return make_error("points", "point " + std::to_string(i) + " is not finite");
    if (!is_finite(normals[i]) || glm::length(normals[i]) < 1e-20f)
      return make_error("normals", "normal " + std::to_string(i) + " is zero or not finite");
  }
  const Impl& impl = *impl_;
  const std::size_t count = points.size();
  const int rays = impl.options.rays_per_vertex;
  std::vector<float> ao(count);
  if (bent) bent->resize(count);

  auto cast = [&](std::size_t v) {
    const vec3 n = glm::normalize(normals[v]);
    vec3 t, b;
    basis(n, t, b);
    const vec3 origin = points[v] + impl.offset * n;
    const std::uint32_t index = indices.empty() ? first_index + std::uint32_t(v) : indices[v];
    const std::uint32_t h = hash32(index * 2654435761u ^ hash32(impl.options.seed));
    const float shift_u = float(h & 0xFFFFu) / 65536.0f, shift_v = float(h >> 16) / 65536.0f;
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    int open = 0;
    vec3 sum(0.0f);
    for (int i = 0; i < rays; ++i) {
      // Hammersley point, rotated, mapped to the cosine-weighted hemisphere (Malley's method).
      float u = (float(i) + 0.5f) / float(rays) + shift_u, w = radical_inverse(std::uint32_t(i)) + shift_v;
      u -= std::floor(u);
      w -= std::floor(w);
      const float r = std::sqrt(u), phi = 2.0f * kPi * w;
      const vec3 d = glm::normalize(r * std::cos(phi) * t + r * std::sin(phi) * b + std::sqrt(1.0f - u) * n);
      RTCRay ray{};
      ray.org_x = origin.x;
      ray.org_y = origin.y;
      ray.org_z = origin.z;
      ray.dir_x = d.x;
      ray.dir_y = d.y;
      ray.dir_z = d.z;
      ray.tnear = 0.0f;
      ray.tfar = impl.far;
      ray.mask = 0xFFFFFFFFu;
      rtcOccluded1(impl.embree.scene, &context, &ray);
      if (ray.tfar >= 0.0f) {  // Embree sets tfar to -inf on a hit
        ++open;
        sum += d;
      }
    }
    ao[v] = float(open) / float(rays);
    if (bent) (*bent)[v] = open > 0 && glm::length(sum) > 1e-12f ? glm::normalize(sum) : n;
  };

  constexpr std::size_t kChunk = 64;
  std::atomic<std::size_t> next{0}, done{0};
  auto work = [&](bool report) {
    for (std::size_t first; (first = next.fetch_add(kChunk)) < count;) {
      const std::size_t last = std::min(first + kChunk, count);
      for (std::size_t v = first; v < last; ++v) cast(v);
      const std::size_t finished = done.fetch_add(last - first) + (last - first);
      if (report) reporter.report("ambient occlusion", float(finished) / float(count));
    }
  };
  std::vector<std::thread> workers;
  const unsigned threads = unsigned(std::min<std::size_t>(impl.threads, std::max<std::size_t>(count / kChunk, 1)));
  for (unsigned i = 1; i < threads; ++i) workers.emplace_back(work, false);
  work(true);  // the calling thread works too, and is the only one that reports
  for (std::thread& w : workers) w.join();
  return ao;
}

Result<AoBake> bake_ambient_occlusion(const Mesh& input, const AoBakeOptions& options, const Reporter& reporter) {
  if (auto valid = validate_mesh(input, "mesh"); !valid) return valid.error();
  if (input.triangle_count() == 0) return make_error("mesh", "has no triangles to cast rays against");
  if (options.rays_per_vertex < 1)
    return make_error("rays_per_vertex", "must be at least 1, got " + std::to_string(options.rays_per_vertex));
  Mesh with_normals;
  const Mesh* mesh = &input;
  if (input.normals.empty()) {
    with_normals = input;
    compute_vertex_normals(with_normals);
    mesh = &with_normals;
  }
  for (std::size_t v = 0; v < mesh->vertex_count(); ++v)
    if (!is_finite(mesh->normals[v]) || glm::length(mesh->normals[v]) < 1e-20f)
      return make_error("mesh", "vertex " + std::to_string(v) + " has a zero or non-finite normal");
  auto caster = AoCaster::create(*mesh, options);
  if (!caster) return caster.error();

  AoBake bake;
  const auto start = std::chrono::steady_clock::now();
  auto ao = caster->occlusion(mesh->positions, mesh->normals, &bake.bent_normals, 0, reporter);
  if (!ao) return ao.error();
  bake.ambient_occlusion = std::move(*ao);
  reporter.report("ambient occlusion", 1.0f);
  bake.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  bake.rays = std::uint64_t(mesh->vertex_count()) * std::uint64_t(options.rays_per_vertex);
  return bake;
}

}  // namespace ictinus::shlight
