// ictinus/streaming/gl_pages.hpp: video memory as a few large pages that take the
// bytes handed to them (tier streaming_gl).
//
// Allocating a GL buffer (or texture) per streamed buffer would cost a name, a
// driver allocation and a vertex-array switch per draw; instead each buffer is a
// range of a page, so the buffers of one page draw in one multi-draw.
//
//   GlBufferPages   pages of N vertex streams (strides given) plus u32 indices, a
//                   section each, every page a region of one GL buffer (grown by
//                   doubling, its contents copied), so that one shader resource
//                   reaches every page (a visibility buffer's resolve); a buffer
//                   takes a range of each section of a page (RangeAllocator, first
//                   fit over the pages in order, else a new page); the user's
//                   PageSetup declares each page's vertex formats.
//   GlTexturePages  pages of 2D texture arrays, one per plane (albedo, normal map,
//                   ...: RGBA8 texels each), one side and level count per page; a
//                   buffer's texture takes a layer of every plane.
//
// Both free a page once nothing is left in it. Neither knows what the bytes mean:
// the streamed renderer (pipeline_gl) binds them to its shaders. Requires a current
// GL context; not thread-safe.
#pragma once

#include <ictinus/gl/objects.hpp>
#include <ictinus/streaming/range_allocator.hpp>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <vector>

namespace ictinus::streaming {

// A buffer page's vertices at most (32 MB per 32-byte stream), unless one buffer is larger.
inline constexpr std::uint64_t kMaxPageVertices = 1u << 20;
// A page's bytes at most, unless one buffer is larger.
inline constexpr std::uint64_t kMaxPageBytes = 128u << 20;
inline constexpr std::uint64_t kTexturePageBytes = 64u << 20;  // about, per texture page (at least one layer)

// Elements per buffer page: vertices (of every stream) and indices.
struct PageCapacity {
  std::uint64_t vertices = 0, indices = 0;
};

// The buffers the pages are for: the largest one's counts and the totals over all.
struct PagedBuffers {
  std::uint64_t largest_vertices = 0, largest_indices = 0;
  std::uint64_t all_vertices = 0, all_indices = 0;
};

// Pages of about a quarter of `video_budget` (at most kMaxPageVertices vertices and
// kMaxPageBytes), never smaller than the largest buffer, with indices in the buffers' own proportion
// and a tenth to spare. `vertex_bytes`: one vertex in all streams.
PageCapacity buffer_page_capacity(const PagedBuffers& buffers, std::uint64_t vertex_bytes, std::uint64_t video_budget);

// Where one buffer lies: its page, its vertices (in every stream: the element of each
// stream's section) and its indices (elements of the shared buffer, as GL's element
// offsets and DrawElementsIndirectCommand::firstIndex count them).
struct BufferRange {
  std::uint32_t page = 0;
  std::uint32_t first_vertex = 0, vertex_count = 0;
  std::uint32_t first_index = 0, index_count = 0;
};

class GlBufferPages {
 public:
  // Declares a page's vertex array `vao`: binds `buffer` at each stream's byte offset
  // (`stream_offsets`, one per stride, in order) and the attribute formats. The buffer
  // is already the array's element buffer. Called for each new page, and for every
  // page again when the buffer grows (a new GL buffer).
  using PageSetup = std::function<void(GLuint vao, GLuint buffer, std::span<const std::uint64_t> stream_offsets)>;

  GlBufferPages(std::vector<std::uint32_t> strides, PageCapacity capacity, PageSetup setup);

  // Room for a buffer of these counts: the first page with both, else a new page (of
  // at least the buffer's size) in the first free slot, at the lowest free region of
  // the buffer (growing it if none is large enough). Every buffer takes at least one
  // element of each, so that every range is its own.
  BufferRange place(std::uint32_t vertex_count, std::uint32_t index_count);
  // `bytes` (at most range.vertex_count elements of the stream's stride) into the
  // range's vertices of stream `stream`; `bytes` (u32 indices, at most
  // range.index_count, into the buffer's own vertices) into its indices.
  void upload(const BufferRange& range, std::size_t stream, std::span<const std::byte> bytes) const;
  void upload_indices(const BufferRange& range, std::span<const std::byte> bytes) const;
  // Gives the range back; a page left empty is freed (its vertex array deleted, its
  // region of the buffer free for the next page).
  void release(const BufferRange& range);

  GLuint vertex_array(std::uint32_t page) const { return pages_[page]->vao.id(); }
  GLuint buffer() const { return buffer_.id(); }  // every page's; 0 before the first page
  GLuint buffer(std::uint32_t) const { return buffer_.id(); }
  // Byte offsets in buffer(): of each stream's section of the page, then of its indices'.
  std::uint64_t stream_offset(std::uint32_t page, std::size_t stream) const { return pages_[page]->offsets[stream]; }
  std::uint64_t index_offset(std::uint32_t page) const { return pages_[page]->offsets.back(); }
  bool has_page(std::uint32_t page) const { return page < pages_.size() && pages_[page]; }
  std::size_t page_count() const;                      // pages in use
  std::size_t slots() const { return pages_.size(); }  // page numbers so far: has_page() is false past them
  std::span<const std::uint32_t> strides() const { return strides_; }
  std::uint64_t vertex_bytes() const;                            // one vertex in all streams
  std::uint64_t bytes() const;                                   // bytes of the pages in use, their free space included
  std::uint64_t buffer_bytes() const { return buffer_.size(); }  // the buffer's: the pages, and regions free

 private:
  struct Page {
    std::uint64_t base = 0, bytes = 0;   // its region of the buffer
    std::vector<std::uint64_t> offsets;  // each stream's section, then the indices' (in the buffer)
    gl::VertexArray vao;
    RangeAllocator vertices, index_space;
  };
  std::vector<std::uint32_t> strides_;
  PageCapacity capacity_;
  PageSetup setup_;
  gl::Buffer buffer_;
  std::vector<std::optional<Page>> pages_;    // empty slots are reused
  std::uint64_t region(std::uint64_t bytes);  // the lowest free region of `bytes`, the buffer grown to hold it
  void set_up(const Page& page) const;
};

// One layer of a texture page: a buffer's texture in every plane.
struct TextureLayer {
  std::uint32_t page = 0, layer = 0;
};

class GlTexturePages {
 public:
  // `formats`: each plane's internal format, 4 bytes per texel (GL_SRGB8_ALPHA8,
  // GL_RGBA8). `max_layers`: layers per page at most (the caller's limit: say, what
  // its draw ids can tell apart), also held to GL_MAX_ARRAY_TEXTURE_LAYERS.
  GlTexturePages(std::vector<GLenum> formats, std::uint32_t max_layers);

  // A free layer of a page of `side` and `levels` mip levels (levels <= log2(side) + 1):
  // the first such page with one, else a new page of about kTexturePageBytes in the
  // first free slot. Sampled trilinearly over its levels, clamped to the edge.
  TextureLayer place(int side, int levels);
  // Level `level` of plane `plane` of the layer: (side >> level)^2 RGBA8 texels, row by
  // row as glTextureSubImage3D takes them.
  void upload(const TextureLayer& at, std::size_t plane, int level, std::span<const std::byte> texels) const;
  // Gives the layer back; a page with every layer free is freed.
  void release(const TextureLayer& at);
  // Binds the page's plane i to texture unit units[i].
  void bind(std::uint32_t page, std::span<const GLuint> units) const;

  GLuint texture(std::uint32_t page, std::size_t plane) const { return pages_[page]->planes[plane].id(); }
  bool has_page(std::uint32_t page) const { return page < pages_.size() && pages_[page]; }
  std::size_t page_count() const;                      // pages in use
  std::size_t slots() const { return pages_.size(); }  // page numbers so far: has_page() is false past them
  std::uint32_t layers(std::uint32_t page) const { return pages_[page]->layers; }
  std::uint32_t max_layers() const { return max_layers_; }
  std::uint64_t layer_bytes(int side, int levels) const;  // one layer, all planes and levels
  std::uint64_t bytes() const;                            // GPU bytes of all pages, free layers included

 private:
  struct Page {
    int side = 0, levels = 0;
    std::vector<gl::Texture> planes;
    std::vector<std::uint32_t> free_layers;  // the unused, the next to take at the back
    std::uint32_t layers = 0;
  };
  std::vector<GLenum> formats_;
  std::uint32_t max_layers_ = 1;
  std::vector<std::optional<Page>> pages_;  // empty slots are reused
};

}  // namespace ictinus::streaming
