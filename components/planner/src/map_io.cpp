#include "ascento/planner/map_io.hpp"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "ascento/framework/params.hpp"

namespace ascento::planner {
namespace {

// An int index (never negative here) as a container subscript.
constexpr std::size_t sz(int k) { return static_cast<std::size_t>(k); }

namespace fs = std::filesystem;

// map_saver's trinary shades.
constexpr unsigned kFreeShade = 254, kOccupiedShade = 0, kUnknownShade = 205;

struct Image {
  int width = 0, height = 0;
  unsigned maxval = 255;
  std::vector<unsigned> pixels;  // row-major, first row at the top
};

// A PGM (Netpbm P5 or P2) read by hand; errors are the reason text, without the file name.
class PgmReader {
 public:
  explicit PgmReader(std::string data) : data_(std::move(data)) {}

  Image read() {
    if (data_.size() < 2 || data_[0] != 'P' || (data_[1] != '5' && data_[1] != '2')) {
      throw std::runtime_error("bad magic '" + data_.substr(0, 2) + "' (expected P5 or P2)");
    }
    const bool binary = data_[1] == '5';
    pos_ = 2;
    if (pos_ >= data_.size() || (!is_space(data_[pos_]) && data_[pos_] != '#')) {
      throw std::runtime_error("bad header: no whitespace after the magic number");
    }
    Image im;
    im.width = static_cast<int>(header_number("width", 1, 1 << 16));
    im.height = static_cast<int>(header_number("height", 1, 1 << 16));
    if (static_cast<std::int64_t>(im.width) * im.height > (std::int64_t{1} << 26)) {
      throw std::runtime_error("too large (" + std::to_string(im.width) + " x " +
                               std::to_string(im.height) + " pixels, at most 2^26)");
    }
    im.maxval = static_cast<unsigned>(header_number("maxval", 1, 65535));
    const auto count = sz(im.width) * sz(im.height);
    im.pixels.resize(count);
    if (binary) {
      // Exactly one whitespace byte separates the header from the pixels.
      if (pos_ >= data_.size() || !is_space(data_[pos_])) {
        throw std::runtime_error("bad header: no whitespace after maxval");
      }
      ++pos_;
      const std::size_t bytes = im.maxval > 255 ? 2 : 1;
      const std::size_t need = count * bytes, have = data_.size() - pos_;
      if (have < need) {
        throw std::runtime_error("truncated pixel data (expected " + std::to_string(need) +
                                 " bytes, got " + std::to_string(have) + ")");
      }
      const auto* p = reinterpret_cast<const unsigned char*>(data_.data() + pos_);
      for (std::size_t k = 0; k < count; ++k) {
        const unsigned v = bytes == 2 ? (p[2 * k] << 8U) | p[2 * k + 1] : p[k];
        if (v > im.maxval) throw bad_pixel(k, v, im.maxval);
        im.pixels[k] = v;
      }
    } else {
      for (std::size_t k = 0; k < count; ++k) {
        skip_space();
        if (pos_ >= data_.size()) {
          throw std::runtime_error("truncated pixel data (expected " + std::to_string(count) +
                                   " values, got " + std::to_string(k) + ")");
        }
        const unsigned long v = number("pixel value", 0, 65535);
        if (v > im.maxval) throw bad_pixel(k, static_cast<unsigned>(v), im.maxval);
        im.pixels[k] = static_cast<unsigned>(v);
      }
    }
    return im;
  }

 private:
  static bool is_space(char c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
  }
  static std::runtime_error bad_pixel(std::size_t k, unsigned v, unsigned maxval) {
    return std::runtime_error("pixel " + std::to_string(k) + " is " + std::to_string(v) +
                              ", above maxval " + std::to_string(maxval));
  }
  void skip_space() {  // whitespace and # comments (to the end of the line)
    while (pos_ < data_.size()) {
      if (is_space(data_[pos_])) {
        ++pos_;
      } else if (data_[pos_] == '#') {
        while (pos_ < data_.size() && data_[pos_] != '\n') ++pos_;
      } else {
        break;
      }
    }
  }
  unsigned long number(const char* what, unsigned long lo, unsigned long hi) {
    const std::size_t begin = pos_;
    while (pos_ < data_.size() && data_[pos_] >= '0' && data_[pos_] <= '9') ++pos_;
    unsigned long v = 0;
    const auto [end, ec] = std::from_chars(data_.data() + begin, data_.data() + pos_, v);
    if (begin == pos_ || ec != std::errc() || end != data_.data() + pos_ || v < lo || v > hi ||
        (pos_ < data_.size() && !is_space(data_[pos_]) && data_[pos_] != '#')) {
      throw std::runtime_error(std::string("bad ") + what + " '" +
                               data_.substr(begin, std::min<std::size_t>(pos_ - begin + 1, 12)) +
                               "' (expected an integer in [" + std::to_string(lo) + ", " +
                               std::to_string(hi) + "])");
    }
    return v;
  }
  unsigned long header_number(const char* what, unsigned long lo, unsigned long hi) {
    skip_space();
    if (pos_ >= data_.size()) {
      throw std::runtime_error(std::string("truncated header (no ") + what + ")");
    }
    return number(what, lo, hi);
  }

  std::string data_;
  std::size_t pos_ = 0;
};

std::string number_text(double x) {
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, x);
  return ec == std::errc() ? std::string(buf, end) : std::to_string(x);
}

params::Check<double> finite() {
  return [](const double& x) -> std::optional<std::string> {
    if (std::isfinite(x)) return std::nullopt;
    return std::string("must be finite");
  };
}

}  // namespace

OccupancyGrid load_map(const std::string& yaml_path, const LogOddsParams& log_odds) {
  YAML::Node doc;
  try {
    doc = YAML::LoadFile(yaml_path);
  } catch (const YAML::BadFile&) {
    throw params::ConfigError(yaml_path, "<file>", "cannot be read");
  } catch (const YAML::ParserException& e) {
    throw params::ConfigError(yaml_path + ":" + std::to_string(e.mark.line + 1), "<file>", e.msg);
  }
  if (!doc.IsMap()) {
    throw params::ConfigError(yaml_path, "<top level>", "expected a mapping of map keys");
  }
  const params::Node n(doc, "", std::make_shared<const std::string>(yaml_path),
                       std::make_shared<const std::set<std::string>>());
  const auto image_name = n.require<std::string>("image");
  const params::Check<std::string> trinary =
      [](const std::string& m) -> std::optional<std::string> {
    if (m == "trinary") return std::nullopt;
    return "mode '" + m + "' unsupported (only trinary)";
  };
  (void)n.get<std::string>("mode", "trinary", trinary);
  const double resolution = n.require<double>("resolution", params::positive());
  const auto origin = n.require_array<double, 3>("origin", finite());
  if (origin[2] != 0) {
    n.fail("origin", "yaw " + number_text(origin[2]) +
                         " unsupported (the grid is axis-aligned: rotate the image instead)");
  }
  // map_server reads negate as an integer; true/false are accepted too.
  bool negate = false;
  {
    const YAML::Node v = doc["negate"];
    if (!v) n.fail("negate", "missing (required)");
    const std::string t = v.IsScalar() ? v.Scalar() : std::string("<not a scalar>");
    if (t == "0" || t == "false") {
      negate = false;
    } else if (t == "1" || t == "true") {
      negate = true;
    } else {
      n.fail("negate", "must be 0 or 1 (got '" + t + "')");
    }
    (void)n.get<std::string>("negate", "");  // marks the key as read
  }
  const double occupied = n.require<double>("occupied_thresh", params::in_range(0, 1));
  const double free = n.require<double>("free_thresh", params::in_range(0, 1));
  if (free >= occupied) {
    n.fail("free_thresh",
           "must be < occupied_thresh (" + number_text(occupied) + "), got " + number_text(free));
  }
  n.reject_unknown_keys();

  fs::path image_path(image_name);
  if (image_path.is_relative()) image_path = fs::path(yaml_path).parent_path() / image_path;
  Image im;
  try {
    std::ifstream in(image_path, std::ios::binary);
    if (!in) throw std::runtime_error("cannot be read");
    std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    im = PgmReader(std::move(data)).read();
  } catch (const std::runtime_error& e) {
    n.fail("image", image_path.string() + ": " + e.what());
  }

  OccupancyGrid grid(GridInfo{resolution, origin[0], origin[1], im.width, im.height}, log_odds);
  const double maxval = im.maxval;
  for (int row = 0; row < im.height; ++row) {
    const int j = im.height - 1 - row;  // the image's first row is the map's top
    for (int i = 0; i < im.width; ++i) {
      const double v = im.pixels[sz(row * im.width + i)];
      const double p = negate ? v / maxval : (maxval - v) / maxval;
      grid.set(Cell{i, j}, p > occupied ? Occupancy::kOccupied
                           : p < free   ? Occupancy::kFree
                                        : Occupancy::kUnknown);
    }
  }
  return grid;
}

void save_map(const OccupancyGrid& grid, const std::string& yaml_path) {
  const fs::path yaml(yaml_path);
  fs::path image = yaml;
  image.replace_extension(".pgm");
  if (image == yaml) throw std::runtime_error(yaml_path + ": the YAML file must not end in .pgm");
  const GridInfo& info = grid.info();
  {
    std::ofstream out(image, std::ios::binary | std::ios::trunc);
    out << "P5\n# ascento planner map\n" << info.width << ' ' << info.height << "\n255\n";
    std::string row(sz(info.width), '\0');
    for (int j = info.height - 1; j >= 0; --j) {
      for (int i = 0; i < info.width; ++i) {
        const Occupancy o = grid.state(Cell{i, j});
        row[sz(i)] = static_cast<char>(o == Occupancy::kFree       ? kFreeShade
                                       : o == Occupancy::kOccupied ? kOccupiedShade
                                                                   : kUnknownShade);
      }
      out.write(row.data(), static_cast<std::streamsize>(row.size()));
    }
    out.close();
    if (!out) throw std::runtime_error(image.string() + ": cannot be written");
  }
  std::ofstream out(yaml, std::ios::trunc);
  out << "image: " << image.filename().string() << "\n"
      << "mode: trinary\n"
      << "resolution: " << number_text(info.resolution_m) << "\n"
      << "origin: [" << number_text(info.origin_x_m) << ", " << number_text(info.origin_y_m)
      << ", 0]\n"
      << "negate: 0\n"
      << "occupied_thresh: 0.65\n"
      << "free_thresh: 0.196\n";
  out.close();
  if (!out) throw std::runtime_error(yaml_path + ": cannot be written");
}

}  // namespace ascento::planner
