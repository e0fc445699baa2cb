// Map files in the nav2 map_server format: a saved map loads back cell for cell (with the
// image's first row at the top), P2 and negate load, and each malformed file gives an error
// naming the file, the key and the reason.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "ascento/framework/params.hpp"
#include "ascento/planner/map_io.hpp"
#include "ascento/testing/process.hpp"

namespace ascento::planner {
namespace {

void write(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
}

std::string read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

class MapIo : public ::testing::Test {
 protected:
  std::string dir_ = ascento::testing::make_temp_dir("planner-map");
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }
};

TEST_F(MapIo, RoundTrip) {
  OccupancyGrid g(GridInfo{0.05, -1.5, 2.25, 37, 23});
  for (int j = 0; j < 23; ++j) {
    for (int i = 0; i < 37; ++i) {
      const int k = (i * 7 + j * 3) % 5;
      if (k < 2) g.set(Cell{i, j}, Occupancy::kFree);
      if (k == 2) g.set(Cell{i, j}, Occupancy::kOccupied);
    }
  }
  save_map(g, path("room.yaml"));
  ASSERT_TRUE(std::filesystem::exists(path("room.pgm")));
  EXPECT_NE(read(path("room.yaml")).find("image: room.pgm"), std::string::npos);
  // The image's first row is the map's top: pixel (0, 0) is cell (0, height - 1).
  const std::string pgm = read(path("room.pgm"));
  const std::size_t header = pgm.find("255\n") + 4;
  ASSERT_EQ(pgm.size(), header + 37 * 23);
  const auto shade = [](Occupancy o) {
    return o == Occupancy::kFree ? 254 : o == Occupancy::kOccupied ? 0 : 205;
  };
  EXPECT_EQ(static_cast<unsigned char>(pgm[header]), shade(g.state(Cell{0, 22})));
  EXPECT_EQ(static_cast<unsigned char>(pgm[header + 37 * 22 + 5]), shade(g.state(Cell{5, 0})));

  const OccupancyGrid back = load_map(path("room.yaml"));
  EXPECT_EQ(back.info().width, 37);
  EXPECT_EQ(back.info().height, 23);
  EXPECT_DOUBLE_EQ(back.info().resolution_m, 0.05);
  EXPECT_DOUBLE_EQ(back.info().origin_x_m, -1.5);
  EXPECT_DOUBLE_EQ(back.info().origin_y_m, 2.25);
  int differ = 0;
  for (int j = 0; j < 23; ++j) {
    for (int i = 0; i < 37; ++i) differ += back.state(Cell{i, j}) != g.state(Cell{i, j});
  }
  EXPECT_EQ(differ, 0);
}

TEST_F(MapIo, LoadsAsciiPgmAndNegate) {
  // 3 x 2, maxval 15, negate: p = v / 15. Top row: occupied (15), unknown (7), free (0).
  write(path("a.pgm"), "P2\n# made by hand\n3 2\n15\n15 7 0\n0 0 15\n");
  write(path("a.yaml"),
        "image: a.pgm\nresolution: 0.1\norigin: [1.0, 2.0, 0.0]\nnegate: 1\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.25\n");
  const OccupancyGrid g = load_map(path("a.yaml"));
  EXPECT_EQ(g.state(Cell{0, 1}), Occupancy::kOccupied);
  EXPECT_EQ(g.state(Cell{1, 1}), Occupancy::kUnknown);
  EXPECT_EQ(g.state(Cell{2, 1}), Occupancy::kFree);
  EXPECT_EQ(g.state(Cell{0, 0}), Occupancy::kFree);
  EXPECT_EQ(g.state(Cell{2, 0}), Occupancy::kOccupied);
  EXPECT_TRUE(g.centre(Cell{0, 0}).isApprox(Eigen::Vector2d(1.05, 2.05)));
}

struct BadCase {
  const char* name;
  std::string yaml;   // with IMAGE for the image file's name
  std::string image;  // the image file's content; empty: no file
  std::string key, reason;
};

TEST_F(MapIo, MalformedFilesNameFileKeyAndReason) {
  const std::string good_pgm = std::string("P5\n2 2\n255\n") + std::string("\xfe\xfe\x00\xcd", 4);
  const std::string rest = "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  const std::string head = "image: IMAGE\nresolution: 0.05\norigin: [0, 0, 0]\n";
  const std::vector<BadCase> cases = {
      {"missing resolution", "image: IMAGE\norigin: [0, 0, 0]\n" + rest, good_pgm, "resolution",
       "missing"},
      {"zero resolution", "image: IMAGE\nresolution: 0\norigin: [0, 0, 0]\n" + rest, good_pgm,
       "resolution", "> 0"},
      {"negative resolution", "image: IMAGE\nresolution: -0.05\norigin: [0, 0, 0]\n" + rest,
       good_pgm, "resolution", "> 0"},
      {"nan origin", "image: IMAGE\nresolution: 0.05\norigin: [.nan, 0, 0]\n" + rest, good_pgm,
       "origin[0]", "finite"},
      {"short origin", "image: IMAGE\nresolution: 0.05\norigin: [0, 0]\n" + rest, good_pgm,
       "origin", "sequence of 3"},
      {"yaw", "image: IMAGE\nresolution: 0.05\norigin: [0, 0, 0.5]\n" + rest, good_pgm, "origin",
       "unsupported"},
      {"missing image key", "resolution: 0.05\norigin: [0, 0, 0]\n" + rest, good_pgm, "image",
       "missing"},
      {"missing image file", head + rest, "", "image", "cannot be read"},
      {"bad magic", head + rest, "P6\n2 2\n255\n1234", "image", "bad magic"},
      {"truncated data", head + rest, "P5\n2 2\n255\n\xfe\xfe\xcd", "image", "truncated"},
      {"truncated ascii", head + rest, "P2\n2 2\n255\n1 2 3", "image", "truncated"},
      {"maxval 0", head + rest, "P5\n2 2\n0\n1234", "image", "maxval"},
      {"maxval too large", head + rest, "P5\n2 2\n70000\n12345678", "image", "maxval"},
      {"pixel above maxval", head + rest, "P2\n2 2\n15\n1 2 3 16\n", "image", "above maxval"},
      {"bad width", head + rest, "P5\nx 2\n255\n1234", "image", "width"},
      {"occupied_thresh out of range", head + "negate: 0\noccupied_thresh: 1.5\nfree_thresh: 0.2\n",
       good_pgm, "occupied_thresh", "[0, 1]"},
      {"free_thresh out of range", head + "negate: 0\noccupied_thresh: 0.6\nfree_thresh: -0.1\n",
       good_pgm, "free_thresh", "[0, 1]"},
      {"free >= occupied", head + "negate: 0\noccupied_thresh: 0.6\nfree_thresh: 0.6\n", good_pgm,
       "free_thresh", "< occupied_thresh"},
      {"missing free_thresh", head + "negate: 0\noccupied_thresh: 0.6\n", good_pgm, "free_thresh",
       "missing"},
      {"negate 2", head + "negate: 2\noccupied_thresh: 0.6\nfree_thresh: 0.2\n", good_pgm, "negate",
       "0 or 1"},
      {"mode scale", head + "mode: scale\n" + rest, good_pgm, "mode", "unsupported"},
      {"unknown key", head + rest + "colour: red\n", good_pgm, "colour", "unknown key"},
      {"not yaml", "image: [unclosed\n", good_pgm, "<file>", ""},
  };
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string yaml_path = path("bad.yaml"), image_path = path("bad.pgm");
    std::filesystem::remove(image_path);
    std::string yaml = c.yaml;
    const auto at = yaml.find("IMAGE");
    if (at != std::string::npos) yaml.replace(at, 5, "bad.pgm");
    write(yaml_path, yaml);
    if (!c.image.empty()) write(image_path, c.image);
    try {
      (void)load_map(yaml_path);
      ADD_FAILURE() << "no error";
    } catch (const params::ConfigError& e) {
      const std::string what = e.what();
      EXPECT_EQ(e.key(), c.key) << what;
      EXPECT_EQ(what.rfind(yaml_path, 0), 0U) << what;  // "file:line: key: reason"
      EXPECT_NE(e.reason().find(c.reason), std::string::npos) << what;
      if (c.key == "image" && c.reason != "missing") {
        EXPECT_NE(e.reason().find("bad.pgm"), std::string::npos) << what;
      }
    }
  }
}

TEST_F(MapIo, MissingYamlFile) {
  try {
    (void)load_map(path("nowhere.yaml"));
    ADD_FAILURE() << "no error";
  } catch (const params::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("nowhere.yaml"), std::string::npos);
  }
}

}  // namespace
}  // namespace ascento::planner
