// The planner's map in Foxglove's schemas, so that Foxglove's 3D panel draws it beside the robot:
//   foxglove/map     `foxglove.Grid` assembled from the `map` tiles (32 x 32 cells each), one
//                    INT8 field `occupancy` (-1 unknown, 0 free, 100 occupied, as the tiles),
//                    cropped to the tiles seen, in frame `map`;
//   foxglove/tf_map  `foxglove.FrameTransforms` map -> planner/base_link: the robot where the
//                    planner places it on its map (navigation_status's pose);
//   foxglove/path    `foxglove.SceneUpdate`: the planner's path as a line in frame `map`.
// Without a loaded map the planner's map frame is the estimator's odometry frame, so `map` and
// `odom` coincide; with one, `map` is the file's frame and planner/base_link shows the placement.
#pragma once

#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace ascento::bridge {

const std::string& grid_schema();

// The whole map from its tiles. Not thread-safe: one DDS thread feeds it.
class MapAssembler {
 public:
  // A decoded MapTile (ascento::cdr::decode). Returns false, keeping the map, for a tile that
  // does not fit (no cells, a tile outside the map, 1024 cells not given); a tile of another map
  // size or resolution starts the map anew. Throws YAML::Exception for a missing field.
  bool add(const YAML::Node& tile);
  bool empty() const { return seen_.empty(); }
  // Changed since the last grid().
  bool changed() const { return changed_; }
  // The map as a foxglove.Grid, cropped to the tiles seen (clears changed()).
  nlohmann::json grid(std::int64_t stamp_ns);

 private:
  std::size_t tile_index(int tx, int ty) const {
    return static_cast<std::size_t>(ty) * static_cast<std::size_t>(tiles_x_) +
           static_cast<std::size_t>(tx);
  }
  int width_ = 0, height_ = 0;  // cells
  double resolution_ = 0, origin_x_ = 0, origin_y_ = 0;
  std::vector<std::int8_t> cells_;
  std::vector<bool> seen_;  // per tile
  int tiles_x_ = 0, tiles_y_ = 0;
  bool changed_ = false;
};

// navigation_status -> foxglove.FrameTransforms map -> planner/base_link. Throws YAML::Exception
// for a missing field.
nlohmann::json planner_pose_transform(const YAML::Node& status, std::int64_t stamp_ns);
// path -> foxglove.SceneUpdate, the path's points as a line strip in frame `map`.
nlohmann::json path_scene(const YAML::Node& path, std::int64_t stamp_ns);

}  // namespace ascento::bridge
