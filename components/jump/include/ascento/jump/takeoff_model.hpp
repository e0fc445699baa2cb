// The extraction profile from the model's jump budget: both hips at a fraction `scale` (0..1)
// of their torque-speed envelope, plus the knee springs, extend the legs from the crouch to the
// take-off height with the wheels on the ground (moving mass: body and legs); the legs then pick
// up the wheels (momentum conserved) and the robot flies. The wheels' apex above the take-off
// floor is the CoM's ballistic rise plus what tucking the legs in flight lifts the wheels (the
// moving mass's share of the retraction, partial if the tuck is not over by the apex), as in
// model::jump_budget.
//
// Five calibration constants (`TakeoffCalibration`) carry what the rigid model leaves out: the
// share of the commanded torque that accelerates the robot and a constant torque it misses
// (series spring, leg inertia, transmission, the legs' own weight), the speed the pick-up of the
// wheels leaves (the momentum of the leg links and the impact's losses), and how much of the
// tuck's geometric lift the flight impedance realises and how fast. They are measured, not assumed:
// components/jump/calibration/ runs jumps at fixed torque scales in the simulator (or on the
// robot), reads the take-off speeds and apexes and fits them (README "Calibration").
#pragma once

#include <array>

#include "ascento/model/leg_kinematics.hpp"
#include "ascento/model/robot_params.hpp"

namespace ascento::jump {

struct TakeoffCalibration {
  double torque_efficiency = 1.0;  // share of the commanded hip torque that extends the legs
  double torque_offset_nm = 0.0;   // per hip, a constant torque the model misses (+: extends)
  double liftoff_ratio = 0.0;      // CoM speed after the pick-up per take-off speed; 0: mass ratio
  double tuck_share = 1.0;         // share of the tuck's geometric wheel lift reached
  double tuck_time_s = 0.0;        // time to reach it; 0: the hips' mean speed over the tuck
};

struct TakeoffPrediction {
  double takeoff_speed_m_s = 0;  // moving mass, at the take-off height
  double liftoff_speed_m_s = 0;  // whole robot's CoM after the pick-up
  double com_rise_m = 0;
  double tuck_lift_m = 0;   // the wheels' lift from tucking the legs, by the apex
  double wheel_apex_m = 0;  // wheel bottom above the take-off floor at the apex
  double extension_time_s = 0;
};

// The extension alone from h0 to h1 (take-off and lift-off speeds, time), without the tuck.
TakeoffPrediction predict_extension(const model::RobotParams& robot,
                                    const model::LegKinematics& legs, double h0, double h1,
                                    double dt, const TakeoffCalibration& calibration,
                                    double scale) noexcept;

class TakeoffModel {
 public:
  static constexpr int kTableSize = 81;  // scales 0, 0.0125, ..., 1

  // Heights in m (crouch start, take-off, tucked in flight). Fills the table (configure time).
  TakeoffModel(const model::RobotParams& robot, const model::LegKinematics& legs,
               double start_height_m, double takeoff_height_m, double flight_height_m, double dt_s,
               const TakeoffCalibration& calibration = {});

  TakeoffPrediction predict(double scale) const noexcept;
  // The extension alone (take-off and lift-off speeds, time), without the flight's tuck.
  TakeoffPrediction predict_extension(double scale) const noexcept;
  // The tuck's lift by the apex of a flight that lifts off at `liftoff_speed_m_s`.
  double tuck_lift_m(double liftoff_speed_m_s) const noexcept;
  // Smallest scale whose predicted apex reaches `apex_m` (linear in the table), 1 if none does.
  double scale_for_apex(double apex_m) const noexcept;
  double apex_for_scale(double scale) const noexcept;  // interpolated from the table
  double max_apex_m() const noexcept { return apex_[kTableSize - 1]; }
  const TakeoffCalibration& calibration() const noexcept { return cal_; }

 private:
  model::RobotParams robot_;
  model::LegKinematics legs_;
  double h0_, h1_, hf_, dt_;
  TakeoffCalibration cal_;
  std::array<double, kTableSize> apex_{};
};

}  // namespace ascento::jump
