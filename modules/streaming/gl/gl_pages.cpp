// streaming_gl: buffer and texture pages in video memory; see include/ictinus/streaming/gl_pages.hpp.
#include <ictinus/streaming/gl_pages.hpp>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <utility>

namespace ictinus::streaming {

namespace {

// The elements a buffer of `n` takes in a page: an empty one still takes one, so that
// every allocation is a range of its own.
std::uint64_t extent(std::uint32_t n) { return std::max<std::uint64_t>(n, 1); }

constexpr std::uint64_t kTexelBytes = 4;  // every plane RGBA8

// Pages and their sections start at multiples of this (any storage-block or vertex
// alignment a driver asks for).
constexpr std::uint64_t kSectionAlignment = 256;
std::uint64_t align_section(std::uint64_t bytes) {
  return (bytes + kSectionAlignment - 1) / kSectionAlignment * kSectionAlignment;
}

// The first empty slot of `slots`, appended if there is none.
template <typename T>
std::uint32_t free_slot(std::vector<std::optional<T>>& slots) {
  std::uint32_t slot = 0;
  while (slot < slots.size() && slots[slot]) ++slot;
  if (slot == slots.size()) slots.emplace_back();
  return slot;
}

template <typename T>
std::size_t count_used(const std::vector<std::optional<T>>& slots) {
  return static_cast<std::size_t>(
      std::count_if(slots.begin(), slots.end(), [](const auto& s) { return s.has_value(); }));
}

}  // namespace

PageCapacity buffer_page_capacity(const PagedBuffers& buffers, std::uint64_t vertex_bytes, std::uint64_t video_budget) {
  const std::uint64_t largest_vertices = std::max<std::uint64_t>(buffers.largest_vertices, 1);
  const std::uint64_t largest_indices = std::max<std::uint64_t>(buffers.largest_indices, 3);
  const double indices_per_vertex =
      buffers.all_vertices ? double(buffers.all_indices) / double(buffers.all_vertices) : 3.0;
  const std::uint64_t budget_vertices = video_budget / std::uint64_t(double(vertex_bytes) + 4.0 * indices_per_vertex);
  // A whole page within one storage block, its indices' spare included.
  const double page_bytes_per_vertex = double(vertex_bytes) + 4.0 * indices_per_vertex * 1.1;
  const auto block_vertices = std::uint64_t(double(kMaxPageBytes - 8 * kSectionAlignment) / page_bytes_per_vertex);
  PageCapacity c;
  c.vertices = std::max(largest_vertices, std::min({kMaxPageVertices, block_vertices, budget_vertices / 4}));
  c.indices = std::max(largest_indices, std::uint64_t(std::ceil(double(c.vertices) * indices_per_vertex * 1.1)));
  return c;
}

GlBufferPages::GlBufferPages(std::vector<std::uint32_t> strides, PageCapacity capacity, PageSetup setup)
    : strides_(std::move(strides)), capacity_(capacity), setup_(std::move(setup)) {}

BufferRange GlBufferPages::place(std::uint32_t vertex_count, std::uint32_t index_count) {
  BufferRange r{.vertex_count = vertex_count, .index_count = index_count};
  const auto fit = [&](Page& p) {
    const auto v = p.vertices.allocate(extent(vertex_count));
    if (!v) return false;
    const auto i = p.index_space.allocate(extent(index_count));
    if (!i) {
      p.vertices.release(*v, extent(vertex_count));
      return false;
    }
    r.first_vertex = static_cast<std::uint32_t>(*v);
    r.first_index = static_cast<std::uint32_t>(*i + p.offsets.back() / sizeof(std::uint32_t));
    return true;
  };
  for (std::uint32_t p = 0; p < pages_.size(); ++p)
    if (pages_[p] && fit(*pages_[p])) {
      r.page = p;
      return r;
    }
  r.page = free_slot(pages_);
  Page& page = pages_[r.page].emplace();
  const std::uint64_t vertices = std::max(capacity_.vertices, extent(vertex_count));
  const std::uint64_t indices = std::max(capacity_.indices, extent(index_count));
  page.vertices = RangeAllocator(vertices);
  page.index_space = RangeAllocator(indices);
  std::uint64_t bytes = 0;
  for (const std::uint32_t stride : strides_) {
    page.offsets.push_back(bytes);
    bytes = align_section(bytes + vertices * stride);
  }
  page.offsets.push_back(bytes);
  const std::uint64_t page_bytes = align_section(bytes + indices * sizeof(std::uint32_t));
  page.base = region(page_bytes);  // before page.bytes is set: the new page takes no region yet
  page.bytes = page_bytes;
  for (std::uint64_t& o : page.offsets) o += page.base;
  page.vao = gl::VertexArray::create();
  set_up(page);
  const bool placed = fit(page);
  (void)placed;  // a new page holds any one buffer
  return r;
}

std::uint64_t GlBufferPages::region(std::uint64_t bytes) {
  // First fit among the gaps between the pages in use, else after the last.
  std::vector<std::pair<std::uint64_t, std::uint64_t>> taken;  // [base, end) of each page placed
  for (const std::optional<Page>& p : pages_)
    if (p && p->bytes > 0) taken.emplace_back(p->base, p->base + p->bytes);
  std::sort(taken.begin(), taken.end());
  std::uint64_t base = 0;
  for (const auto& [begin, end] : taken) {
    if (begin >= base + bytes) break;
    base = std::max(base, end);
  }
  if (base + bytes > buffer_.size()) {
    // Grown by doubling, the pages' bytes copied; every page's vertex array follows.
    gl::Buffer grown =
        gl::Buffer::uninitialized(std::max(base + bytes, 2 * std::uint64_t(buffer_.size())), GL_DYNAMIC_STORAGE_BIT);
    if (buffer_.size() > 0) glCopyNamedBufferSubData(buffer_.id(), grown.id(), 0, 0, GLsizeiptr(buffer_.size()));
    buffer_ = std::move(grown);
    for (const std::optional<Page>& p : pages_)
      if (p && p->bytes > 0) set_up(*p);
  }
  return base;
}

void GlBufferPages::set_up(const Page& page) const {
  glVertexArrayElementBuffer(page.vao.id(), buffer_.id());
  if (setup_) setup_(page.vao.id(), buffer_.id(), std::span(page.offsets).first(strides_.size()));
}

void GlBufferPages::upload(const BufferRange& range, std::size_t stream, std::span<const std::byte> bytes) const {
  if (bytes.empty()) return;
  const std::uint64_t stride = strides_[stream];
  assert(bytes.size() <= extent(range.vertex_count) * stride);
  const Page& page = *pages_[range.page];
  glNamedBufferSubData(buffer_.id(), GLintptr(page.offsets[stream] + range.first_vertex * stride),
                       GLsizeiptr(bytes.size()), bytes.data());
}

void GlBufferPages::upload_indices(const BufferRange& range, std::span<const std::byte> bytes) const {
  if (bytes.empty()) return;
  assert(bytes.size() <= extent(range.index_count) * sizeof(std::uint32_t));
  glNamedBufferSubData(buffer_.id(), GLintptr(std::uint64_t{range.first_index} * sizeof(std::uint32_t)),
                       GLsizeiptr(bytes.size()), bytes.data());
}

void GlBufferPages::release(const BufferRange& range) {
  Page& page = *pages_[range.page];
  page.vertices.release(range.first_vertex, extent(range.vertex_count));
  page.index_space.release(range.first_index - page.offsets.back() / sizeof(std::uint32_t), extent(range.index_count));
  if (page.vertices.empty()) pages_[range.page].reset();  // its GL objects go with it
}

std::size_t GlBufferPages::page_count() const { return count_used(pages_); }

std::uint64_t GlBufferPages::vertex_bytes() const {
  std::uint64_t bytes = 0;
  for (const std::uint32_t stride : strides_) bytes += stride;
  return bytes;
}

std::uint64_t GlBufferPages::bytes() const {
  std::uint64_t bytes = 0;
  for (const std::optional<Page>& p : pages_)
    if (p) bytes += p->bytes;
  return bytes;
}

GlTexturePages::GlTexturePages(std::vector<GLenum> formats, std::uint32_t max_layers) : formats_(std::move(formats)) {
  GLint gl_max = 1;
  glGetIntegerv(GL_MAX_ARRAY_TEXTURE_LAYERS, &gl_max);
  max_layers_ = std::clamp<std::uint32_t>(max_layers, 1, static_cast<std::uint32_t>(std::max(gl_max, 1)));
}

std::uint64_t GlTexturePages::layer_bytes(int side, int levels) const {
  std::uint64_t texels = 0;
  for (int level = 0; level < levels; ++level) texels += std::uint64_t(side >> level) * std::uint64_t(side >> level);
  return texels * kTexelBytes * formats_.size();
}

TextureLayer GlTexturePages::place(int side, int levels) {
  TextureLayer at;
  const auto fits = [&](const std::optional<Page>& p) {
    return p && p->side == side && p->levels == levels && !p->free_layers.empty();
  };
  while (at.page < pages_.size() && !fits(pages_[at.page])) ++at.page;
  if (at.page == pages_.size()) {
    at.page = free_slot(pages_);
    Page& p = pages_[at.page].emplace();
    p.side = side;
    p.levels = levels;
    p.layers = static_cast<std::uint32_t>(std::clamp<std::uint64_t>(
        kTexturePageBytes / std::max<std::uint64_t>(layer_bytes(side, levels), 1), 1, max_layers_));
    for (std::uint32_t layer = p.layers; layer-- > 0;) p.free_layers.push_back(layer);
    for (const GLenum format : formats_) {
      gl::Texture a = gl::Texture::create_2d_array(format, side, side, static_cast<int>(p.layers), levels);
      a.sample_linear_clamped(levels);
      p.planes.push_back(std::move(a));
    }
  }
  Page& p = *pages_[at.page];
  at.layer = p.free_layers.back();
  p.free_layers.pop_back();
  return at;
}

void GlTexturePages::upload(const TextureLayer& at, std::size_t plane, int level,
                            std::span<const std::byte> texels) const {
  const Page& p = *pages_[at.page];
  const int side = p.side >> level;
  assert(texels.size() == std::size_t(side) * std::size_t(side) * kTexelBytes);
  glTextureSubImage3D(p.planes[plane].id(), level, 0, 0, static_cast<GLint>(at.layer), side, side, 1, GL_RGBA,
                      GL_UNSIGNED_BYTE, texels.data());
}

void GlTexturePages::release(const TextureLayer& at) {
  Page& p = *pages_[at.page];
  p.free_layers.push_back(at.layer);
  if (p.free_layers.size() == p.layers) pages_[at.page].reset();
}

void GlTexturePages::bind(std::uint32_t page, std::span<const GLuint> units) const {
  const Page& p = *pages_[page];
  for (std::size_t i = 0; i < units.size() && i < p.planes.size(); ++i) glBindTextureUnit(units[i], p.planes[i].id());
}

std::size_t GlTexturePages::page_count() const { return count_used(pages_); }

std::uint64_t GlTexturePages::bytes() const {
  std::uint64_t bytes = 0;
  for (const std::optional<Page>& p : pages_)
    if (p) bytes += p->layers * layer_bytes(p->side, p->levels);
  return bytes;
}

}  // namespace ictinus::streaming
