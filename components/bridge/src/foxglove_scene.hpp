// The robot in Foxglove's own schemas, derived from the stack's topics, so that Foxglove's 3D
// panel draws it without a custom panel: `foxglove.FrameTransforms` (the frame tree) and
// `foxglove.SceneUpdate` (the body, legs and wheels), JSON messages with a JSON Schema.
//
// Frames, from the state estimate (what the robot believes):
//   odom -> base_link   the axle midpoint on the floor plane at (x, y, wheel radius), yawed by
//   gamma base_link -> body   pitched by theta and rolled about the axle (the body box h above it)
//   base_link -> wheel_left / wheel_right   the wheel centres, +-track/2 along y
// and, in a simulation, from the ground truth: world -> truth/base_link -> truth/body (the same
// tree for the real pose; `world` and `odom` coincide at the start of a run).
#pragma once

#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>

namespace ascento::bridge {

// Nominal dimensions for the picture (config/robot.yaml's wheel radius and track width; the
// body's box).
struct RobotShape {
  double wheel_radius_m = 0.10;
  double track_width_m = 0.40;
  double wheel_width_m = 0.03;
  double body_depth_m = 0.20, body_width_m = 0.32, body_height_m = 0.12;
};

// JSON Schemas of the two Foxglove message types, as a channel's `schema`.
const std::string& frame_transforms_schema();
const std::string& scene_update_schema();

// `decoded`: a StateEstimate (or a GroundTruth with `truth`) as ascento::cdr::decode gives it.
// Throws YAML::Exception on a sample missing a field.
nlohmann::json frame_transforms(const YAML::Node& decoded, bool truth, std::int64_t stamp_ns,
                                const RobotShape& shape = {});
// The robot's entities at leg height h (the estimate's, or the ground truth's with `truth`).
nlohmann::json scene_update(const YAML::Node& decoded, bool truth, std::int64_t stamp_ns,
                            const RobotShape& shape = {});

}  // namespace ascento::bridge
