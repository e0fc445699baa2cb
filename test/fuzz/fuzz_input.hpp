// Reads a fuzz input as a sequence of values (operations, frames, numbers). Past the end every
// read returns zeros, so a target never reads outside the input and short inputs stay valid.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <type_traits>

namespace ascento::fuzz {

class Input {
 public:
  Input(const std::uint8_t* data, std::size_t size) : p_(data), n_(size) {}
  bool empty() const { return i_ >= n_; }
  std::size_t remaining() const { return empty() ? 0 : n_ - i_; }
  std::uint8_t byte() { return empty() ? 0 : p_[i_++]; }
  template <class T>
  T take() {
    static_assert(std::is_trivially_copyable_v<T>);
    unsigned char b[sizeof(T)] = {};
    for (auto& c : b) c = byte();
    T v;
    std::memcpy(&v, b, sizeof v);
    return v;
  }
  // Up to `n` bytes (fewer at the end).
  std::string bytes(std::size_t n) {
    const std::size_t k = n < remaining() ? n : remaining();
    std::string s(reinterpret_cast<const char*>(p_ + i_), k);
    i_ += k;
    return s;
  }

 private:
  const std::uint8_t* p_;
  std::size_t n_;
  std::size_t i_ = 0;
};

// A broken invariant is a finding: say which and stop, as libFuzzer expects of a crash.
#define ASCENTO_FUZZ_CHECK(cond, ...)                                                   \
  do {                                                                                  \
    if (!(cond)) {                                                                      \
      std::fprintf(stderr, "%s:%d: invariant broken: %s: ", __FILE__, __LINE__, #cond); \
      std::fprintf(stderr, __VA_ARGS__);                                                \
      std::fprintf(stderr, "\n");                                                       \
      std::abort();                                                                     \
    }                                                                                   \
  } while (0)

}  // namespace ascento::fuzz
