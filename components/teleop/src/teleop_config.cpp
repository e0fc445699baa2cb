#include "ascento/teleop/teleop_config.hpp"

#include <algorithm>

#include "ascento/model/robot_params.hpp"

namespace ascento::teleop {

std::string_view name_of(PadAxis axis) {
  switch (axis) {
    case PadAxis::kLeftX:
      return "leftx";
    case PadAxis::kLeftY:
      return "lefty";
    case PadAxis::kRightX:
      return "rightx";
    case PadAxis::kRightY:
      return "righty";
    case PadAxis::kLeftTrigger:
      return "lefttrigger";
    case PadAxis::kRightTrigger:
      return "righttrigger";
  }
  return "";
}

bool is_pad_button(std::string_view name) {
  return std::find(kPadButtonNames.begin(), kPadButtonNames.end(), name) != kPadButtonNames.end();
}

namespace detail {

params::Rule<std::string> pad_button(bool allow_none) {
  return {[allow_none](const std::string& name) -> std::optional<std::string> {
            if (is_pad_button(name) || (allow_none && name == kNoButton)) return std::nullopt;
            std::string names;
            for (std::string_view n : kPadButtonNames) names += std::string(n) + ", ";
            names += allow_none ? "or none" : "(no 'none': it must be mapped)";
            return "unknown game controller button '" + name + "' (SDL names: " + names + ")";
          },
          allow_none ? "SDL button name, none" : "SDL button name"};
}

}  // namespace detail

std::optional<params::Invalid> TeleopConfig::validate() const {
  if (!virtual_gamepad.empty() && device != Device::kGamepad) {
    return params::Invalid{"virtual_gamepad",
                           "is the game controller's test mode: device must be gamepad"};
  }
  if (height_min_m >= height_max_m) {
    return params::Invalid{"height.min_m", "must be below height.max_m"};
  }
  const auto& b = gamepad.buttons;
  for (std::size_t i = 0; i < b.size(); ++i) {
    if (b[i] != kNoButton && b[i] == gamepad.deadman) {
      return params::Invalid{"gamepad.buttons." + std::string(kActionNames[i]),
                             "is the dead-man button '" + gamepad.deadman + "'"};
    }
  }
  const auto& s = spacemouse.buttons;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == spacemouse.deadman) {
      return params::Invalid{"spacemouse.buttons." + std::string(kActionNames[i]),
                             "is the dead-man button " + std::to_string(spacemouse.deadman)};
    }
  }
  return std::nullopt;
}

DeviceProfile profile_of(const TeleopConfig& c) {
  switch (c.device) {
    case Device::kGamepad:
      return {c.gamepad.shaping, c.gamepad.take_over_on_arm};
    case Device::kSpaceMouse:
      return {c.spacemouse.shaping, c.spacemouse.take_over_on_arm};
    case Device::kKeyboard:
      // Keys set the axes in steps: nothing to shape.
      return {Shaping{0, 0}, c.keyboard.take_over_on_arm};
  }
  return {};
}

TeleopConfig load_teleop_config(const params::Tree& tree, const std::string& section) {
  TeleopConfig c;
  if (tree.has_section("robot")) {
    const model::RobotParams robot = model::load_robot_params(tree.section("robot"));
    c.robot_height_min_m = robot.height_min_m;
    c.robot_height_max_m = robot.height_max_m;
    c.height_min_m = std::max(c.height_min_m, robot.height_min_m);
    c.height_max_m = std::min(c.height_max_m, robot.height_max_m);
    c.height_start_m = std::clamp(c.height_start_m, c.height_min_m, c.height_max_m);
  }
  params::load(tree.optional_section(section), c);
  return c;
}

}  // namespace ascento::teleop
