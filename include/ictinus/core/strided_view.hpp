// ictinus/core/strided_view.hpp: a read-only view of `count` elements of type T
// laid `stride` bytes apart, so interleaved vertex data is read in place
// (meshoptimizer's habit: nobody repacks vertices to call an algorithm).
// Runtime header: allocates nothing.
#pragma once

#include <cassert>
#include <concepts>
#include <cstddef>
#include <ranges>
#include <span>

namespace ictinus {

template <typename T>
class StridedView {
 public:
  StridedView() = default;
  StridedView(const void* data, std::size_t count, std::size_t stride = sizeof(T))
      : data_(static_cast<const std::byte*>(data)), count_(count), stride_(stride) {
    assert(stride >= sizeof(T) || count <= 1);
  }
  // Any contiguous range of T (std::vector, std::span, std::array): a tight view.
  template <std::ranges::contiguous_range R>
  requires std::same_as<std::ranges::range_value_t<R>, T> StridedView(const R& range)
      : StridedView(std::ranges::data(range), std::ranges::size(range), sizeof(T)) {}

  // A view of one member of an array of structs: StridedView<vec3>::of(vertices, &Vertex::position).
  template <typename S>
  static StridedView of(std::span<const S> structs, T S::*member) {
    if (structs.empty()) return {};
    return StridedView(&(structs.data()->*member), structs.size(), sizeof(S));
  }

  std::size_t size() const { return count_; }
  bool empty() const { return count_ == 0; }
  std::size_t stride() const { return stride_; }

  const T& operator[](std::size_t i) const {
    assert(i < count_);
    return *reinterpret_cast<const T*>(data_ + i * stride_);
  }

  class Iterator {
   public:
    using value_type = T;
    using difference_type = std::ptrdiff_t;
    Iterator() = default;
    Iterator(const std::byte* p, std::size_t stride) : p_(p), stride_(stride) {}
    const T& operator*() const { return *reinterpret_cast<const T*>(p_); }
    Iterator& operator++() {
      p_ += stride_;
      return *this;
    }
    Iterator operator++(int) {
      Iterator old = *this;
      ++*this;
      return old;
    }
    bool operator==(const Iterator& o) const { return p_ == o.p_; }

   private:
    const std::byte* p_ = nullptr;
    std::size_t stride_ = 0;
  };
  Iterator begin() const { return Iterator(data_, stride_); }
  Iterator end() const { return Iterator(data_ + count_ * stride_, stride_); }

 private:
  const std::byte* data_ = nullptr;
  std::size_t count_ = 0;
  std::size_t stride_ = sizeof(T);
};

}  // namespace ictinus
