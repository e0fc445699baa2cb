#include "ascento/mcap/encoding.hpp"

#include <lz4frame.h>
#include <zstd.h>

#include <array>
#include <cstring>
#include <iterator>

namespace ascento::mcap {
namespace {

// Slicing-by-8 tables: a byte-at-a-time CRC would cap chunk writing at a few hundred MB/s.
struct CrcTables {
  std::array<std::array<std::uint32_t, 256>, 8> t{};
  CrcTables() {
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[0][i] = c;
    }
    for (std::uint32_t i = 0; i < 256; ++i) {
      for (int s = 1; s < 8; ++s) t[s][i] = (t[s - 1][i] >> 8) ^ t[0][t[s - 1][i] & 0xFFu];
    }
  }
};
const CrcTables& crc_tables() {
  static const CrcTables tables;
  return tables;
}

}  // namespace

// The MCAP chunk compression field, indexed by Compression (kNone = 0).
constexpr const char* kCompressionNames[] = {"", "zstd", "lz4"};
static_assert(std::size(kCompressionNames) == static_cast<std::size_t>(Compression::kLz4) + 1);

const char* compression_name(Compression c) {
  const auto i = static_cast<std::size_t>(c);
  return i < std::size(kCompressionNames) ? kCompressionNames[i] : "";
}

std::string to_string(const Problem& p) {
  return "offset " + std::to_string(p.offset) + ": " + p.what;
}

std::uint32_t crc32_update(std::uint32_t c, std::span<const std::byte> data) {
  const auto& t = crc_tables().t;
  const auto* p = reinterpret_cast<const std::uint8_t*>(data.data());
  std::size_t n = data.size();
  while (n >= 8) {
    std::uint32_t lo;
    std::uint32_t hi;
    std::memcpy(&lo, p, 4);  // little-endian host (x86-64, aarch64) assumed, as everywhere here
    std::memcpy(&hi, p + 4, 4);
    lo ^= c;
    c = t[7][lo & 0xFF] ^ t[6][(lo >> 8) & 0xFF] ^ t[5][(lo >> 16) & 0xFF] ^ t[4][lo >> 24] ^
        t[3][hi & 0xFF] ^ t[2][(hi >> 8) & 0xFF] ^ t[1][(hi >> 16) & 0xFF] ^ t[0][hi >> 24];
    p += 8;
    n -= 8;
  }
  while (n--) c = t[0][(c ^ *p++) & 0xFFu] ^ (c >> 8);
  return c;
}

std::uint32_t crc32(std::span<const std::byte> data) {
  return crc32_final(crc32_update(kCrc32Init, data));
}

// ---- ByteWriter ----

void ByteWriter::u8(std::uint8_t v) { out_.push_back(static_cast<std::byte>(v)); }
void ByteWriter::u16(std::uint16_t v) {
  for (int i = 0; i < 2; ++i) out_.push_back(static_cast<std::byte>(v >> (8 * i)));
}
void ByteWriter::u32(std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out_.push_back(static_cast<std::byte>(v >> (8 * i)));
}
void ByteWriter::u64(std::uint64_t v) {
  for (int i = 0; i < 8; ++i) out_.push_back(static_cast<std::byte>(v >> (8 * i)));
}
void ByteWriter::bytes(std::span<const std::byte> b) {
  out_.insert(out_.end(), b.begin(), b.end());
}
void ByteWriter::str(std::string_view s) {
  u32(static_cast<std::uint32_t>(s.size()));
  bytes(std::as_bytes(std::span(s.data(), s.size())));
}
void ByteWriter::string_map(const StringMap& m) {
  const std::size_t at = out_.size();
  u32(0);
  for (const auto& [k, v] : m) {
    str(k);
    str(v);
  }
  const auto len = static_cast<std::uint32_t>(out_.size() - at - 4);
  for (int i = 0; i < 4; ++i) out_[at + i] = static_cast<std::byte>(len >> (8 * i));
}
std::size_t ByteWriter::begin_record(Opcode op) {
  const std::size_t at = out_.size();
  u8(static_cast<std::uint8_t>(op));
  u64(0);
  return at;
}
void ByteWriter::end_record(std::size_t begin) {
  const std::uint64_t len = out_.size() - begin - kRecordPrefixBytes;
  for (int i = 0; i < 8; ++i) out_[begin + 1 + i] = static_cast<std::byte>(len >> (8 * i));
}

// ---- ByteReader ----

void ByteReader::need(std::size_t n, const char* field) const {
  if (data_.size() - pos_ < n) {
    throw FormatError(offset(), std::string("field '") + field + "' needs " + std::to_string(n) +
                                    " bytes but the record has " +
                                    std::to_string(data_.size() - pos_) + " left");
  }
}
std::uint8_t ByteReader::u8(const char* field) {
  need(1, field);
  return static_cast<std::uint8_t>(data_[pos_++]);
}
std::uint16_t ByteReader::u16(const char* field) {
  need(2, field);
  std::uint16_t v = 0;
  for (int i = 0; i < 2; ++i)
    v |= static_cast<std::uint16_t>(static_cast<std::uint8_t>(data_[pos_ + i]) << (8 * i));
  pos_ += 2;
  return v;
}
std::uint32_t ByteReader::u32(const char* field) {
  need(4, field);
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i)
    v |= static_cast<std::uint32_t>(static_cast<std::uint8_t>(data_[pos_ + i])) << (8 * i);
  pos_ += 4;
  return v;
}
std::uint64_t ByteReader::u64(const char* field) {
  need(8, field);
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i)
    v |= static_cast<std::uint64_t>(static_cast<std::uint8_t>(data_[pos_ + i])) << (8 * i);
  pos_ += 8;
  return v;
}
std::span<const std::byte> ByteReader::bytes(std::size_t n, const char* field) {
  need(n, field);
  auto r = data_.subspan(pos_, n);
  pos_ += n;
  return r;
}
std::string ByteReader::str(const char* field) {
  const std::uint32_t n = u32(field);
  const auto b = bytes(n, field);
  return std::string(reinterpret_cast<const char*>(b.data()), b.size());
}
StringMap ByteReader::string_map(const char* field) {
  const std::uint32_t n = u32(field);
  const std::uint64_t base = offset();
  ByteReader inner(bytes(n, field), base);
  StringMap m;
  while (inner.remaining() > 0) {
    std::string k = inner.str(field);
    m[std::move(k)] = inner.str(field);
  }
  return m;
}

// ---- compression ----

std::vector<std::byte> compress(Compression c, std::span<const std::byte> in, int level) {
  std::vector<std::byte> out;
  switch (c) {
    case Compression::kNone:
      out.assign(in.begin(), in.end());
      return out;
    case Compression::kZstd: {
      out.resize(ZSTD_compressBound(in.size()));
      const std::size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), level);
      if (ZSTD_isError(n)) throw std::runtime_error(std::string("zstd: ") + ZSTD_getErrorName(n));
      out.resize(n);
      return out;
    }
    case Compression::kLz4: {
      LZ4F_preferences_t prefs{};
      prefs.frameInfo.contentSize = in.size();
      out.resize(LZ4F_compressFrameBound(in.size(), &prefs));
      const std::size_t n =
          LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), &prefs);
      if (LZ4F_isError(n)) throw std::runtime_error(std::string("lz4: ") + LZ4F_getErrorName(n));
      out.resize(n);
      return out;
    }
  }
  throw std::invalid_argument("unknown compression");
}

Compression parse_compression(std::string_view name) {
  if (name.empty()) return Compression::kNone;
  if (name == "zstd") return Compression::kZstd;
  if (name == "lz4") return Compression::kLz4;
  throw std::invalid_argument("unsupported chunk compression '" + std::string(name) + "'");
}

namespace {

std::string size_mismatch(const char* what, std::uint64_t holds, std::uint64_t declared) {
  return std::string(what) + " holds " + std::to_string(holds) +
         " bytes, the chunk's uncompressed_size says " + std::to_string(declared);
}

// Checks the declared size against what a zstd frame itself says, before allocating: a corrupt
// size field must cost an error message, not a multi-gigabyte zero-filled buffer.
void check_zstd_frame(std::span<const std::byte> in, std::uint64_t uncompressed_size) {
  const unsigned long long frame_size = ZSTD_getFrameContentSize(in.data(), in.size());
  if (frame_size == ZSTD_CONTENTSIZE_ERROR) {
    throw std::runtime_error("zstd decompression failed: not a zstd frame");
  }
  if (frame_size != ZSTD_CONTENTSIZE_UNKNOWN && frame_size != uncompressed_size) {
    throw std::runtime_error(size_mismatch("zstd frame", frame_size, uncompressed_size));
  }
}

void check_lz4_frame(std::span<const std::byte> in, std::uint64_t uncompressed_size) {
  LZ4F_dctx* probe = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&probe, LZ4F_VERSION))) {
    throw std::runtime_error("lz4: cannot create a decompression context");
  }
  LZ4F_frameInfo_t fi{};
  std::size_t consumed = in.size();
  const std::size_t r = LZ4F_getFrameInfo(probe, &fi, in.data(), &consumed);
  LZ4F_freeDecompressionContext(probe);
  if (LZ4F_isError(r)) {
    throw std::runtime_error(std::string("lz4 decompression failed: ") + LZ4F_getErrorName(r));
  }
  if (fi.contentSize != 0 && fi.contentSize != uncompressed_size) {
    throw std::runtime_error(size_mismatch("lz4 frame", fi.contentSize, uncompressed_size));
  }
  // LZ4 cannot expand by much more than 255:1.
  if (uncompressed_size > 256 * static_cast<std::uint64_t>(in.size()) + 1024) {
    throw std::runtime_error("lz4 chunk of " + std::to_string(in.size()) +
                             " bytes cannot hold the " + std::to_string(uncompressed_size) +
                             " bytes its uncompressed_size says");
  }
}

void zstd_into(std::span<const std::byte> in, std::vector<std::byte>& out) {
  const std::size_t n = ZSTD_decompress(out.data(), out.size(), in.data(), in.size());
  if (ZSTD_isError(n)) {
    throw std::runtime_error(std::string("zstd decompression failed: ") + ZSTD_getErrorName(n));
  }
  if (n != out.size()) {
    throw std::runtime_error("zstd chunk decompressed to " + std::to_string(n) +
                             " bytes, its uncompressed_size says " + std::to_string(out.size()));
  }
}

void lz4_into(std::span<const std::byte> in, std::vector<std::byte>& out) {
  LZ4F_dctx* ctx = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) {
    throw std::runtime_error("lz4: cannot create a decompression context");
  }
  std::size_t done_in = 0;
  std::size_t done_out = 0;
  std::size_t hint = 1;
  while (hint != 0 && done_in < in.size()) {
    std::size_t src = in.size() - done_in;
    std::size_t dst = out.size() - done_out;
    hint = LZ4F_decompress(ctx, out.data() + done_out, &dst, in.data() + done_in, &src, nullptr);
    if (LZ4F_isError(hint)) {
      LZ4F_freeDecompressionContext(ctx);
      throw std::runtime_error(std::string("lz4 decompression failed: ") + LZ4F_getErrorName(hint));
    }
    done_in += src;
    done_out += dst;
    if (src == 0 && dst == 0) break;  // no progress: output full or input exhausted
  }
  LZ4F_freeDecompressionContext(ctx);
  if (hint != 0) throw std::runtime_error("lz4 frame is incomplete");
  if (done_out != out.size()) {
    throw std::runtime_error("lz4 chunk decompressed to " + std::to_string(done_out) +
                             " bytes, its uncompressed_size says " + std::to_string(out.size()));
  }
}

}  // namespace

std::vector<std::byte> decompress(std::string_view compression, std::span<const std::byte> in,
                                  std::uint64_t uncompressed_size) {
  const Compression c = parse_compression(compression);
  std::vector<std::byte> out;
  if (c == Compression::kNone) {
    if (in.size() != uncompressed_size) {
      throw std::runtime_error("uncompressed chunk holds " + std::to_string(in.size()) +
                               " bytes, its uncompressed_size says " +
                               std::to_string(uncompressed_size));
    }
    out.assign(in.begin(), in.end());
    return out;
  }
  // The declared size sizes the buffer: refuse absurd values instead of trying to allocate them
  // (a corrupt length must not take the process down).
  constexpr std::uint64_t kMaxChunk = std::uint64_t{1} << 30;
  if (uncompressed_size > kMaxChunk) {
    throw std::runtime_error("chunk uncompressed_size " + std::to_string(uncompressed_size) +
                             " is implausibly large");
  }
  if (c == Compression::kZstd) {
    check_zstd_frame(in, uncompressed_size);
  } else {
    check_lz4_frame(in, uncompressed_size);
  }
  out.resize(uncompressed_size);
  if (c == Compression::kZstd) {
    zstd_into(in, out);
  } else {
    lz4_into(in, out);
  }
  return out;
}

}  // namespace ascento::mcap
