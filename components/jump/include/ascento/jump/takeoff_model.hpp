// The extraction profile from the model's jump budget: both hips at a fraction `scale` (0..1)
// of their torque-speed envelope, plus the knee springs, extend the legs from the crouch to the
// take-off height with the wheels on the ground (moving mass: body and legs); the legs then pick
// up the wheels (momentum conserved) and the robot flies. The wheels' apex above the take-off
// floor is the CoM's ballistic rise plus what tucking the legs in flight lifts the wheels (the
// moving mass's share of the retraction, partial if the hips cannot finish it before the apex),
// as in model::jump_budget.
#pragma once

#include <array>

#include "ascento/model/leg_kinematics.hpp"
#include "ascento/model/robot_params.hpp"

namespace ascento::jump {

struct TakeoffPrediction {
  double takeoff_speed_m_s = 0;  // moving mass, at the take-off height
  double liftoff_speed_m_s = 0;  // whole robot's CoM after the pick-up
  double com_rise_m = 0;
  double wheel_apex_m = 0;  // wheel bottom above the take-off floor at the apex
  double extension_time_s = 0;
};

class TakeoffModel {
 public:
  static constexpr int kTableSize = 41;  // scales 0, 0.025, ..., 1

  // Heights in m (crouch start, take-off, tucked in flight). Fills the table (configure time).
  TakeoffModel(const model::RobotParams& robot, const model::LegKinematics& legs,
               double start_height_m, double takeoff_height_m, double flight_height_m, double dt_s);

  TakeoffPrediction predict(double scale) const noexcept;
  // Smallest scale whose predicted apex reaches `apex_m` (linear in the table), 1 if none does.
  double scale_for_apex(double apex_m) const noexcept;
  double apex_for_scale(double scale) const noexcept;  // interpolated from the table
  double max_apex_m() const noexcept { return apex_[kTableSize - 1]; }

 private:
  model::RobotParams robot_;
  model::LegKinematics legs_;
  double h0_, h1_, hf_, dt_;
  std::array<double, kTableSize> apex_{};
};

}  // namespace ascento::jump
