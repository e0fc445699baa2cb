// A fixed-capacity byte buffer for stream parsers: bytes are appended at the end and consumed
// from the front; nothing allocates after construction.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace ascento::hardware::serial {

template <std::size_t N>
class ByteBuffer {
 public:
  // Appends as much as fits; returns the number of bytes taken.
  std::size_t append(const std::uint8_t* p, std::size_t n) noexcept {
    const std::size_t k = n < N - size_ ? n : N - size_;
    std::memcpy(buf_ + size_, p, k);
    size_ += k;
    return k;
  }
  void consume(std::size_t n) noexcept {
    if (n >= size_) {
      size_ = 0;
      return;
    }
    std::memmove(buf_, buf_ + n, size_ - n);
    size_ -= n;
  }
  // Drops the bytes before the first sync pair `first`, `second` (a `first` as the last byte
  // counts: its pair may be on the way); returns how many were dropped.
  std::size_t skip_to_sync(std::uint8_t first, std::uint8_t second) noexcept {
    std::size_t skip = 0;
    while (skip < size_ &&
           !(buf_[skip] == first && (skip + 1 >= size_ || buf_[skip + 1] == second))) {
      ++skip;
    }
    consume(skip);
    return skip;
  }
  const std::uint8_t* data() const noexcept { return buf_; }
  std::size_t size() const noexcept { return size_; }
  std::size_t space() const noexcept { return N - size_; }

 private:
  std::uint8_t buf_[N];
  std::size_t size_ = 0;
};

}  // namespace ascento::hardware::serial
