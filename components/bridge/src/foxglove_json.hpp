// Pieces of Foxglove's JSON messages and their JSON Schemas, shared by the derived channels
// (foxglove_scene.cpp, foxglove_map.cpp).
#pragma once

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace ascento::bridge::fox {

using json = nlohmann::json;

inline json time_of(std::int64_t ns) {
  // Foxglove's time: whole seconds and the nanoseconds within (both non-negative).
  std::int64_t sec = ns / 1'000'000'000;
  std::int64_t nsec = ns % 1'000'000'000;
  if (nsec < 0) {
    nsec += 1'000'000'000;
    --sec;
  }
  return {{"sec", sec}, {"nsec", nsec}};
}
inline json vec(double x, double y, double z) { return {{"x", x}, {"y", y}, {"z", z}}; }
inline json quat(double x, double y, double z, double w) {
  return {{"x", x}, {"y", y}, {"z", z}, {"w", w}};
}
inline json yaw(double gamma) { return quat(0, 0, std::sin(gamma / 2), std::cos(gamma / 2)); }
// Pitch theta about y after roll about x (body tilted forward by theta, sideways by roll).
inline json pitch_roll(double theta, double roll) {
  const double cy = std::cos(theta / 2), sy = std::sin(theta / 2);
  const double cx = std::cos(roll / 2), sx = std::sin(roll / 2);
  return quat(cy * sx, sy * cx, -sy * sx, cy * cx);
}
inline json pose(const json& position, const json& orientation) {
  return {{"position", position}, {"orientation", orientation}};
}
inline json color(double r, double g, double b, double a) {
  return {{"r", r}, {"g", g}, {"b", b}, {"a", a}};
}
inline json transform(std::int64_t ns, const std::string& parent, const std::string& child,
                      const json& translation, const json& rotation) {
  return {{"timestamp", time_of(ns)},
          {"parent_frame_id", parent},
          {"child_frame_id", child},
          {"translation", translation},
          {"rotation", rotation}};
}
inline json entity(std::int64_t ns, const std::string& frame, const std::string& id) {
  return {{"timestamp", time_of(ns)},   {"frame_id", frame},      {"id", id},
          {"lifetime", time_of(0)},     {"frame_locked", true},   {"metadata", json::array()},
          {"arrows", json::array()},    {"cubes", json::array()}, {"spheres", json::array()},
          {"cylinders", json::array()}, {"lines", json::array()}, {"triangles", json::array()},
          {"texts", json::array()},     {"models", json::array()}};
}

// JSON Schema pieces: an object of `properties`, an array of `items`, a scalar of `type`.
inline json object_of(json properties) {
  return {{"type", "object"}, {"properties", std::move(properties)}};
}
inline json array_of(json items) { return {{"type", "array"}, {"items", std::move(items)}}; }
inline json scalar(const char* type) { return {{"type", type}}; }
inline json numbers(const std::vector<std::string>& keys) {
  json props = json::object();
  for (const auto& k : keys) props[k] = scalar("number");
  return object_of(props);
}
inline json time_schema() {
  const json whole = {{"type", "integer"}, {"minimum", 0}};
  return object_of({{"sec", whole}, {"nsec", whole}});
}
inline json titled(const char* title, const char* description, json schema) {
  schema["title"] = title;
  if (description) schema["description"] = description;
  return schema;
}

}  // namespace ascento::bridge::fox
