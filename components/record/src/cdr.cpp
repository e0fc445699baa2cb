#include "ascento/record/cdr.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <sstream>

namespace ascento::cdr {
namespace {

using idl::Field;
using idl::Prim;
using idl::Struct;

std::string element_path(const std::string& path, const Field& f, std::uint64_t index) {
  std::string p = path.empty() ? f.name : path + "." + f.name;
  if (!f.dims.empty()) p += "[" + std::to_string(index) + "]";
  return p;
}

template <class T>
T byteswap_if(T v, bool swap) {
  if (!swap) return v;
  auto bytes = std::bit_cast<std::array<std::uint8_t, sizeof(T)>>(v);
  std::reverse(bytes.begin(), bytes.end());
  return std::bit_cast<T>(bytes);
}

class Decoder {
 public:
  Decoder(std::span<const std::byte> body, bool big_endian) : body_(body), swap_(big_endian) {}

  YAML::Node structure(const Struct& s, const std::string& path) {
    YAML::Node out(YAML::NodeType::Map);
    for (const auto& f : s.fields) {
      if (f.dims.empty()) {
        out[f.name] = element(f, element_path(path, f, 0));
      } else {
        out[f.name] = array(f, path, 0, 0);
      }
    }
    return out;
  }

 private:
  // Nested dimensions: a sequence per dimension, elements at the innermost.
  YAML::Node array(const Field& f, const std::string& path, std::size_t dim, std::uint64_t base) {
    YAML::Node seq(YAML::NodeType::Sequence);
    std::uint64_t stride = 1;
    for (std::size_t d = dim + 1; d < f.dims.size(); ++d) stride *= f.dims[d];
    for (std::uint32_t i = 0; i < f.dims[dim]; ++i) {
      const std::uint64_t index = base + i * stride;
      if (dim + 1 < f.dims.size()) {
        seq.push_back(array(f, path, dim + 1, index));
      } else {
        seq.push_back(element(f, element_path(path, f, index)));
      }
    }
    if (f.type != Prim::kStruct) seq.SetStyle(YAML::EmitterStyle::Flow);
    return seq;
  }

  template <class T>
  T read(const std::string& path) {
    offset_ = (offset_ + sizeof(T) - 1) / sizeof(T) * sizeof(T);
    if (offset_ + sizeof(T) > body_.size()) {
      throw CdrError(path + ": payload ends at byte " + std::to_string(body_.size() + 4) +
                     ", needs " + std::to_string(offset_ + sizeof(T) + 4) +
                     " (encapsulation header included)");
    }
    T v;
    std::memcpy(&v, body_.data() + offset_, sizeof(T));
    offset_ += sizeof(T);
    return byteswap_if(v, swap_);
  }

  YAML::Node element(const Field& f, const std::string& path) {
    switch (f.type) {
      case Prim::kBool: {
        const auto b = read<std::uint8_t>(path);
        if (b > 1) throw CdrError(path + ": boolean byte is " + std::to_string(b) + ", not 0 or 1");
        return YAML::Node(b == 1);
      }
      case Prim::kChar:
        return YAML::Node(std::string(1, static_cast<char>(read<std::uint8_t>(path))));
      case Prim::kOctet:
      case Prim::kUint8:
        return YAML::Node(static_cast<unsigned>(read<std::uint8_t>(path)));
      case Prim::kInt8:
        return YAML::Node(static_cast<int>(read<std::int8_t>(path)));
      case Prim::kInt16:
        return YAML::Node(read<std::int16_t>(path));
      case Prim::kUint16:
        return YAML::Node(read<std::uint16_t>(path));
      case Prim::kInt32:
        return YAML::Node(read<std::int32_t>(path));
      case Prim::kUint32:
        return YAML::Node(read<std::uint32_t>(path));
      case Prim::kInt64:
        return YAML::Node(static_cast<long long>(read<std::int64_t>(path)));
      case Prim::kUint64:
        return YAML::Node(static_cast<unsigned long long>(read<std::uint64_t>(path)));
      case Prim::kFloat:
        return YAML::Node(read<float>(path));
      case Prim::kDouble:
        return YAML::Node(read<double>(path));
      case Prim::kString: {
        const auto len = read<std::uint32_t>(path);
        if (len == 0) throw CdrError(path + ": string length 0 (CDR counts the NUL)");
        if (f.string_bound && len - 1 > f.string_bound) {
          throw CdrError(path + ": string of " + std::to_string(len - 1) +
                         " characters exceeds its bound " + std::to_string(f.string_bound));
        }
        if (offset_ + len > body_.size()) {
          throw CdrError(path + ": string of " + std::to_string(len) +
                         " bytes runs past the payload end");
        }
        const char* p = reinterpret_cast<const char*>(body_.data() + offset_);
        if (p[len - 1] != '\0') throw CdrError(path + ": string is not NUL-terminated");
        // A CDR string holds no NUL before its end (encode() refuses one just as well).
        if (const void* nul = std::memchr(p, '\0', len - 1)) {
          throw CdrError(path + ": string holds a NUL at character " +
                         std::to_string(static_cast<const char*>(nul) - p) + " of " +
                         std::to_string(len - 1));
        }
        offset_ += len;
        return YAML::Node(std::string(p, len - 1));
      }
      case Prim::kStruct:
        return structure(*f.nested, path);
    }
    return {};
  }

  std::span<const std::byte> body_;
  bool swap_;
  std::size_t offset_ = 0;
};

struct OutOfRange {};

class Encoder {
 public:
  explicit Encoder(std::vector<std::byte>& out) : out_(out) {}

  void structure(const Struct& s, const YAML::Node& v, const std::string& path) {
    if (v && !v.IsNull() && !v.IsMap()) {
      throw CdrError((path.empty() ? s.name : path) + ": expected a mapping for " + s.name);
    }
    if (v && v.IsMap()) {
      for (const auto& kv : v) {
        if (!kv.first.IsScalar())
          throw CdrError((path.empty() ? s.name : path) + ": a member name must be a plain name");
        const auto key = kv.first.Scalar();
        bool known = false;
        for (const auto& f : s.fields) known = known || f.name == key;
        if (!known) {
          std::string names;
          for (const auto& f : s.fields) names += (names.empty() ? "" : ", ") + f.name;
          throw CdrError((path.empty() ? "" : path + ".") + key + ": " + s.name +
                         " has no member '" + key + "' (members: " + names + ")");
        }
      }
    }
    for (const auto& f : s.fields) {
      const YAML::Node fv = (v && v.IsMap()) ? v[f.name] : YAML::Node();
      if (f.dims.empty()) {
        element(f, fv, element_path(path, f, 0));
      } else {
        array(f, fv, path, 0, 0);
      }
    }
  }

 private:
  void array(const Field& f, const YAML::Node& v, const std::string& path, std::size_t dim,
             std::uint64_t base) {
    const std::string here = (path.empty() ? "" : path + ".") + f.name;
    if (v && !v.IsNull() && (!v.IsSequence() || v.size() != f.dims[dim])) {
      throw CdrError(here + ": expected a sequence of " + std::to_string(f.dims[dim]) + " values");
    }
    std::uint64_t stride = 1;
    for (std::size_t d = dim + 1; d < f.dims.size(); ++d) stride *= f.dims[d];
    for (std::uint32_t i = 0; i < f.dims[dim]; ++i) {
      const YAML::Node ev = (v && v.IsSequence()) ? v[i] : YAML::Node();
      const std::uint64_t index = base + i * stride;
      if (dim + 1 < f.dims.size()) {
        array(f, ev, path, dim + 1, index);
      } else {
        element(f, ev, element_path(path, f, index));
      }
    }
  }

  template <class T>
  void put(T v) {
    const std::size_t body = out_.size() - 4;
    const std::size_t pad = (sizeof(T) - body % sizeof(T)) % sizeof(T);
    out_.insert(out_.end(), pad, std::byte{0});
    const auto* p = reinterpret_cast<const std::byte*>(&v);
    out_.insert(out_.end(), p, p + sizeof(T));
  }

  static std::string text(const YAML::Node& v) {
    return v.IsScalar() ? v.Scalar() : "(not a scalar)";
  }

  template <class T>
  T integer(const YAML::Node& v, const std::string& path) {
    if (!v || v.IsNull()) return T{0};
    if (!v.IsScalar()) throw CdrError(path + ": expected an integer");
    // Through the widest type, then range-checked, so 300 for a uint8 is an error, not 44.
    try {
      if constexpr (std::is_signed_v<T>) {
        const auto x = v.as<long long>();
        if (x < std::numeric_limits<T>::min() || x > std::numeric_limits<T>::max())
          throw OutOfRange{};
        return static_cast<T>(x);
      } else {
        const std::string& s = v.Scalar();
        if (!s.empty() && s[0] == '-') throw OutOfRange{};
        const auto x = v.as<unsigned long long>();
        if (x > std::numeric_limits<T>::max()) throw OutOfRange{};
        return static_cast<T>(x);
      }
    } catch (const OutOfRange&) {
      throw CdrError(path + ": '" + text(v) + "' is not an integer in range [" +
                     std::to_string(+std::numeric_limits<T>::min()) + ", " +
                     std::to_string(+std::numeric_limits<T>::max()) + "]");
    } catch (const YAML::Exception&) {
      throw CdrError(path + ": '" + text(v) + "' is not an integer in [" +
                     std::to_string(+std::numeric_limits<T>::min()) + ", " +
                     std::to_string(+std::numeric_limits<T>::max()) + "]");
    }
  }

  template <class T>
  T real(const YAML::Node& v, const std::string& path) {
    if (!v || v.IsNull()) return T{0};
    try {
      if (!v.IsScalar()) throw YAML::TypedBadConversion<double>(v.Mark());
      return static_cast<T>(v.as<double>());
    } catch (const YAML::Exception&) {
      throw CdrError(path + ": '" + text(v) + "' is not a number");
    }
  }

  void element(const Field& f, const YAML::Node& v, const std::string& path) {
    switch (f.type) {
      case Prim::kBool: {
        bool b = false;
        if (v && !v.IsNull()) {
          try {
            b = v.as<bool>();
          } catch (const YAML::Exception&) {
            throw CdrError(path + ": '" + text(v) + "' is not a boolean");
          }
        }
        return put<std::uint8_t>(b ? 1 : 0);
      }
      case Prim::kChar: {
        std::string s = (v && !v.IsNull()) ? v.as<std::string>() : std::string(1, '\0');
        if (s.size() != 1) throw CdrError(path + ": expected one character, got '" + s + "'");
        return put<std::uint8_t>(static_cast<std::uint8_t>(s[0]));
      }
      case Prim::kOctet:
      case Prim::kUint8:
        return put(integer<std::uint8_t>(v, path));
      case Prim::kInt8:
        return put(integer<std::int8_t>(v, path));
      case Prim::kInt16:
        return put(integer<std::int16_t>(v, path));
      case Prim::kUint16:
        return put(integer<std::uint16_t>(v, path));
      case Prim::kInt32:
        return put(integer<std::int32_t>(v, path));
      case Prim::kUint32:
        return put(integer<std::uint32_t>(v, path));
      case Prim::kInt64:
        return put(integer<std::int64_t>(v, path));
      case Prim::kUint64:
        return put(integer<std::uint64_t>(v, path));
      case Prim::kFloat:
        return put(real<float>(v, path));
      case Prim::kDouble:
        return put(real<double>(v, path));
      case Prim::kString: {
        std::string s;
        if (v && !v.IsNull()) {
          if (!v.IsScalar()) throw CdrError(path + ": expected a string");
          s = v.Scalar();
        }
        if (f.string_bound && s.size() > f.string_bound) {
          throw CdrError(path + ": string of " + std::to_string(s.size()) +
                         " characters exceeds its bound " + std::to_string(f.string_bound));
        }
        if (s.find('\0') != std::string::npos) throw CdrError(path + ": string holds a NUL");
        put<std::uint32_t>(static_cast<std::uint32_t>(s.size() + 1));
        const auto* p = reinterpret_cast<const std::byte*>(s.c_str());
        out_.insert(out_.end(), p, p + s.size() + 1);
        return;
      }
      case Prim::kStruct:
        return structure(*f.nested, v, path);
    }
  }

  std::vector<std::byte>& out_;
};

}  // namespace

YAML::Node decode(const idl::Struct& s, std::span<const std::byte> payload) {
  if (payload.size() < 4) {
    throw CdrError(s.name + ": payload of " + std::to_string(payload.size()) +
                   " bytes has no encapsulation header");
  }
  const auto b0 = static_cast<std::uint8_t>(payload[0]);
  const auto kind = static_cast<std::uint8_t>(payload[1]);
  if (b0 != 0 || (kind != kCdrLe && kind != kCdrBe)) {
    throw CdrError(s.name + ": encapsulation 0x" + [&] {
      char buf[8];
      std::snprintf(buf, sizeof buf, "%02x%02x", b0, kind);
      return std::string(buf);
    }() + " is neither CDR_LE (0x0001) nor CDR_BE (0x0000)");
  }
  // Host is little endian (x86-64, arm64 as deployed); a big-endian payload is swapped.
  static_assert(std::endian::native == std::endian::little);
  return Decoder(payload.subspan(4), kind == kCdrBe).structure(s, "");
}

std::vector<std::byte> encode(const idl::Struct& s, const YAML::Node& value) {
  std::vector<std::byte> out = {std::byte{0}, std::byte{kCdrLe}, std::byte{0}, std::byte{0}};
  Encoder(out).structure(s, value, "");
  return out;
}

std::string to_yaml_text(const YAML::Node& decoded) {
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e.SetFloatPrecision(9);
  e << decoded;
  return e.c_str();
}

std::optional<HeaderFields> read_header(std::span<const std::byte> payload) {
  if (payload.size() < 20 || payload[0] != std::byte{0}) return std::nullopt;
  const auto kind = static_cast<std::uint8_t>(payload[1]);
  if (kind != kCdrLe && kind != kCdrBe) return std::nullopt;
  const bool swap = kind == kCdrBe;
  HeaderFields h;
  std::memcpy(&h.stamp_ns, payload.data() + 4, 8);
  std::memcpy(&h.seq, payload.data() + 12, 4);
  std::memcpy(&h.source_id, payload.data() + 16, 4);
  h.stamp_ns = byteswap_if(h.stamp_ns, swap);
  h.seq = byteswap_if(h.seq, swap);
  h.source_id = byteswap_if(h.source_id, swap);
  return h;
}

}  // namespace ascento::cdr
