// Parameters of `ascento teleop` (section `teleop:`, config/teleop.yaml): the device, the limits
// of the references it sends, and each device's mapping. SI units. Declared once here (describe);
// the loader, its errors and the README's table all come from this declaration. No DDS.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "ascento/framework/params.hpp"
#include "ascento/teleop/input.hpp"

namespace ascento::teleop {

enum class Device : std::uint8_t { kGamepad, kSpaceMouse, kKeyboard };

// SDL's game controller axes, in SDL_GameControllerAxis order (the names SDL's
// SDL_GameControllerGetAxisFromString takes).
enum class PadAxis : std::uint8_t { kLeftX, kLeftY, kRightX, kRightY, kLeftTrigger, kRightTrigger };
std::string_view name_of(PadAxis axis);

// SDL's game controller button names (SDL_GameControllerGetButtonFromString), in
// SDL_GameControllerButton order; "none" leaves an action unmapped.
inline constexpr std::array<std::string_view, 21> kPadButtonNames{
    "a",
    "b",
    "x",
    "y",
    "back",
    "guide",
    "start",
    "leftstick",
    "rightstick",
    "leftshoulder",
    "rightshoulder",
    "dpup",
    "dpdown",
    "dpleft",
    "dpright",
    "misc1",
    "paddle1",
    "paddle2",
    "paddle3",
    "paddle4",
    "touchpad",
};
inline constexpr std::string_view kNoButton = "none";
// Whether `name` is one of kPadButtonNames.
bool is_pad_button(std::string_view name);

// The six axes of a SpaceMouse as spacenavd reports them: translation x (right), y (up), z
// (towards the user), rotation about each.
enum class PuckAxis : std::uint8_t { kX, kY, kZ, kRx, kRy, kRz };

// How a device's axes are shaped: below `deadzone` (a fraction of full scale) the axis is 0,
// above it the rest of the travel maps onto 0..1, then `expo` bends it: (1 - expo) x + expo x^3.
struct Shaping {
  double deadzone = 0.1;
  double expo = 0.0;
};

struct GamepadConfig {
  int index = 0;  // which game controller SDL lists (0: the first)
  Shaping shaping;
  bool take_over_on_arm = false;
  PadAxis v_axis = PadAxis::kLeftY;
  bool v_invert = true;  // SDL's y axes grow downwards: up on the stick is forward
  PadAxis omega_axis = PadAxis::kRightX;
  bool omega_invert = true;  // stick right is a clockwise turn: negative omega
  std::string deadman = "leftshoulder";
  // Buttons of the actions, in Action order (kActionNames); "none": unmapped.
  std::array<std::string, kActionCount> buttons{"a",    "y",      "x",     "b",
                                                "dpup", "dpdown", "start", "back"};
};

struct SpaceMouseConfig {
  double full_scale = 350;  // raw spacenavd units at full deflection
  Shaping shaping;
  bool take_over_on_arm = true;
  PuckAxis v_axis = PuckAxis::kZ;
  bool v_invert = true;  // pushing the puck away from the user is -z: forward
  PuckAxis omega_axis = PuckAxis::kRy;
  bool omega_invert = false;  // twisting counter-clockwise (seen from above) is +ry: turn left
  int deadman = 0;
  // Button numbers of the actions, in Action order; -1: unmapped.
  std::array<int, kActionCount> buttons{-1, -1, -1, -1, -1, -1, -1, 1};
  double reconnect_s = 1.0;
};

struct KeyboardConfig {
  double v_step_m_s = 0.1;
  double omega_step_rad_s = 0.1;
  bool take_over_on_arm = true;
};

struct TeleopConfig {
  Device device = Device::kGamepad;
  double rate_hz = 50;
  double v_max_m_s = 2.2;  // the paper's 8 km/h
  double omega_max_rad_s = 1.1;
  double accel_max_m_s2 = 1.5;
  double yaw_accel_max_rad_s2 = 3.0;
  double height_min_m = 0.31;
  double height_max_m = 0.66;
  double height_step_m = 0.02;
  double height_start_m = 0.45;
  // The robot's height range (robot.leg of config/robot.yaml when given; else the paper's),
  // which the height limits must lie in. Not read from this section.
  double robot_height_min_m = 0.31;
  double robot_height_max_m = 0.66;
  // Test mode: a timeline file (pad_timeline.hpp) driving an SDL virtual game controller.
  std::string virtual_gamepad;
  GamepadConfig gamepad;
  SpaceMouseConfig spacemouse;
  KeyboardConfig keyboard;

  std::optional<params::Invalid> validate() const;
};

// The shaping and take-over rule of the configured device.
struct DeviceProfile {
  Shaping shaping;
  bool take_over_on_arm = false;
};
DeviceProfile profile_of(const TeleopConfig& c);

namespace detail {
// An SDL button name, or "none" if `allow_none`.
params::Rule<std::string> pad_button(bool allow_none);
// What each action's button does, in Action order (the parameter tables).
inline constexpr std::array<std::string_view, kActionCount> kActionMeanings{
    "REQUEST_JUMP",
    "REQUEST_STAND_UP",
    "REQUEST_SIT_DOWN",
    "v, omega 0 and enable false, until take_over",
    "height one step up",
    "height one step down",
    "CONTROL_TAKE_OVER (and enable after a stop)",
    "CONTROL_RELEASE, then nothing is sent"};
}  // namespace detail

inline auto describe(params::Tag<Shaping>) {
  using params::field;
  using params::in_range;
  return params::fields(
      field("deadzone", &Shaping::deadzone, in_range(0, 0.9), "",
            "fraction of full scale read as 0"),
      field("expo", &Shaping::expo, in_range(0, 1), "", "curve: (1 - expo) x + expo x^3"));
}

inline auto describe(params::Tag<GamepadConfig>) {
  using G = GamepadConfig;
  using params::choice;
  using params::field;
  constexpr std::pair<std::string_view, PadAxis> kAxes[] = {
      {"leftx", PadAxis::kLeftX},
      {"lefty", PadAxis::kLeftY},
      {"rightx", PadAxis::kRightX},
      {"righty", PadAxis::kRightY},
      {"lefttrigger", PadAxis::kLeftTrigger},
      {"righttrigger", PadAxis::kRightTrigger}};
  auto button = [](std::size_t i) {
    return field(kActionNames[i], params::at(&G::buttons, i), detail::pad_button(true), "",
                 detail::kActionMeanings[i]);
  };
  return params::fields(
      field("index", &G::index, params::int_in_range(0, 15), "",
            "which game controller (0: the first SDL lists)"),
      params::section("shaping", &G::shaping),
      field("take_over_on_arm", &G::take_over_on_arm, "",
            "pressing the dead-man takes over control (else the take_over button does)"),
      choice("v_axis", &G::v_axis, kAxes, "axis of the forward velocity"),
      field("v_invert", &G::v_invert, "", "negate it (SDL's y axes grow downwards)"),
      choice("omega_axis", &G::omega_axis, kAxes, "axis of the yaw rate"),
      field("omega_invert", &G::omega_invert, "", "negate it (stick right: turn clockwise)"),
      params::group("buttons",
                    field("deadman", &G::deadman, detail::pad_button(false), "",
                          "held: commands are sent; released: nothing is"),
                    button(0), button(1), button(2), button(3), button(4), button(5), button(6),
                    button(7)));
}

inline auto describe(params::Tag<SpaceMouseConfig>) {
  using S = SpaceMouseConfig;
  using params::choice;
  using params::field;
  using params::int_in_range;
  constexpr std::pair<std::string_view, PuckAxis> kAxes[] = {
      {"x", PuckAxis::kX},   {"y", PuckAxis::kY},   {"z", PuckAxis::kZ},
      {"rx", PuckAxis::kRx}, {"ry", PuckAxis::kRy}, {"rz", PuckAxis::kRz}};
  auto button = [](std::size_t i) {
    return field(kActionNames[i], params::at(&S::buttons, i), int_in_range(-1, 63), "",
                 detail::kActionMeanings[i]);
  };
  return params::fields(field("full_scale", &S::full_scale, params::up_to(10000), "",
                              "spacenavd units at full deflection"),
                        params::section("shaping", &S::shaping),
                        field("take_over_on_arm", &S::take_over_on_arm, "",
                              "pressing the dead-man takes over control"),
                        choice("v_axis", &S::v_axis, kAxes, "axis of the forward velocity"),
                        field("v_invert", &S::v_invert, "", "negate it (pushing forward is -z)"),
                        choice("omega_axis", &S::omega_axis, kAxes, "axis of the yaw rate"),
                        field("omega_invert", &S::omega_invert, "", "negate it"),
                        field("reconnect_s", &S::reconnect_s, params::in_range(0.1, 60), "s",
                              "after spacenavd is lost, try to reconnect this often"),
                        params::group("buttons",
                                      field("deadman", &S::deadman, int_in_range(0, 63), "",
                                            "held: commands are sent; released: nothing is"),
                                      button(0), button(1), button(2), button(3), button(4),
                                      button(5), button(6), button(7)));
}

inline auto describe(params::Tag<KeyboardConfig>) {
  using K = KeyboardConfig;
  using params::field;
  return params::fields(
      field("v_step_m_s", &K::v_step_m_s, params::up_to(1), "m/s", "w/s change v by this"),
      field("omega_step_rad_s", &K::omega_step_rad_s, params::up_to(1), "rad/s",
            "a/d change omega by this"),
      field("take_over_on_arm", &K::take_over_on_arm, "", "arming (e) takes over control"));
}

// The keys of the teleop section. The height limits are read against the robot's range, which
// `self` holds when they are read (load_teleop_config sets it first).
inline auto describe(params::Tag<TeleopConfig>, const TeleopConfig& self) {
  using T = TeleopConfig;
  using params::field;
  using params::in_range;
  using params::ref;
  using params::up_to;
  const auto robot_range = [&self] {
    return in_range(ref(self.robot_height_min_m, "robot.leg.height_min_m"),
                    ref(self.robot_height_max_m, "robot.leg.height_max_m"));
  };
  return params::fields(
      params::choice("device", &T::device,
                     {{"gamepad", Device::kGamepad},
                      {"spacemouse", Device::kSpaceMouse},
                      {"keyboard", Device::kKeyboard}},
                     "input device"),
      field("rate_hz", &T::rate_hz, in_range(1, 200), "Hz",
            "commands per second of wall time while the dead-man is held"),
      field("v_max_m_s", &T::v_max_m_s, up_to(5), "m/s", "\\|v\\| at full deflection"),
      field("omega_max_rad_s", &T::omega_max_rad_s, up_to(5), "rad/s",
            "\\|omega\\| at full deflection"),
      field("accel_max_m_s2", &T::accel_max_m_s2, up_to(20), "m/s^2", "v reference rate"),
      field("yaw_accel_max_rad_s2", &T::yaw_accel_max_rad_s2, up_to(50), "rad/s^2",
            "omega reference rate"),
      params::group("height",
                    field("min_m", &T::height_min_m, robot_range(), "m", "lowest h a step gives"),
                    field("max_m", &T::height_max_m, robot_range(), "m", "highest h a step gives"),
                    field("step_m", &T::height_step_m, up_to(0.2), "m", "one height step"),
                    field("start_m", &T::height_start_m,
                          in_range(ref(self.height_min_m, "height.min_m"),
                                   ref(self.height_max_m, "height.max_m")),
                          "m", "h the first step starts from (h is 0, no height request, before)")),
      field("virtual_gamepad", &T::virtual_gamepad, "",
            "test mode: a timeline file driving an SDL virtual game controller"),
      params::section("gamepad", &T::gamepad), params::section("spacemouse", &T::spacemouse),
      params::section("keyboard", &T::keyboard));
}

// Reads the section `section` (absent: every default) and, if the tree has one, the `robot`
// section (ascento::model::load_robot_params), whose height range bounds the height limits.
// Throws params::ConfigError ("file:line: key: reason") for an unknown key, a value out of its
// range, an unknown button or axis name, or height.min_m not below height.max_m.
TeleopConfig load_teleop_config(const params::Tree& tree, const std::string& section = "teleop");

}  // namespace ascento::teleop
