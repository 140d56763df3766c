// ictinus/streaming/range_allocator.hpp: first-fit allocation of contiguous ranges
// in a fixed capacity (elements of a GPU buffer page), with freed neighbours merged.
// Runtime header: the standard library only. O(free ranges) per call.
#pragma once

#include <cstdint>
#include <iterator>
#include <map>
#include <optional>

namespace ictinus::streaming {

class RangeAllocator {
 public:
  explicit RangeAllocator(std::uint64_t capacity = 0) : capacity_(capacity) {
    if (capacity > 0) free_[0] = capacity;
  }

  std::uint64_t capacity() const { return capacity_; }
  std::uint64_t used() const { return used_; }
  bool empty() const { return used_ == 0; }

  // The offset of `size` free elements (the lowest that fits), or nothing.
  std::optional<std::uint64_t> allocate(std::uint64_t size) {
    if (size == 0) return std::nullopt;
    for (auto it = free_.begin(); it != free_.end(); ++it) {
      if (it->second < size) continue;
      const std::uint64_t offset = it->first, left = it->second - size;
      free_.erase(it);
      if (left > 0) free_[offset + size] = left;
      used_ += size;
      return offset;
    }
    return std::nullopt;
  }

  // Returns [offset, offset + size), which allocate() gave, merging it with free neighbours.
  void release(std::uint64_t offset, std::uint64_t size) {
    used_ -= size;
    auto next = free_.lower_bound(offset);
    if (next != free_.end() && next->first == offset + size) {
      size += next->second;
      next = free_.erase(next);
    }
    if (next != free_.begin()) {
      auto previous = std::prev(next);
      if (previous->first + previous->second == offset) {
        previous->second += size;
        return;
      }
    }
    free_[offset] = size;
  }

  std::size_t free_ranges() const { return free_.size(); }

 private:
  std::uint64_t capacity_ = 0, used_ = 0;
  std::map<std::uint64_t, std::uint64_t> free_;  // offset -> size, no two adjacent
};

}  // namespace ictinus::streaming
