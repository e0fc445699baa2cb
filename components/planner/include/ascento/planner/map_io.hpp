// Maps saved and loaded in the nav2 map_server format: a YAML file
//   image: room.pgm          # relative to the YAML file's folder, or absolute
//   mode: trinary            # optional; only trinary is supported
//   resolution: 0.05         # m per pixel
//   origin: [x, y, yaw]      # m, m, rad: the lower-left pixel's lower-left corner; yaw must be 0
//   negate: 0                # 0: white is free; 1: white is occupied
//   occupied_thresh: 0.65    # p = (negate ? v : maxval - v) / maxval; p > occupied_thresh:
//   occupied free_thresh: 0.196       # p < free_thresh: free; between: unknown
// and a PGM image (P5 binary or P2 ascii on load, P5 on save) whose first row is the map's top
// (largest y). Written and read here, without an image library.
#pragma once

#include <string>

#include "ascento/planner/grid.hpp"

namespace ascento::planner {

// Reads a map. Throws params::ConfigError ("<yaml file>:<line>: <key>: <reason>") for an
// unreadable or malformed YAML file, a missing or unknown key, a non-positive or non-finite
// resolution, a non-finite origin, a yaw other than 0 (unsupported: the grid is axis-aligned), a
// mode other than trinary, negate other than 0/1, thresholds outside [0, 1] or free_thresh >=
// occupied_thresh, and (key `image`, the reason naming the image file) a missing or malformed
// image: bad magic, bad header, maxval outside 1..65535, truncated or bad pixel data.
// The cells are set to occupied, free or unknown (log odds max, min, 0 under `params`).
OccupancyGrid load_map(const std::string& yaml_path, const LogOddsParams& params = {});

// Writes `yaml_path` and, beside it with the same stem, the P5 image (`room.yaml` ->
// `room.pgm`): free 254, occupied 0, unknown 205, negate 0, occupied_thresh 0.65, free_thresh
// 0.196 (map_saver's trinary values; load_map gives the same Occupancy back). Throws
// std::runtime_error naming the file if it cannot be written.
void save_map(const OccupancyGrid& grid, const std::string& yaml_path);

}  // namespace ascento::planner
