// Leaning by the legs: the body's roll from two different leg heights, how far the legs' height
// range lets it roll about a mean height, and the quasi-static lateral acceleration at which a
// wheel lifts in a steady turn, upright and leaning (components/model/README.md, "Lean").
//
// Convention (the estimator's: idl/estimate.idl beta_rad and roll_rad, estimator Legs): roll
// beta, + left side up. With both wheels on flat ground the body rolls by
//   tan(beta) = (h_left - h_right) / track,
// h the leg heights (leg_kinematics.hpp) and track = robot.track_width_m. Lateral acceleration
// a_lat (m/s^2) + to the robot's left: a forward left turn (v > 0, omega > 0) has a_lat = v omega
// > 0, and leaning into it is beta < 0 (left side down).
//
// The turn statics treat the robot as rigid at the given leg heights, the wheels as thin discs
// (contact directly below the axle in the wheel's plane, so a rolled wheel's contact sits
// r sin(beta) to the side of its centre) and ignore the few mm by which the axles sit fore or aft
// of each other. Every function here is noexcept and does not allocate; NaN in, NaN out, except
// where said.
#pragma once

#include "ascento/model/leg_kinematics.hpp"
#include "ascento/model/robot_params.hpp"

namespace ascento::model {

struct LegHeights {
  double left_m = 0;
  double right_m = 0;
};

// h_left = h + (track/2) tan(beta), h_right = h - (track/2) tan(beta): the leg heights that roll
// the body by beta about mean height h. Not clamped to the leg range (see max_roll_rad).
LegHeights leg_heights_for_roll(double mean_height_m, double roll_rad, double track_m) noexcept;

// atan2(h_left - h_right, track): the roll two leg heights give (the estimator's beta).
double roll_for_leg_heights(double left_m, double right_m, double track_m) noexcept;

// The largest |beta| (rad, >= 0) that keeps both legs inside [height_min, height_max] about mean
// height h: atan(min(h - height_min, height_max - h) / (track / 2)). 0 at either end of the range
// and outside it (no room to lean without moving the mean) and for a non-finite h.
double max_roll_rad(double mean_height_m, double height_min_m, double height_max_m,
                    double track_m) noexcept;
double max_roll_rad(const RobotParams& robot, double mean_height_m) noexcept;

// The lean into a turn with lateral acceleration a_lat: beta = -atan(a_lat / g), which puts the
// resultant of gravity and the inertial force along the body's vertical axis (a point mass on a
// stick standing on the contact line; the robot's wheel mass and radius make the exact balance a
// few per cent different, see turn_statics).
double lean_for_lateral_accel(double lateral_accel_m_s2, double gravity_m_s2) noexcept;

// The whole robot (body, both legs at their heights, wheels) standing on flat ground.
struct TurnStatics {
  double roll_rad = 0;              // beta, + left side up
  double com_height_m = 0;          // the whole robot's centre of mass above the ground
  double com_lateral_m = 0;         // its horizontal offset from the contacts' midpoint, + left
  double contact_half_track_m = 0;  // half the contacts' horizontal distance, track / (2 cos beta)
  double mass_kg = 0;               // the sum of the parts
  // The quasi-static lateral acceleration (m/s^2, > 0) at which the inner wheel lifts: turning
  // left (a_lat > 0) the left wheel lifts above lift_accel_left_turn, turning right the right one
  // above lift_accel_right_turn (of |a_lat|). Moment balance about the outer contact:
  //   a_lift = g (contact_half_track +- com_lateral) / com_height.
  double lift_accel_left_turn_m_s2 = 0;
  double lift_accel_right_turn_m_s2 = 0;
};

// The robot with its left and right leg at these heights (m, clamped to the linkage's reach).
TurnStatics turn_statics(const RobotParams& robot, const LegKinematics& legs, double left_m,
                         double right_m) noexcept;
// The same about mean height h rolled by beta (leg_heights_for_roll).
TurnStatics turn_statics_at_roll(const RobotParams& robot, const LegKinematics& legs,
                                 double mean_height_m, double roll_rad) noexcept;

// The lean figures at one mean height (the README's table).
struct LeanLimits {
  double height_m = 0;
  double max_roll_rad = 0;             // max_roll_rad(h): the legs' range
  double roll_cap_rad = 0;             // min(max_roll_rad, the cap asked for)
  double lift_accel_upright_m_s2 = 0;  // inner wheel lifts, beta = 0
  // Leaning in by roll_cap (the most the legs and the cap allow), whatever the acceleration.
  double lift_accel_at_cap_m_s2 = 0;
  // Leaning in by lean_for_lateral_accel(a), limited to roll_cap: the smallest a at which the
  // inner wheel lifts (a = lift threshold at the lean a itself asks for). Where the lean is not
  // capped the resultant stays between the wheels, so this is lift_accel_at_cap once a asks for
  // more than the cap.
  double lift_accel_auto_m_s2 = 0;
  double lean_for_upright_lift_rad = 0;  // |lean_for_lateral_accel(lift_accel_upright)|
  double slide_accel_m_s2 = 0;           // friction * g: the tyres slide beyond this
};

// roll_cap_rad >= 0 (e.g. the LQR's lean.max_rad). Heights outside the range are clamped.
LeanLimits lean_limits(const RobotParams& robot, const LegKinematics& legs, double mean_height_m,
                       double roll_cap_rad) noexcept;

}  // namespace ascento::model
