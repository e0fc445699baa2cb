#include "foxglove_scene.hpp"

#include <cmath>

#include "foxglove_json.hpp"

namespace ascento::bridge {

using namespace fox;  // NOLINT(google-build-using-namespace): the JSON pieces

const std::string& frame_transforms_schema() {
  static const std::string s = [] {
    const json time = time_schema();
    json schema = titled(
        "foxglove.FrameTransforms", "An array of FrameTransform messages",
        object_of({{"transforms",
                    array_of(titled("foxglove.FrameTransform", nullptr,
                                    object_of({{"timestamp", time},
                                               {"parent_frame_id", scalar("string")},
                                               {"child_frame_id", scalar("string")},
                                               {"translation", numbers({"x", "y", "z"})},
                                               {"rotation", numbers({"x", "y", "z", "w"})}})))}}));
    schema["$comment"] = "Derived by ascento bridge from state_estimate and ground_truth";
    return schema.dump();
  }();
  return s;
}

const std::string& scene_update_schema() {
  static const std::string s = [] {
    const json time = time_schema();
    const json pose = object_of(
        {{"position", numbers({"x", "y", "z"})}, {"orientation", numbers({"x", "y", "z", "w"})}});
    const json color = numbers({"r", "g", "b", "a"});
    const json size = numbers({"x", "y", "z"});
    const json any_array = scalar("array");
    const json entity = titled(
        "foxglove.SceneEntity", nullptr,
        object_of(
            {{"timestamp", time},
             {"frame_id", scalar("string")},
             {"id", scalar("string")},
             {"lifetime", time},
             {"frame_locked", scalar("boolean")},
             {"metadata", any_array},
             {"arrows", any_array},
             {"cubes", array_of(object_of({{"pose", pose}, {"size", size}, {"color", color}}))},
             {"spheres", any_array},
             {"cylinders", array_of(object_of({{"pose", pose},
                                               {"size", size},
                                               {"bottom_scale", scalar("number")},
                                               {"top_scale", scalar("number")},
                                               {"color", color}}))},
             {"lines", array_of(object_of({{"type", scalar("integer")},
                                           {"pose", pose},
                                           {"thickness", scalar("number")},
                                           {"scale_invariant", scalar("boolean")},
                                           {"points", array_of(size)},
                                           {"color", color},
                                           {"colors", any_array},
                                           {"indices", any_array}}))},
             {"triangles", any_array},
             {"texts", any_array},
             {"models", any_array}}));
    json schema = titled("foxglove.SceneUpdate", "An update to the entities of a 3D scene",
                         object_of({{"deletions", any_array}, {"entities", array_of(entity)}}));
    schema["$comment"] = "Derived by ascento bridge from state_estimate and ground_truth";
    return schema.dump();
  }();
  return s;
}

json frame_transforms(const YAML::Node& d, bool truth, std::int64_t ns, const RobotShape& shape) {
  const double theta = d["theta_rad"].as<double>();
  const double roll = d["roll_rad"].as<double>();
  const double gamma = d["gamma_rad"].as<double>();
  json list = json::array();
  const std::string prefix = truth ? "truth/" : "";
  if (truth) {
    const YAML::Node axle = d["axle_midpoint_m"];
    list.push_back(transform(ns, "world", "truth/base_link",
                             vec(axle[0].as<double>(), axle[1].as<double>(), axle[2].as<double>()),
                             yaw(gamma)));
  } else {
    list.push_back(transform(
        ns, "odom", "base_link",
        vec(d["x_m"].as<double>(), d["y_m"].as<double>(), shape.wheel_radius_m), yaw(gamma)));
  }
  list.push_back(
      transform(ns, prefix + "base_link", prefix + "body", vec(0, 0, 0), pitch_roll(theta, roll)));
  list.push_back(transform(ns, prefix + "base_link", prefix + "wheel_left",
                           vec(0, shape.track_width_m / 2, 0), quat(0, 0, 0, 1)));
  list.push_back(transform(ns, prefix + "base_link", prefix + "wheel_right",
                           vec(0, -shape.track_width_m / 2, 0), quat(0, 0, 0, 1)));
  return {{"transforms", list}};
}

json scene_update(const YAML::Node& d, bool truth, std::int64_t ns, const RobotShape& shape) {
  const double h = d["h_m"].as<double>();
  const std::string prefix = truth ? "truth/" : "";
  const json body_color = truth ? color(1, 1, 1, 0.3) : color(0.30, 0.56, 0.88, 1);
  json body = entity(ns, prefix + "body", prefix + "robot/body");
  body["cubes"].push_back(
      {{"pose", pose(vec(0, 0, h + shape.body_height_m / 2), quat(0, 0, 0, 1))},
       {"size", vec(shape.body_depth_m, shape.body_width_m, shape.body_height_m)},
       {"color", body_color}});
  // The legs: from each wheel's axle to the hip at the body's side, h above the axle.
  json points = json::array();
  for (const double side : {1.0, -1.0}) {
    points.push_back(vec(0, side * (shape.track_width_m / 2 - shape.wheel_width_m), 0));
    points.push_back(vec(0, side * shape.body_width_m / 2, h));
  }
  body["lines"].push_back({{"type", 2},  // LINE_LIST: pairs of points
                           {"pose", pose(vec(0, 0, 0), quat(0, 0, 0, 1))},
                           {"thickness", 0.02},
                           {"scale_invariant", false},
                           {"points", points},
                           {"color", truth ? color(1, 1, 1, 0.3) : color(0.8, 0.84, 0.88, 1)},
                           {"colors", json::array()},
                           {"indices", json::array()}});
  json wheels = entity(ns, prefix + "base_link", prefix + "robot/wheels");
  const double c45 = std::sqrt(0.5);
  for (const double side : {1.0, -1.0}) {
    // A cylinder's axis is its z: turned onto y, the axle.
    wheels["cylinders"].push_back(
        {{"pose", pose(vec(0, side * shape.track_width_m / 2, 0), quat(c45, 0, 0, c45))},
         {"size", vec(2 * shape.wheel_radius_m, 2 * shape.wheel_radius_m, shape.wheel_width_m)},
         {"bottom_scale", 1.0},
         {"top_scale", 1.0},
         {"color", truth ? color(1, 1, 1, 0.3) : color(0.15, 0.15, 0.17, 1)}});
  }
  return {{"deletions", json::array()}, {"entities", json::array({body, wheels})}};
}

}  // namespace ascento::bridge
