// A bump allocator over one block, with a sizing mode: run the same
// reservation code once with no block to learn the total, then for real.
// This keeps the decoder's memory a single, precomputed allocation.
#pragma once

#include <cstddef>
#include <cstdint>

namespace dmc {

class Arena {
 public:
  Arena() = default;  // sizing mode
  Arena(void* block, size_t size) : base_(static_cast<uint8_t*>(block)), size_(size) {}

  template <typename T>
  T* alloc(uint64_t count) {
    used_ = (used_ + 15) & ~uint64_t(15);
    uint64_t bytes = count * sizeof(T);
    uint64_t offset = used_;
    used_ += bytes;
    if (!base_ || used_ > size_) return nullptr;
    return reinterpret_cast<T*>(base_ + offset);
  }

  uint64_t used() const { return used_; }
  bool sizing() const { return base_ == nullptr; }

 private:
  uint8_t* base_ = nullptr;
  uint64_t size_ = 0;
  uint64_t used_ = 0;
};

}  // namespace dmc
