// streaming_gl's pages on a real headless context (llvmpipe), read back from GL:
//   - bytes uploaded to a buffer range (every stream and the indices) read back
//     identical, also after other ranges of the same page were written;
//   - over random places and releases no two live ranges overlap (their bytes all
//     read back intact), and every range lies inside its page's buffers;
//   - a released range is placed again at the same offsets; a page left empty is
//     freed (its GL objects deleted) and its slot reused; a buffer larger than a page
//     gets a page of its own size;
//   - texture layers (each plane, each level) read back exactly as uploaded; pages
//     are per (side, levels), hold at most max_layers layers, are freed when every
//     layer is free, and sample trilinearly, clamped, over their levels.
#include <ictinus/gl/context.hpp>
#include <ictinus/streaming/gl_pages.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <map>
#include <memory>
#include <random>
#include <vector>

using namespace ictinus;
using streaming::BufferRange;
using streaming::GlBufferPages;
using streaming::GlTexturePages;
using streaming::TextureLayer;

namespace {

std::vector<std::byte> random_bytes(std::size_t n, std::mt19937& rng) {
  std::vector<std::byte> bytes(n);
  for (std::byte& b : bytes) b = std::byte(rng() & 0xff);
  return bytes;
}

std::vector<std::byte> read_buffer(GLuint buffer, std::uint64_t offset, std::size_t n) {
  std::vector<std::byte> bytes(n);
  glGetNamedBufferSubData(buffer, GLintptr(offset), GLsizeiptr(n), bytes.data());
  return bytes;
}

GLint buffer_size(GLuint buffer) {
  GLint size = 0;
  glGetNamedBufferParameteriv(buffer, GL_BUFFER_SIZE, &size);
  return size;
}

class GlPagesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto context = gl::Context::create({}, Reporter::stderr_reporter());
    ASSERT_TRUE(context.ok()) << context.error().message;
    context_ = std::move(*context);
  }

  // Pages of `capacity` with the streamed renderer's streams (fine, coarse, two
  // ambient); the setup callback records what each new page was given.
  GlBufferPages buffer_pages(streaming::PageCapacity capacity) {
    return GlBufferPages(strides_, capacity, [this](GLuint vao, GLuint buffer, std::span<const std::uint64_t> streams) {
      setups_.push_back({vao, buffer, std::vector<std::uint64_t>(streams.begin(), streams.end())});
    });
  }

  // One buffer's bytes: per stream and the indices, random.
  struct Contents {
    std::vector<std::vector<std::byte>> streams;
    std::vector<std::byte> indices;
  };
  Contents upload(const GlBufferPages& pages, const BufferRange& r) {
    Contents c;
    for (std::size_t s = 0; s < strides_.size(); ++s) {
      c.streams.push_back(random_bytes(std::size_t(r.vertex_count) * strides_[s], rng_));
      pages.upload(r, s, c.streams.back());
    }
    c.indices = random_bytes(std::size_t(r.index_count) * 4, rng_);
    pages.upload_indices(r, c.indices);
    return c;
  }
  void expect_contents(const GlBufferPages& pages, const BufferRange& r, const Contents& c) {
    for (std::size_t s = 0; s < strides_.size(); ++s)
      EXPECT_EQ(read_buffer(pages.buffer(r.page),
                            pages.stream_offset(r.page, s) + std::uint64_t{r.first_vertex} * strides_[s],
                            c.streams[s].size()),
                c.streams[s])
          << "stream " << s << " of the range at page " << r.page << ", vertex " << r.first_vertex;
    EXPECT_EQ(read_buffer(pages.buffer(r.page), std::uint64_t{r.first_index} * 4, c.indices.size()), c.indices)
        << "indices of the range at page " << r.page << ", index " << r.first_index;
  }

  struct Setup {
    GLuint vao, buffer;
    std::vector<std::uint64_t> streams;  // byte offsets
  };
  const std::vector<std::uint32_t> strides_{32, 32, 16, 16};
  std::vector<Setup> setups_;
  std::mt19937 rng_{20060730};
  std::unique_ptr<gl::Context> context_;
};

TEST_F(GlPagesTest, UploadedBytesReadBackIdentical) {
  GlBufferPages pages = buffer_pages({.vertices = 64, .indices = 192});
  const BufferRange a = pages.place(10, 30);
  const Contents ca = upload(pages, a);
  const BufferRange b = pages.place(20, 60);
  const Contents cb = upload(pages, b);
  ASSERT_EQ(a.page, b.page);
  EXPECT_EQ(a.vertex_count, 10u);
  EXPECT_EQ(a.index_count, 30u);
  expect_contents(pages, a, ca);  // intact after b's upload into the same page
  expect_contents(pages, b, cb);

  // The page was set up once: a region of the shared buffer, a section per stream in
  // order (each holding the page's vertices, aligned for any binding), then the
  // indices; the buffer is also the array's element buffer.
  ASSERT_EQ(setups_.size(), 1u);
  EXPECT_EQ(setups_[0].vao, pages.vertex_array(a.page));
  EXPECT_EQ(setups_[0].buffer, pages.buffer(a.page));
  ASSERT_EQ(setups_[0].streams.size(), strides_.size());
  for (std::size_t s = 0; s < strides_.size(); ++s) {
    EXPECT_EQ(setups_[0].streams[s], pages.stream_offset(a.page, s));
    EXPECT_EQ(pages.stream_offset(a.page, s) % 256, 0u);
    const std::uint64_t end = s + 1 < strides_.size() ? pages.stream_offset(a.page, s + 1) : pages.index_offset(a.page);
    EXPECT_GE(end, pages.stream_offset(a.page, s) + 64 * strides_[s]) << "stream " << s;
  }
  GLint element_buffer = 0;
  glGetVertexArrayiv(pages.vertex_array(a.page), GL_ELEMENT_ARRAY_BUFFER_BINDING, &element_buffer);
  EXPECT_EQ(GLuint(element_buffer), pages.buffer(a.page));
  EXPECT_GE(buffer_size(pages.buffer()), GLint(pages.index_offset(a.page) + 192 * 4));
  EXPECT_GE(a.first_index * 4, pages.index_offset(a.page));  // element offsets into the page buffer
  EXPECT_EQ(pages.vertex_bytes(), 96u);
  EXPECT_EQ(pages.bytes(), 64u * 96 + 192 * 4);
  EXPECT_EQ(glGetError(), GLenum(GL_NO_ERROR));
}

TEST_F(GlPagesTest, LiveRangesNeverOverlap) {
  GlBufferPages pages = buffer_pages({.vertices = 200, .indices = 600});
  std::vector<std::pair<BufferRange, Contents>> live;
  std::uniform_int_distribution<std::uint32_t> count(0, 60);
  for (int step = 0; step < 300; ++step) {
    if (!live.empty() && rng_() % 3 == 0) {
      const std::size_t victim = rng_() % live.size();
      pages.release(live[victim].first);
      live.erase(live.begin() + std::ptrdiff_t(victim));
      continue;
    }
    const std::uint32_t vertices = count(rng_), indices = 3 * count(rng_);
    const BufferRange r = pages.place(vertices, indices);
    live.emplace_back(r, upload(pages, r));
  }
  ASSERT_GT(pages.page_count(), 1u);  // the sequence spans several pages
  // Per page, every live range (an empty buffer still takes one element) inside the
  // page and clear of every other.
  std::map<std::uint32_t, std::vector<BufferRange>> by_page;
  for (const auto& [r, c] : live) {
    ASSERT_TRUE(pages.has_page(r.page));
    EXPECT_LE(pages.stream_offset(r.page, 0) + std::uint64_t(r.first_vertex + std::max(r.vertex_count, 1u)) * 32,
              pages.stream_offset(r.page, 1));
    EXPECT_GE(std::uint64_t{r.first_index} * 4, pages.index_offset(r.page));
    EXPECT_LE(std::int64_t(r.first_index + std::max(r.index_count, 1u)) * 4, buffer_size(pages.buffer(r.page)));
    by_page[r.page].push_back(r);
  }
  const auto disjoint = [](std::uint32_t a, std::uint32_t an, std::uint32_t b, std::uint32_t bn) {
    return a + std::max(an, 1u) <= b || b + std::max(bn, 1u) <= a;
  };
  for (const auto& [page, ranges] : by_page)
    for (std::size_t i = 0; i < ranges.size(); ++i)
      for (std::size_t j = i + 1; j < ranges.size(); ++j) {
        const BufferRange &a = ranges[i], &b = ranges[j];
        EXPECT_TRUE(disjoint(a.first_vertex, a.vertex_count, b.first_vertex, b.vertex_count))
            << "page " << page << ": vertices at " << a.first_vertex << " and " << b.first_vertex;
        EXPECT_TRUE(disjoint(a.first_index, a.index_count, b.first_index, b.index_count))
            << "page " << page << ": indices at " << a.first_index << " and " << b.first_index;
      }
  // And what each wrote is still there: no upload reached into another range.
  for (const auto& [r, c] : live) expect_contents(pages, r, c);
  EXPECT_EQ(glGetError(), GLenum(GL_NO_ERROR));
}

TEST_F(GlPagesTest, ReleasedSpaceIsPlacedAgain) {
  GlBufferPages pages = buffer_pages({.vertices = 64, .indices = 192});
  const BufferRange a = pages.place(16, 48);
  pages.place(16, 48);  // after a, so that a's space is a hole, not the free tail
  pages.release(a);
  const BufferRange c = pages.place(16, 48);
  EXPECT_EQ(c.page, a.page);
  EXPECT_EQ(c.first_vertex, a.first_vertex);
  EXPECT_EQ(c.first_index, a.first_index);
  EXPECT_EQ(pages.page_count(), 1u);
  // Empty buffers still take a range of their own.
  const BufferRange e1 = pages.place(0, 0), e2 = pages.place(0, 0);
  EXPECT_EQ(e1.page, e2.page);
  EXPECT_NE(e1.first_vertex, e2.first_vertex);
  EXPECT_NE(e1.first_index, e2.first_index);
}

TEST_F(GlPagesTest, EmptiedPageIsFreed) {
  GlBufferPages pages = buffer_pages({.vertices = 64, .indices = 192});
  const std::uint64_t page_bytes = 64 * 96 + 192 * 4;
  const BufferRange a = pages.place(40, 60);
  const BufferRange b = pages.place(40, 60);  // no room left in a's page
  ASSERT_NE(a.page, b.page);
  EXPECT_EQ(pages.page_count(), 2u);
  EXPECT_EQ(pages.bytes(), 2 * page_bytes);
  const GLuint b_vao = pages.vertex_array(b.page);
  const std::uint64_t b_base = pages.stream_offset(b.page, 0);
  pages.release(b);
  EXPECT_FALSE(pages.has_page(b.page));
  EXPECT_EQ(pages.page_count(), 1u);
  EXPECT_EQ(pages.bytes(), page_bytes);
  EXPECT_FALSE(glIsVertexArray(b_vao));
  // Indices alone can fill a page too: then the next buffer goes to a new page, in the freed slot.
  const BufferRange d = pages.place(4, 180);
  EXPECT_EQ(d.page, b.page);
  EXPECT_EQ(pages.stream_offset(d.page, 0), b_base);  // in b's freed region of the buffer
  EXPECT_GE(setups_.size(), 3u);  // every new page set up (and every page again when the buffer grew)
  EXPECT_EQ(setups_.back().vao, pages.vertex_array(d.page));
  // A buffer larger than a page gets a page of its size, and its bytes fit.
  const BufferRange big = pages.place(100, 500);
  EXPECT_GE(pages.stream_offset(big.page, 1), 100u * 32);
  EXPECT_GE(buffer_size(pages.buffer()), GLint(pages.index_offset(big.page) + 500 * 4));
  expect_contents(pages, big, upload(pages, big));
  for (const BufferRange& r : {a, d, big}) pages.release(r);
  EXPECT_EQ(pages.page_count(), 0u);
  EXPECT_EQ(pages.bytes(), 0u);
  EXPECT_EQ(glGetError(), GLenum(GL_NO_ERROR));
}

// Pages share one buffer, grown as pages are added: every page's bytes survive each
// growth, no two pages' regions overlap, and every page's vertex array is set up again
// on the current buffer (as its element buffer too).
TEST_F(GlPagesTest, PagesShareOneBufferThatGrows) {
  GlBufferPages pages = buffer_pages({.vertices = 64, .indices = 192});
  std::vector<std::pair<BufferRange, Contents>> live;
  std::vector<GLuint> buffers;
  for (int i = 0; i < 12; ++i) {
    const BufferRange r = pages.place(50, 150);  // one a page
    live.emplace_back(r, upload(pages, r));
    if (buffers.empty() || buffers.back() != pages.buffer()) buffers.push_back(pages.buffer());
  }
  EXPECT_EQ(pages.page_count(), 12u);
  EXPECT_GE(buffers.size(), 3u) << "the buffer should have grown, by doubling";
  EXPECT_LE(buffers.size(), 6u) << "by doubling, not a page at a time";
  EXPECT_FALSE(glIsBuffer(buffers.front())) << "a grown buffer replaces the old one";
  for (const auto& [r, c] : live) {
    expect_contents(pages, r, c);
    GLint element_buffer = 0;
    glGetVertexArrayiv(pages.vertex_array(r.page), GL_ELEMENT_ARRAY_BUFFER_BINDING, &element_buffer);
    EXPECT_EQ(GLuint(element_buffer), pages.buffer()) << "page " << r.page;
  }
  for (std::size_t i = 0; i < live.size(); ++i)
    for (std::size_t j = i + 1; j < live.size(); ++j) {
      const std::uint64_t a = pages.stream_offset(live[i].first.page, 0),
                          b = pages.stream_offset(live[j].first.page, 0);
      EXPECT_GE(a > b ? a - b : b - a, pages.bytes() / 12) << "pages " << i << " and " << j << " overlap";
    }
  // The last setup of every page names the current buffer.
  std::map<GLuint, GLuint> last_buffer;  // vao -> buffer
  for (const Setup& s : setups_) last_buffer[s.vao] = s.buffer;
  for (const auto& [r, c] : live) EXPECT_EQ(last_buffer[pages.vertex_array(r.page)], pages.buffer());
  EXPECT_EQ(glGetError(), GLenum(GL_NO_ERROR));
}

TEST(BufferPageCapacity, QuarterOfTheBudgetNeverBelowTheLargestBuffer) {
  // 96 bytes per vertex, 3 indices per vertex: 108 bytes per vertex with its indices.
  const streaming::PagedBuffers buffers{
      .largest_vertices = 1000, .largest_indices = 3000, .all_vertices = 100000, .all_indices = 300000};
  const streaming::PageCapacity c = streaming::buffer_page_capacity(buffers, 96, 108u * 40000);
  EXPECT_EQ(c.vertices, 10000u);
  EXPECT_NEAR(double(c.indices), 33000.0, 1.0);  // in proportion, a tenth to spare (rounded up)
  EXPECT_EQ(streaming::buffer_page_capacity(buffers, 96, 1000).vertices, 1000u);  // the largest buffer fits
  EXPECT_EQ(streaming::buffer_page_capacity(buffers, 96, std::uint64_t{1} << 40).vertices, streaming::kMaxPageVertices);
  // Wide vertices: the page (every stream and its indices) still fits one storage block.
  const streaming::PageCapacity wide = streaming::buffer_page_capacity(buffers, 400, std::uint64_t{1} << 40);
  EXPECT_LT(wide.vertices, streaming::kMaxPageVertices);
  EXPECT_LE(wide.vertices * 400 + wide.indices * 4, streaming::kMaxPageBytes);
  EXPECT_GT(wide.vertices * 400 + wide.indices * 4, streaming::kMaxPageBytes * 9 / 10);
}

TEST_F(GlPagesTest, TextureLayersReadBackIdentical) {
  GlTexturePages pages({GL_SRGB8_ALPHA8, GL_RGBA8}, 256);
  EXPECT_LE(pages.max_layers(), 256u);
  constexpr int kSide = 16, kLevels = 2;
  std::vector<std::pair<TextureLayer, std::vector<std::byte>>> uploads;  // per (layer, plane, level), in order
  std::vector<TextureLayer> layers;
  for (int i = 0; i < 3; ++i) {
    const TextureLayer at = pages.place(kSide, kLevels);
    layers.push_back(at);
    for (std::size_t plane = 0; plane < 2; ++plane)
      for (int level = 0; level < kLevels; ++level) {
        const int side = kSide >> level;
        uploads.emplace_back(at, random_bytes(std::size_t(side) * side * 4, rng_));
        pages.upload(at, plane, level, uploads.back().second);
      }
  }
  EXPECT_EQ(pages.page_count(), 1u);
  EXPECT_NE(layers[0].layer, layers[1].layer);
  EXPECT_NE(layers[1].layer, layers[2].layer);
  EXPECT_NE(layers[0].layer, layers[2].layer);
  std::size_t k = 0;
  for (const TextureLayer& at : layers)
    for (std::size_t plane = 0; plane < 2; ++plane)
      for (int level = 0; level < kLevels; ++level, ++k) {
        const int side = kSide >> level;
        std::vector<std::byte> back(std::size_t(side) * side * 4);
        glGetTextureSubImage(pages.texture(at.page, plane), level, 0, 0, GLint(at.layer), side, side, 1, GL_RGBA,
                             GL_UNSIGNED_BYTE, GLsizei(back.size()), back.data());
        EXPECT_EQ(back, uploads[k].second) << "layer " << at.layer << ", plane " << plane << ", level " << level;
      }
  // Sampled trilinearly over its levels, clamped to the edge, in the formats asked for.
  const GLuint albedo = pages.texture(0, 0);
  GLint value = 0;
  glGetTextureParameteriv(albedo, GL_TEXTURE_MIN_FILTER, &value);
  EXPECT_EQ(value, GL_LINEAR_MIPMAP_LINEAR);
  glGetTextureParameteriv(albedo, GL_TEXTURE_MAX_LEVEL, &value);
  EXPECT_EQ(value, kLevels - 1);
  glGetTextureParameteriv(albedo, GL_TEXTURE_WRAP_S, &value);
  EXPECT_EQ(value, GL_CLAMP_TO_EDGE);
  glGetTextureLevelParameteriv(albedo, 0, GL_TEXTURE_INTERNAL_FORMAT, &value);
  EXPECT_EQ(value, GL_SRGB8_ALPHA8);
  glGetTextureLevelParameteriv(pages.texture(0, 1), 0, GL_TEXTURE_INTERNAL_FORMAT, &value);
  EXPECT_EQ(value, GL_RGBA8);
  // bind() puts plane i on unit i of the list.
  const GLuint units[] = {3, 5};
  pages.bind(0, units);
  for (std::size_t plane = 0; plane < 2; ++plane) {
    glActiveTexture(GL_TEXTURE0 + units[plane]);
    glGetIntegerv(GL_TEXTURE_BINDING_2D_ARRAY, &value);
    EXPECT_EQ(GLuint(value), pages.texture(0, plane));
  }
  glActiveTexture(GL_TEXTURE0);
  EXPECT_EQ(pages.bytes(), pages.layers(0) * pages.layer_bytes(kSide, kLevels));
  EXPECT_EQ(pages.layer_bytes(kSide, kLevels), std::uint64_t(16 * 16 + 8 * 8) * 4 * 2);
  EXPECT_EQ(glGetError(), GLenum(GL_NO_ERROR));
}

TEST_F(GlPagesTest, TexturePagesPerSizeFullAndFreed) {
  GlTexturePages pages({GL_SRGB8_ALPHA8, GL_RGBA8}, 2);  // two layers per page at most
  ASSERT_EQ(pages.max_layers(), 2u);
  const TextureLayer a = pages.place(8, 1), b = pages.place(8, 1);
  EXPECT_EQ(a.page, b.page);
  EXPECT_EQ(pages.layers(a.page), 2u);
  const TextureLayer c = pages.place(8, 1);  // a's page is full
  EXPECT_NE(c.page, a.page);
  const TextureLayer other = pages.place(8, 2);  // another level count: a page of its own
  EXPECT_NE(other.page, a.page);
  EXPECT_NE(other.page, c.page);
  EXPECT_EQ(pages.page_count(), 3u);
  // A freed layer is taken again; a page is kept while any layer is in use.
  pages.release(a);
  EXPECT_TRUE(pages.has_page(b.page));
  const TextureLayer a2 = pages.place(8, 1);
  EXPECT_EQ(a2.page, a.page);
  EXPECT_EQ(a2.layer, a.layer);
  // A page with every layer free is freed, its textures deleted.
  const GLuint c_texture = pages.texture(c.page, 0);
  pages.release(c);
  EXPECT_FALSE(pages.has_page(c.page));
  EXPECT_FALSE(glIsTexture(c_texture));
  EXPECT_EQ(pages.page_count(), 2u);
  const std::uint64_t remaining = 2 * pages.layer_bytes(8, 1) + pages.layers(other.page) * pages.layer_bytes(8, 2);
  EXPECT_EQ(pages.bytes(), remaining);
  for (const TextureLayer& t : {a2, b, other}) pages.release(t);
  EXPECT_EQ(pages.page_count(), 0u);
  EXPECT_EQ(pages.bytes(), 0u);
  EXPECT_EQ(glGetError(), GLenum(GL_NO_ERROR));
}

}  // namespace
