// A bump allocator over one block, with a sizing mode: run the same
// reservation code once with no block to learn the total, then for real.
// This keeps the decoder's memory a single, precomputed allocation.
//
// Under AddressSanitizer every allocation is followed by a poisoned redzone,
// so an overflow from one array into the next is reported although all of
// them share one heap block; release() lifts the poisoning before the block
// goes back to its owner.
#pragma once

#include <cstddef>
#include <cstdint>

#if defined(__SANITIZE_ADDRESS__)
#define DMC_ARENA_REDZONES 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define DMC_ARENA_REDZONES 1
#endif
#endif
#ifdef DMC_ARENA_REDZONES
#include <sanitizer/asan_interface.h>
#endif

namespace dmc {

class Arena {
 public:
  Arena() = default;  // sizing mode
  Arena(void* block, size_t size) : base_(static_cast<uint8_t*>(block)), size_(size) {}
  Arena(const Arena&) = delete;
  Arena& operator=(const Arena&) = delete;

  template <typename T>
  T* alloc(uint64_t count) {
    used_ = (used_ + 15) & ~uint64_t(15);
    uint64_t bytes = count * sizeof(T);
    uint64_t offset = used_;
    used_ += bytes;
#ifdef DMC_ARENA_REDZONES
    used_ += kRedzone;
    if (base_ && used_ <= size_) ASAN_POISON_MEMORY_REGION(base_ + offset + bytes, kRedzone);
#endif
    if (!base_ || used_ > size_) return nullptr;
    return reinterpret_cast<T*>(base_ + offset);
  }

  uint64_t used() const { return used_; }
  bool sizing() const { return base_ == nullptr; }

  // Makes the whole block addressable again (a no-op without the sanitizer);
  // call it before the block is freed or handed back to the caller.
  void release() {
#ifdef DMC_ARENA_REDZONES
    if (base_) ASAN_UNPOISON_MEMORY_REGION(base_, size_);
#endif
  }

 private:
#ifdef DMC_ARENA_REDZONES
  static constexpr uint64_t kRedzone = 32;
#endif
  uint8_t* base_ = nullptr;
  uint64_t size_ = 0;
  uint64_t used_ = 0;
};

}  // namespace dmc
