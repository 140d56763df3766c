// glTF 2.0 (.gltf / .glb) through tinygltf: every primitive of every mesh of the
// default scene, node transforms applied, base-colour textures decoded.
#include "mesh_formats.hpp"

#include <tiny_gltf.h>

#include <glm/gtc/quaternion.hpp>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <exception>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace ictinus::detail {
namespace {

std::string first_line(const std::string& text) {
  std::string line = text.substr(0, text.find('\n'));
  while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.pop_back();
  return line;
}

// An accessor's elements in place: element i starts at data + i * stride.
struct AccessorData {
  const unsigned char* data = nullptr;
  std::size_t count = 0;
  std::size_t stride = 0;
  int components = 0;
  int component_type = 0;
  bool normalized = false;
};

Result<AccessorData> locate_accessor(const tinygltf::Model& model, int index, std::string_view subject,
                                     const std::string& what) {
  auto fail = [&](const std::string& problem) { return make_error(subject, what + ": " + problem); };
  if (index < 0 || static_cast<std::size_t>(index) >= model.accessors.size())
    return fail("no accessor " + std::to_string(index));
  const tinygltf::Accessor& accessor = model.accessors[index];
  if (accessor.sparse.isSparse) return fail("sparse accessors are not supported");
  if (accessor.bufferView < 0 || static_cast<std::size_t>(accessor.bufferView) >= model.bufferViews.size())
    return fail("accessor " + std::to_string(index) + " has no buffer view");
  const tinygltf::BufferView& view = model.bufferViews[accessor.bufferView];
  if (view.buffer < 0 || static_cast<std::size_t>(view.buffer) >= model.buffers.size())
    return fail("buffer view " + std::to_string(accessor.bufferView) + " has no buffer");
  const std::vector<unsigned char>& buffer = model.buffers[view.buffer].data;
  const int component_size = tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(accessor.componentType));
  const int components = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(accessor.type));
  const int stride = accessor.ByteStride(view);
  if (component_size <= 0 || components <= 0 || stride <= 0)
    return fail("accessor " + std::to_string(index) + " has an invalid type or stride");
  AccessorData a{nullptr,    accessor.count,         static_cast<std::size_t>(stride),
                 components, accessor.componentType, accessor.normalized};
  const std::size_t element_size = static_cast<std::size_t>(component_size) * components;
  const std::size_t start = view.byteOffset + accessor.byteOffset;
  // The count is checked on its own first, so that count * stride cannot wrap around.
  const bool fits = a.count <= buffer.size() && start <= buffer.size() &&
                    (a.count == 0 || start + (a.count - 1) * a.stride + element_size <=
                                         std::min(buffer.size(), view.byteOffset + view.byteLength));
  if (!fits) return fail("accessor " + std::to_string(index) + " reads past the end of its buffer");
  a.data = buffer.data() + start;
  return a;
}

// glTF 2.0 §3.11: normalized integers map to [0, 1] (unsigned) or [-1, 1] (signed).
float read_component(const unsigned char* p, int type, bool normalized) {
  auto load = [p]<typename T>(T) {
    T value;
    std::memcpy(&value, p, sizeof(T));
    return value;
  };
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return load(float{});
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return normalized ? load(std::uint8_t{}) / 255.0f : load(std::uint8_t{});
    case TINYGLTF_COMPONENT_TYPE_BYTE:
      return normalized ? std::max(load(std::int8_t{}) / 127.0f, -1.0f) : load(std::int8_t{});
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return normalized ? load(std::uint16_t{}) / 65535.0f : load(std::uint16_t{});
    case TINYGLTF_COMPONENT_TYPE_SHORT:
      return normalized ? std::max(load(std::int16_t{}) / 32767.0f, -1.0f) : load(std::int16_t{});
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
      return static_cast<float>(load(std::uint32_t{}));
    default:
      return 0.0f;
  }
}

// Reads element i of `a` into up to 4 floats; components the accessor lacks keep `fill`.
vec4 read_element(const AccessorData& a, std::size_t i, vec4 fill) {
  const unsigned char* element = a.data + i * a.stride;
  const int size = tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(a.component_type));
  for (int c = 0; c < std::min(a.components, 4); ++c)
    fill[c] = read_component(element + c * size, a.component_type, a.normalized);
  return fill;
}

Result<std::vector<std::uint32_t>> read_indices(const tinygltf::Model& model, int index, std::string_view subject,
                                                const std::string& what) {
  auto located = locate_accessor(model, index, subject, what);
  if (!located) return located.error();
  const AccessorData& a = *located;
  const int type = a.component_type;
  if (a.components != 1 ||
      (type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
       type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT))
    return make_error(subject, what + ": indices must be unsigned 8, 16 or 32-bit scalars");
  std::vector<std::uint32_t> indices(a.count);
  for (std::size_t i = 0; i < a.count; ++i) {
    const unsigned char* p = a.data + i * a.stride;
    if (type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE) {
      indices[i] = *p;
    } else if (type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
      std::uint16_t value;
      std::memcpy(&value, p, sizeof value);
      indices[i] = value;
    } else {
      std::memcpy(&indices[i], p, sizeof(std::uint32_t));
    }
  }
  return indices;
}

mat4 local_transform(const tinygltf::Node& node) {
  if (node.matrix.size() == 16) {
    mat4 m;
    for (int i = 0; i < 16; ++i) glm::value_ptr(m)[i] = static_cast<float>(node.matrix[i]);  // both column-major
    return m;
  }
  mat4 m(1.0f);
  if (node.translation.size() == 3)
    m = glm::translate(m, vec3(node.translation[0], node.translation[1], node.translation[2]));
  if (node.rotation.size() == 4) {
    const glm::quat q(static_cast<float>(node.rotation[3]), static_cast<float>(node.rotation[0]),
                      static_cast<float>(node.rotation[1]),
                      static_cast<float>(node.rotation[2]));  // glTF stores x, y, z, w
    m *= glm::mat4_cast(q);
  }
  if (node.scale.size() == 3) m = glm::scale(m, vec3(node.scale[0], node.scale[1], node.scale[2]));
  return m;
}

Image8 to_rgba8(const tinygltf::Image& image) {
  if (image.width <= 0 || image.height <= 0 || image.component < 1 || image.component > 4 ||
      (image.bits != 8 && image.bits != 16))
    return {};
  const std::size_t pixels = std::size_t(image.width) * image.height;
  const std::size_t bytes = static_cast<std::size_t>(image.bits / 8);
  if (image.image.size() < pixels * image.component * bytes) return {};
  Image8 out(image.width, image.height, 4, 255);
  for (std::size_t p = 0; p < pixels; ++p) {
    for (int c = 0; c < image.component; ++c) {
      const unsigned char* src = image.image.data() + (p * image.component + c) * bytes;
      std::uint8_t value = *src;
      if (bytes == 2) {
        std::uint16_t wide;
        std::memcpy(&wide, src, 2);
        value = static_cast<std::uint8_t>((wide * 255u + 32767u) / 65535u);
      }
      out.pixels[p * 4 + c] = value;
    }
    if (image.component <= 2) {  // gray or gray + alpha
      std::uint8_t* px = &out.pixels[p * 4];
      if (image.component == 2) px[3] = px[1];
      px[1] = px[2] = px[0];
    }
  }
  return out;
}

class GltfMeshBuilder {
 public:
  GltfMeshBuilder(const tinygltf::Model& model, std::string_view subject, const Reporter& reporter, bool geometry_only)
      : model_(model), subject_(subject), reporter_(reporter), geometry_only_(geometry_only) {}

  Result<Mesh> build() {
    const int scene = model_.defaultScene >= 0 ? model_.defaultScene : (model_.scenes.empty() ? -1 : 0);
    if (scene >= static_cast<int>(model_.scenes.size()))
      return make_error(subject_, "no scene " + std::to_string(scene));
    if (scene < 0) {
      for (std::size_t m = 0; m < model_.meshes.size(); ++m)
        if (auto r = add_mesh(static_cast<int>(m), mat4(1.0f)); !r) return r.error();
    } else {
      for (int node : model_.scenes[scene].nodes)
        if (auto r = add_node(node, mat4(1.0f), 0); !r) return r.error();
    }
    if (!any_uvs_) mesh_.uvs.clear();
    if (!any_colors_) mesh_.colors.clear();
    if (primitives_without_normals_ > 0) {
      if (primitives_without_normals_ < primitives_)
        reporter_.info(std::string(subject_) + ": " + std::to_string(primitives_without_normals_) +
                       " primitives have no NORMAL; ignoring the file's normals");
      mesh_.normals.clear();
    }
    if (skipped_primitives_ > 0)
      reporter_.warn(std::string(subject_) + ": skipped " + std::to_string(skipped_primitives_) +
                     " point or line primitives");
    if (uses_materials_ && !geometry_only_)
      add_materials();
    else
      mesh_.triangle_materials.clear();
    return std::move(mesh_);
  }

 private:
  Result<void> add_node(int index, const mat4& parent, std::size_t depth) {
    if (index < 0 || static_cast<std::size_t>(index) >= model_.nodes.size())
      return make_error(subject_, "no node " + std::to_string(index));
    if (depth > model_.nodes.size()) return make_error(subject_, "the node hierarchy has a cycle");
    const tinygltf::Node& node = model_.nodes[index];
    const mat4 world = parent * local_transform(node);
    if (node.mesh >= 0)
      if (auto r = add_mesh(node.mesh, world); !r) return r;
    for (int child : node.children)
      if (auto r = add_node(child, world, depth + 1); !r) return r;
    return {};
  }

  Result<void> add_mesh(int index, const mat4& world) {
    if (index < 0 || static_cast<std::size_t>(index) >= model_.meshes.size())
      return make_error(subject_, "no mesh " + std::to_string(index));
    const std::vector<tinygltf::Primitive>& primitives = model_.meshes[index].primitives;
    for (std::size_t p = 0; p < primitives.size(); ++p)
      if (auto r =
              add_primitive(primitives[p], world, "mesh " + std::to_string(index) + " primitive " + std::to_string(p));
          !r)
        return r;
    return {};
  }

  Result<void> add_primitive(const tinygltf::Primitive& primitive, const mat4& world, const std::string& what) {
    const int mode = primitive.mode < 0 ? TINYGLTF_MODE_TRIANGLES : primitive.mode;
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN) {
      ++skipped_primitives_;
      return {};
    }
    auto attribute = [&](const char* name) -> std::optional<Result<AccessorData>> {
      const auto it = primitive.attributes.find(name);
      if (it == primitive.attributes.end()) return std::nullopt;
      return locate_accessor(model_, it->second, subject_, what + " " + name);
    };
    const auto positions = attribute("POSITION");
    if (!positions) return make_error(subject_, what + " has no POSITION");
    if (!*positions) return positions->error();
    const AccessorData& position_data = positions->value();
    const std::size_t count = position_data.count;
    const std::size_t base = mesh_.positions.size();

    const mat3 normal_matrix = glm::transpose(glm::inverse(mat3(world)));
    for (std::size_t i = 0; i < count; ++i)
      mesh_.positions.push_back(vec3(world * vec4(vec3(read_element(position_data, i, vec4(0.0f))), 1.0f)));

    ++primitives_;
    mesh_.normals.resize(base + count, vec3(0.0f, 0.0f, 1.0f));
    if (const auto normals = attribute("NORMAL")) {
      if (!*normals) return normals->error();
      if (normals->value().count < count) return make_error(subject_, what + " has fewer normals than positions");
      for (std::size_t i = 0; i < count; ++i) {
        const vec3 n = normal_matrix * vec3(read_element(normals->value(), i, vec4(0.0f)));
        mesh_.normals[base + i] = glm::length(n) > 0.0f ? glm::normalize(n) : vec3(0.0f, 0.0f, 1.0f);
      }
    } else {
      ++primitives_without_normals_;
    }
    mesh_.uvs.resize(base + count, vec2(0.0f));
    if (const auto uvs = attribute("TEXCOORD_0")) {
      if (!*uvs) return uvs->error();
      if (uvs->value().count < count) return make_error(subject_, what + " has fewer TEXCOORD_0 than positions");
      for (std::size_t i = 0; i < count; ++i) mesh_.uvs[base + i] = vec2(read_element(uvs->value(), i, vec4(0.0f)));
      any_uvs_ = true;
    }
    mesh_.colors.resize(base + count, vec4(1.0f));
    if (const auto colors = attribute("COLOR_0")) {
      if (!*colors) return colors->error();
      if (colors->value().count < count) return make_error(subject_, what + " has fewer COLOR_0 than positions");
      for (std::size_t i = 0; i < count; ++i) mesh_.colors[base + i] = read_element(colors->value(), i, vec4(1.0f));
      any_colors_ = true;
    }

    std::vector<std::uint32_t> corners;
    if (primitive.indices >= 0) {
      auto indices = read_indices(model_, primitive.indices, subject_, what + " indices");
      if (!indices) return indices.error();
      corners = std::move(indices).value();
    } else {
      corners.resize(count);
      for (std::size_t i = 0; i < count; ++i) corners[i] = static_cast<std::uint32_t>(i);
    }
    for (std::uint32_t c : corners)
      if (c >= count)
        return make_error(
            subject_, what + ": index " + std::to_string(c) + " out of range (" + std::to_string(count) + " vertices)");

    // A mirroring transform turns counter-clockwise triangles clockwise.
    const bool mirrored = glm::determinant(mat3(world)) < 0.0f;
    const std::uint32_t material =
        primitive.material >= 0 ? static_cast<std::uint32_t>(primitive.material) : kNoMaterial;
    uses_materials_ = uses_materials_ || primitive.material >= 0;
    auto add_triangle = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
      if (mirrored) std::swap(b, c);
      for (std::uint32_t v : {a, b, c}) mesh_.indices.push_back(static_cast<std::uint32_t>(base) + v);
      mesh_.triangle_materials.push_back(material);
    };
    // Strip and fan orders from glTF 2.0 §3.7.2.1.
    if (mode == TINYGLTF_MODE_TRIANGLES) {
      for (std::size_t i = 0; i + 2 < corners.size(); i += 3) add_triangle(corners[i], corners[i + 1], corners[i + 2]);
    } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
      for (std::size_t i = 0; i + 2 < corners.size(); ++i)
        i % 2 == 0 ? add_triangle(corners[i], corners[i + 1], corners[i + 2])
                   : add_triangle(corners[i + 1], corners[i], corners[i + 2]);
    } else {
      for (std::size_t i = 1; i + 1 < corners.size(); ++i) add_triangle(corners[0], corners[i], corners[i + 1]);
    }
    return {};
  }

  void add_materials() {
    for (const tinygltf::Material& source : model_.materials) {
      Material material;
      material.name = source.name;
      const std::vector<double>& factor = source.pbrMetallicRoughness.baseColorFactor;
      if (factor.size() == 4) material.base_color = vec4(factor[0], factor[1], factor[2], factor[3]);
      const tinygltf::TextureInfo& info = source.pbrMetallicRoughness.baseColorTexture;
      if (info.index >= 0) {
        if (info.texCoord != 0)
          reporter_.warn(std::string(subject_) + ": material '" + source.name + "' uses TEXCOORD_" +
                         std::to_string(info.texCoord) + "; only TEXCOORD_0 is read");
        const int image =
            static_cast<std::size_t>(info.index) < model_.textures.size() ? model_.textures[info.index].source : -1;
        if (image >= 0 && static_cast<std::size_t>(image) < model_.images.size())
          material.base_color_texture = to_rgba8(model_.images[image]);
        if (material.base_color_texture.empty())
          reporter_.warn(std::string(subject_) + ": material '" + source.name +
                         "': base colour texture could not be decoded");
      }
      mesh_.materials.push_back(std::move(material));
    }
    const std::uint32_t fallback = static_cast<std::uint32_t>(mesh_.materials.size());
    bool needs_fallback = false;
    for (std::uint32_t& m : mesh_.triangle_materials) {
      if (m == kNoMaterial || m >= fallback) {
        m = fallback;
        needs_fallback = true;
      }
    }
    if (needs_fallback) mesh_.materials.push_back(Material{"default", vec4(1.0f), {}});
  }

  static constexpr std::uint32_t kNoMaterial = ~0u;
  const tinygltf::Model& model_;
  std::string_view subject_;
  const Reporter& reporter_;
  const bool geometry_only_;
  Mesh mesh_;
  std::size_t primitives_ = 0, primitives_without_normals_ = 0, skipped_primitives_ = 0;
  bool any_uvs_ = false, any_colors_ = false, uses_materials_ = false;
};

}  // namespace

Result<Mesh> read_gltf(const std::filesystem::path& path, bool binary, std::string_view subject,
                       const Reporter& reporter, bool geometry_only) {
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  // Geometry only: images are read past, not decoded (an 8k texture is 256 MB).
  if (geometry_only)
    loader.SetImageLoader([](tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*,
                             int, void*) { return true; },
                          nullptr);
  std::string error, warning;
  bool ok = false;
  try {
    ok = binary ? loader.LoadBinaryFromFile(&model, &error, &warning, path.string())
                : loader.LoadASCIIFromFile(&model, &error, &warning, path.string());
  } catch (const std::exception& e) {
    return make_error(subject, std::string("tinygltf: ") + e.what());
  }
  if (!ok)
    return make_error(subject, "cannot read as glTF: " +
                                   (error.empty() ? std::string("tinygltf gave no reason") : first_line(error)));
  if (!warning.empty()) reporter.warn(std::string(subject) + ": " + first_line(warning));
  return GltfMeshBuilder(model, subject, reporter, geometry_only).build();
}

// From sizes alone, before anything is parsed (polygon_stream.hpp says why 5 times):
// the file's bytes, and for a .gltf those of the external files its "uri"s name
// (found by a plain scan of the text; images included, which overestimates a little).
std::uint64_t estimate_gltf_memory(const std::filesystem::path& path, bool binary, std::uint64_t limit) {
  constexpr std::uint64_t kTimesTheBytes = 5;
  std::error_code ec;
  std::uint64_t bytes = std::filesystem::file_size(path, ec);
  if (ec) return 0;  // the read names the problem
  if (binary || kTimesTheBytes * bytes > limit) return kTimesTheBytes * bytes;
  std::ifstream in(path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (std::size_t at = text.find("\"uri\""); at != std::string::npos; at = text.find("\"uri\"", at + 1)) {
    std::size_t p = at + 5;
    while (p < text.size() && (std::isspace(static_cast<unsigned char>(text[p])) || text[p] == ':')) ++p;
    if (p >= text.size() || text[p] != '"') continue;
    std::string uri;
    for (++p; p < text.size() && text[p] != '"'; ++p) {
      if (text[p] == '\\' && p + 1 < text.size()) ++p;  // "\/" is "/"
      uri += text[p];
    }
    if (uri.rfind("data:", 0) == 0) continue;  // embedded: in the file's own bytes
    std::uint64_t size = std::filesystem::file_size(path.parent_path() / uri, ec);
    if (!ec) {
      bytes += size;
      continue;
    }
    // Percent-encoded, as URIs are ("my%20mesh.bin"; newer tinygltf decodes them).
    std::string decoded;
    for (std::size_t i = 0; i < uri.size(); ++i) {
      if (uri[i] == '%' && i + 2 < uri.size() && std::isxdigit(static_cast<unsigned char>(uri[i + 1])) &&
          std::isxdigit(static_cast<unsigned char>(uri[i + 2]))) {
        decoded += static_cast<char>(std::stoi(uri.substr(i + 1, 2), nullptr, 16));
        i += 2;
      } else {
        decoded += uri[i];
      }
    }
    size = std::filesystem::file_size(path.parent_path() / decoded, ec);
    if (!ec) bytes += size;
  }
  return kTimesTheBytes * bytes;
}

}  // namespace ictinus::detail
