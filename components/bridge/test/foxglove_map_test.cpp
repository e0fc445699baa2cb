// The planner's map as a foxglove.Grid (foxglove_map.hpp): tiles placed where navigation.idl says
// (cell (i, j) of a tile is cells[j * 32 + i], the map's cell (tile_x * 32 + i, tile_y * 32 + j)),
// the grid cropped to the tiles seen, its data the cells row by row in base64; the planner's pose
// and path in frame `map`.
#include "foxglove_map.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace {

using ascento::bridge::MapAssembler;
using json = nlohmann::json;

// A decoded MapTile as ascento::cdr::decode gives it, every cell `fill` but (i, j) = `mark`.
YAML::Node tile(int tx, int ty, int fill, int i = -1, int j = -1, int mark = 0, int w = 100,
                int h = 70) {
  YAML::Node t;
  t["header"]["stamp_ns"] = 0;
  t["revision"] = 3;
  t["resolution_m"] = 0.05;
  t["origin_x_m"] = -2.0;
  t["origin_y_m"] = -1.5;
  t["width_cells"] = w;
  t["height_cells"] = h;
  t["tile_x"] = tx;
  t["tile_y"] = ty;
  for (int k = 0; k < 1024; ++k) t["cells"].push_back(k == j * 32 + i ? mark : fill);
  return t;
}

std::vector<int> decode_base64(const std::string& s) {
  std::vector<int> out;
  std::uint32_t v = 0;
  int bits = 0;
  for (const char c : s) {
    if (c == '=') break;
    const std::string a = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    v = v << 6 | static_cast<std::uint32_t>(a.find(c));
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<std::int8_t>(v >> bits & 0xFF));
    }
  }
  return out;
}

TEST(FoxgloveMap, GridCroppedToTheTilesSeenWithEachCellInPlace) {
  MapAssembler m;
  EXPECT_TRUE(m.empty());
  // Tiles (1, 0) and (2, 1) of a 100 x 70 map: the crop is tiles 1..2 x 0..1, i.e. cells
  // x 32..95 (the map ends at 100, the tile at 96) and y 0..63.
  ASSERT_TRUE(m.add(tile(1, 0, 0, 5, 7, 100)));  // map cell (37, 7) occupied, the rest free
  ASSERT_TRUE(m.add(tile(2, 1, 100)));
  EXPECT_TRUE(m.changed());
  const json g = m.grid(1'500'000'000);
  EXPECT_FALSE(m.changed());
  EXPECT_EQ(g["frame_id"], "map");
  EXPECT_EQ(g["timestamp"]["sec"], 1);
  EXPECT_EQ(g["timestamp"]["nsec"], 500'000'000);
  const int cols = g["column_count"];
  EXPECT_EQ(cols, 64);
  EXPECT_EQ(g["row_stride"], 64);
  EXPECT_EQ(g["cell_stride"], 1);
  EXPECT_DOUBLE_EQ(g["cell_size"]["x"].get<double>(), 0.05);
  EXPECT_DOUBLE_EQ(g["pose"]["position"]["x"].get<double>(), -2.0 + 32 * 0.05);
  EXPECT_DOUBLE_EQ(g["pose"]["position"]["y"].get<double>(), -1.5);
  EXPECT_EQ(g["fields"][0]["name"], "occupancy");
  EXPECT_EQ(g["fields"][0]["type"], 2);  // INT8
  const std::vector<int> d = decode_base64(g["data"]);
  ASSERT_EQ(d.size(), 64u * 64u);
  auto at = [&](int x, int y) {
    return d[static_cast<std::size_t>(y) * static_cast<std::size_t>(cols) +
             static_cast<std::size_t>(x - 32)];
  };
  EXPECT_EQ(at(37, 7), 100);
  EXPECT_EQ(at(36, 7), 0);
  EXPECT_EQ(at(37, 8), 0);
  EXPECT_EQ(at(70, 40), 100);  // in tile (2, 1)
  EXPECT_EQ(at(70, 10), -1);   // tile (2, 0): never seen
  EXPECT_EQ(at(40, 40), -1);   // tile (1, 1): never seen
  // The same tile again changes nothing; a new cell value does.
  ASSERT_TRUE(m.add(tile(1, 0, 0, 5, 7, 100)));
  EXPECT_FALSE(m.changed());
  ASSERT_TRUE(m.add(tile(1, 0, 0, 5, 7, 0)));
  EXPECT_TRUE(m.changed());
}

TEST(FoxgloveMap, TilesThatDoNotFitAreLeftOut) {
  MapAssembler m;
  ASSERT_TRUE(m.add(tile(0, 0, 0)));
  EXPECT_FALSE(m.add(tile(4, 0, 100)));  // 100 cells wide: tiles 0..3
  EXPECT_FALSE(m.add(tile(0, 3, 100)));  // 70 cells high: tiles 0..2
  YAML::Node short_tile = tile(1, 1, 100);
  short_tile["cells"] = YAML::Node(YAML::NodeType::Sequence);
  EXPECT_FALSE(m.add(short_tile));
  const json g = m.grid(0);
  EXPECT_EQ(g["column_count"], 32);
  for (const int v : decode_base64(g["data"])) EXPECT_EQ(v, 0);
  // A missing field is an error the caller reports.
  YAML::Node broken = tile(0, 0, 0);
  broken.remove("tile_x");
  EXPECT_THROW(m.add(broken), YAML::Exception);
}

TEST(FoxgloveMap, PlannerPoseAndPathInTheMapFrame) {
  YAML::Node s;
  s["x_m"] = 6.2;
  s["y_m"] = -0.3;
  s["gamma_rad"] = 3.14159265358979;
  const json t = ascento::bridge::planner_pose_transform(s, 0)["transforms"][0];
  EXPECT_EQ(t["parent_frame_id"], "map");
  EXPECT_EQ(t["child_frame_id"], "planner/base_link");
  EXPECT_DOUBLE_EQ(t["translation"]["x"].get<double>(), 6.2);
  EXPECT_NEAR(t["rotation"]["z"].get<double>(), 1.0, 1e-9);  // yaw pi about z
  YAML::Node p;
  p["num_points"] = 2;
  for (int k = 0; k < 128; ++k) {
    p["x_m"].push_back(k < 2 ? 1.0 + k : 0.0);
    p["y_m"].push_back(k < 2 ? -1.0 : 0.0);
  }
  const json e = ascento::bridge::path_scene(p, 0)["entities"][0];
  EXPECT_EQ(e["frame_id"], "map");
  ASSERT_EQ(e["lines"][0]["points"].size(), 2u);  // num_points, not the array's 128
  EXPECT_DOUBLE_EQ(e["lines"][0]["points"][1]["x"].get<double>(), 2.0);
}

}  // namespace
