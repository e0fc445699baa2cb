#include "foxglove_map.hpp"

#include <algorithm>

#include "foxglove_json.hpp"

namespace ascento::bridge {

using namespace fox;  // NOLINT(google-build-using-namespace): the JSON pieces

namespace {

constexpr int kTile = 32;  // navigation.idl MAP_TILE_CELLS
constexpr std::size_t kTileCells = std::size_t{kTile} * kTile;
constexpr int kNumericTypeInt8 = 2;  // foxglove.NumericType INT8

std::string base64(const std::vector<std::int8_t>& bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  auto at = [&](std::size_t k) {
    return static_cast<std::uint32_t>(static_cast<std::uint8_t>(bytes[k]));
  };
  for (; i + 2 < bytes.size(); i += 3) {
    const std::uint32_t v = at(i) << 16 | at(i + 1) << 8 | at(i + 2);
    for (int s = 18; s >= 0; s -= 6) out += kAlphabet[v >> s & 63];
  }
  if (const std::size_t rest = bytes.size() - i; rest > 0) {
    const std::uint32_t v = at(i) << 16 | (rest == 2 ? at(i + 1) << 8 : 0);
    out += kAlphabet[v >> 18 & 63];
    out += kAlphabet[v >> 12 & 63];
    out += rest == 2 ? kAlphabet[v >> 6 & 63] : '=';
    out += '=';
  }
  return out;
}

}  // namespace

const std::string& grid_schema() {
  static const std::string s = [] {
    const json pose = object_of(
        {{"position", numbers({"x", "y", "z"})}, {"orientation", numbers({"x", "y", "z", "w"})}});
    const json field = object_of(
        {{"name", scalar("string")}, {"offset", scalar("integer")}, {"type", scalar("integer")}});
    json schema =
        titled("foxglove.Grid", "A 2D grid of data",
               object_of({{"timestamp", time_schema()},
                          {"frame_id", scalar("string")},
                          {"pose", pose},
                          {"column_count", scalar("integer")},
                          {"cell_size", numbers({"x", "y"})},
                          {"row_stride", scalar("integer")},
                          {"cell_stride", scalar("integer")},
                          {"fields", array_of(field)},
                          {"data", {{"type", "string"}, {"contentEncoding", "base64"}}}}));
    schema["$comment"] = "Derived by ascento bridge from the planner's map tiles";
    return schema.dump();
  }();
  return s;
}

bool MapAssembler::add(const YAML::Node& t) {
  const int w = t["width_cells"].as<int>(), h = t["height_cells"].as<int>();
  const double res = t["resolution_m"].as<double>();
  const double ox = t["origin_x_m"].as<double>(), oy = t["origin_y_m"].as<double>();
  const int tx = t["tile_x"].as<int>(), ty = t["tile_y"].as<int>();
  const YAML::Node cells = t["cells"];
  if (w <= 0 || h <= 0 || !(res > 0) || !cells.IsSequence() || cells.size() != kTileCells)
    return false;
  if (w != width_ || h != height_ || res != resolution_ || ox != origin_x_ || oy != origin_y_) {
    width_ = w;
    height_ = h;
    resolution_ = res;
    origin_x_ = ox;
    origin_y_ = oy;
    tiles_x_ = (w + kTile - 1) / kTile;
    tiles_y_ = (h + kTile - 1) / kTile;
    cells_.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), -1);
    seen_.assign(static_cast<std::size_t>(tiles_x_) * static_cast<std::size_t>(tiles_y_), false);
  }
  if (tx < 0 || ty < 0 || tx >= tiles_x_ || ty >= tiles_y_) return false;
  for (int j = 0; j < kTile; ++j) {
    const int y = ty * kTile + j;
    if (y >= h) break;
    for (int i = 0; i < kTile; ++i) {
      const int x = tx * kTile + i;
      if (x >= w) break;
      const auto v = static_cast<std::int8_t>(
          cells[static_cast<std::size_t>(j) * kTile + static_cast<std::size_t>(i)].as<int>());
      auto& c = cells_[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) +
                       static_cast<std::size_t>(x)];
      changed_ = changed_ || c != v;
      c = v;
    }
  }
  const std::size_t tile = tile_index(tx, ty);
  changed_ = changed_ || !seen_[tile];
  seen_[tile] = true;
  return true;
}

json MapAssembler::grid(std::int64_t stamp_ns) {
  changed_ = false;
  // The tiles seen, as a rectangle of tiles.
  int x0 = tiles_x_, y0 = tiles_y_, x1 = -1, y1 = -1;
  for (int ty = 0; ty < tiles_y_; ++ty) {
    for (int tx = 0; tx < tiles_x_; ++tx) {
      if (!seen_[tile_index(tx, ty)]) continue;
      x0 = std::min(x0, tx);
      y0 = std::min(y0, ty);
      x1 = std::max(x1, tx);
      y1 = std::max(y1, ty);
    }
  }
  std::vector<std::int8_t> data;
  int cols = 0;
  if (x1 >= 0) {
    const int cx0 = x0 * kTile, cy0 = y0 * kTile;
    const int cx1 = std::min(width_, (x1 + 1) * kTile), cy1 = std::min(height_, (y1 + 1) * kTile);
    cols = cx1 - cx0;
    data.reserve(static_cast<std::size_t>(cols) * static_cast<std::size_t>(cy1 - cy0));
    for (int y = cy0; y < cy1; ++y) {
      const auto row = cells_.begin() + static_cast<std::ptrdiff_t>(y) * width_;
      data.insert(data.end(), row + cx0, row + cx1);
    }
    x0 = cx0;
    y0 = cy0;
  } else {
    x0 = y0 = 0;
  }
  return {
      {"timestamp", time_of(stamp_ns)},
      {"frame_id", "map"},
      {"pose",
       pose(vec(origin_x_ + x0 * resolution_, origin_y_ + y0 * resolution_, 0), quat(0, 0, 0, 1))},
      {"column_count", cols},
      {"cell_size", {{"x", resolution_}, {"y", resolution_}}},
      {"row_stride", cols},
      {"cell_stride", 1},
      {"fields", json::array({{{"name", "occupancy"}, {"offset", 0}, {"type", kNumericTypeInt8}}})},
      {"data", base64(data)}};
}

json planner_pose_transform(const YAML::Node& s, std::int64_t stamp_ns) {
  return {
      {"transforms", json::array({transform(stamp_ns, "map", "planner/base_link",
                                            vec(s["x_m"].as<double>(), s["y_m"].as<double>(), 0),
                                            yaw(s["gamma_rad"].as<double>()))})}};
}

json path_scene(const YAML::Node& p, std::int64_t stamp_ns) {
  const YAML::Node xs = p["x_m"], ys = p["y_m"];
  const std::size_t n = std::min<std::size_t>(p["num_points"].as<std::size_t>(), xs.size());
  json points = json::array();
  for (std::size_t i = 0; i < n && i < ys.size(); ++i)
    points.push_back(vec(xs[i].as<double>(), ys[i].as<double>(), 0.02));
  json e = entity(stamp_ns, "map", "planner/path");
  e["lines"].push_back({{"type", 0},  // LINE_STRIP
                        {"pose", pose(vec(0, 0, 0), quat(0, 0, 0, 1))},
                        {"thickness", 0.04},
                        {"scale_invariant", false},
                        {"points", points},
                        {"color", color(0.95, 0.6, 0.1, 1)},
                        {"colors", json::array()},
                        {"indices", json::array()}});
  return {{"deletions", json::array()}, {"entities", json::array({e})}};
}

}  // namespace ascento::bridge
