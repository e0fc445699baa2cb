// The LQR component's parameters: section `lqr:` of config/controllers.yaml.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <tuple>

#include "ascento/framework/params.hpp"
#include "ascento/model/robot_params.hpp"

namespace ascento::lqr {

// Six diagonal weights (paper IV-A): Q on x = [theta - theta_eq, theta_dot, v, omega] in
// (1/rad^2, s^2/rad^2, s^2/m^2, s^2/rad^2), R on the wheel torques (1/Nm^2); with integral
// action a seventh, q_position (1/m^2), on p = integral of (v - v_ref) dt (how far the robot is
// ahead of the position its velocity reference implies).
struct LqrWeights {
  double q_theta = 0, q_theta_dot = 0, q_v = 0, q_omega = 0;
  double r_left = 0, r_right = 0;
  double q_position = 0;  // used by the integral design only

  std::optional<params::Invalid> validate() const {
    // Without a weight on the tilt the design would not be asked to stay upright.
    if (!(q_theta > 0))
      return params::Invalid{"q_theta", "must be > 0 (the tilt must be weighted)"};
    return std::nullopt;
  }
};

// Integral action while balancing (section `integral`, optional: without it the paper's
// four-state LQR runs in every mode). Its own design, with its own weights: holding a sustained
// force takes a stiffer loop than the paper's weights give, and the paper's design stays in use
// where the integral does not run (jumping: wheels in the air).
struct IntegralConfig {
  bool enabled = false;  // the file has the section
  LqrWeights weights;    // all seven, q_position > 0
  double limit_m = 0.6;
  // While the filtered reference accelerates faster than this, p is held: the feed-forward and
  // the state feedback track a manoeuvre, the integral is for what persists.
  double hold_above_accel_m_s2 = 0.05;

  std::optional<params::Invalid> validate() const {
    // Unweighted, the integral state's mode at 1 would be left undamped: no stabilising design.
    if (!(weights.q_position > 0)) {
      return params::Invalid{"weights.q_position",
                             "must be > 0 (the integral state must be weighted; leave out the "
                             "section `integral` for no integral action)"};
    }
    return std::nullopt;
  }
};

struct HeightControllerConfig {
  double height_rate_m_s = 0.2;
  double hip_rate_rad_s = 3.0;
};

// Where the body's roll (the legs at different heights, HeightController) comes from.
enum class LeanMode : std::uint8_t {
  kOff = 0,      // never: both legs at the mean height (Setpoint.beta_rad ignored)
  kCommand = 1,  // the setpoint's beta_rad (the operator's, gated by the supervisor)
  kAuto = 2,     // into the turn: beta = -atan(v_ref omega_ref / g) from the tracked references
};

// The lean: its source, the largest |beta| commanded whatever the source (the legs' range about
// the commanded height limits it further, model::max_roll_rad), and how the legs move to it: the
// limited beta through a critically damped filter (both poles at -1/smoothing_s) whose roll rate
// is limited to rate_max_rad_s, so the legs start and stop rolling the body smoothly.
struct LeanConfig {
  LeanMode mode = LeanMode::kCommand;
  double max_rad = 0.4;
  double smoothing_s = 0.15;
  double rate_max_rad_s = 1.0;
};

// The velocity reference the LQR tracks: the setpoint's v through a critically damped
// second-order filter (both poles at -1/smoothing_s) whose acceleration is limited to
// accel_max_m_s2; that acceleration is fed forward as the lean and torque that accelerate the
// linear model at that rate (GainPoint::accel_feedforward).
struct ReferenceConfig {
  double smoothing_s = 0.15;
  double accel_max_m_s2 = 2.0;  // above the supervisor's ramp (1.5)
};

// The jump's extraction (JUMP_PHASE_EXTRACT, some 50 ms of full hip torque): the legs' thrust
// does not pass exactly through the centre of mass and pitches the body up to lift-off faster
// than the LQR's design (for a robot at rest on its legs) answers; the wheels damp that pitch
// rate, each with pitch_damping_nm_s_rad x theta_dot on top of the LQR's torque, within the
// torque limit. The body leaves the ground with the pitch rate it will keep in flight.
struct TakeoffConfig {
  double pitch_damping_nm_s_rad = 0.0;
};

struct LqrConfig {
  double period_s = 0.001;  // ZOH discretisation step
  int heights = 10;         // design heights, equally spaced over the range
  LqrWeights weights;
  IntegralConfig integral;
  ReferenceConfig reference;
  double torque_limit_nm = 3.5;  // default: the robot's wheel motor peak
  HeightControllerConfig height;
  LeanConfig lean;
  TakeoffConfig takeoff;
};

// The weights' keys, all required: the six of the paper's design, and with the integral design
// q_position too.
inline auto weight_fields() {
  using W = LqrWeights;
  using params::field;
  const params::Rule<double> r_weight(
      [](const double& v) -> std::optional<std::string> {
        if (v > 0) return std::nullopt;
        return "must be > 0: R must be positive definite (got " + std::to_string(v) + ")";
      },
      "> 0");
  const auto q = params::non_negative();
  return params::fields(
      field("q_theta", &W::q_theta, q, "1/rad^2", "tilt error, > 0").required(),
      field("q_theta_dot", &W::q_theta_dot, q, "s^2/rad^2", "tilt rate").required(),
      field("q_v", &W::q_v, q, "s^2/m^2", "velocity error").required(),
      field("q_omega", &W::q_omega, q, "s^2/rad^2", "yaw rate error").required(),
      field("r_left", &W::r_left, r_weight, "1/Nm^2", "left wheel torque").required(),
      field("r_right", &W::r_right, r_weight, "1/Nm^2", "right wheel torque").required());
}
inline auto integral_weight_fields() {
  return std::tuple_cat(
      weight_fields(),
      params::fields(params::field("q_position", &LqrWeights::q_position, params::non_negative(),
                                   "1/m^2", "integral of the velocity error, > 0")
                         .required()));
}

inline auto describe(params::Tag<IntegralConfig>) {
  using I = IntegralConfig;
  return params::fields(
      params::section("weights", &I::weights, integral_weight_fields()).required(),
      params::field("limit_m", &I::limit_m, params::in_range(1e-3, 5.0), "m",
                    "\\|p\\| is clamped to this"),
      params::field("hold_above_accel_m_s2", &I::hold_above_accel_m_s2, params::in_range(0.0, 10.0),
                    "m/s^2", "p is held while the reference accelerates faster"));
}

inline auto describe(params::Tag<LqrConfig>, const model::RobotParams& robot) {
  using C = LqrConfig;
  using params::field;
  using params::in_range;
  return params::fields(
      field("period_s", &C::period_s, in_range(1e-5, 0.05), "s",
            "control period: ZOH discretisation step"),
      field("heights", &C::heights, params::int_in_range(2, 64), "",
            "design heights, equally spaced over the leg's range"),
      params::section("weights", &C::weights, weight_fields()).required(),
      field("torque_limit_nm", &C::torque_limit_nm,
            params::up_to(
                params::ref(robot.wheel_motor.peak_torque_nm, "robot.wheel_motor.peak_torque_nm")),
            "Nm", "per-wheel saturation (default: the robot's peak)"),
      params::section("integral", &C::integral).if_present(&IntegralConfig::enabled),
      params::section(
          "reference", &C::reference,
          params::fields(
              field("smoothing_s", &ReferenceConfig::smoothing_s, in_range(0.05, 2.0), "s",
                    "time constant of the velocity reference filter"),
              field("accel_max_m_s2", &ReferenceConfig::accel_max_m_s2, in_range(0.1, 10.0),
                    "m/s^2", "acceleration limit of the reference, fed forward"))),
      params::section(
          "height", &C::height,
          params::fields(
              field("height_rate_m_s", &HeightControllerConfig::height_rate_m_s,
                    in_range(1e-3, 2.0), "m/s", "rate limit of the commanded leg height"),
              field("hip_rate_rad_s", &HeightControllerConfig::hip_rate_rad_s,
                    params::up_to(params::ref(robot.hip_motor.max_speed_rad_s,
                                              "robot.hip_motor.max_speed_rad_s")),
                    "rad/s", "rate limit of the hip targets"))),
      params::section(
          "lean", &C::lean,
          params::fields(
              params::choice("mode", &LeanConfig::mode,
                             {{"off", LeanMode::kOff},
                              {"command", LeanMode::kCommand},
                              {"auto", LeanMode::kAuto}},
                             "roll source: off (none), command (Setpoint.beta_rad), auto "
                             "(-atan(v_ref omega_ref / g))"),
              field("max_rad", &LeanConfig::max_rad, in_range(0.0, 0.8), "rad",
                    "largest \\|beta\\| commanded (the legs' range limits it further)"),
              field("smoothing_s", &LeanConfig::smoothing_s, in_range(0.02, 2.0), "s",
                    "time constant of the roll reference filter"),
              field("rate_max_rad_s", &LeanConfig::rate_max_rad_s, in_range(0.05, 5.0), "rad/s",
                    "roll rate limit of the filtered reference"))),
      params::section(
          "takeoff", &C::takeoff,
          params::fields(field("pitch_damping_nm_s_rad", &TakeoffConfig::pitch_damping_nm_s_rad,
                               in_range(0.0, 50.0), "Nm s/rad",
                               "per wheel, on theta_dot during the jump's extraction"))));
}

// Reads and validates `lqr` as declared above. Throws ascento::params::ConfigError
// ("file:line: lqr.key: reason") for a missing/unknown key, a value out of its range, a
// q_theta <= 0 or an integral.weights.q_position <= 0. The sections integral, reference, lean and
// takeoff are optional.
LqrConfig load_lqr_config(const ascento::params::Node& lqr, const model::RobotParams& robot);

}  // namespace ascento::lqr
