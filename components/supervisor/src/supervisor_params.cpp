#include "ascento/supervisor/supervisor_params.hpp"

#include "ascento/model/robot_params.hpp"

namespace ascento::supervisor {

SupervisorParams load_supervisor_params(const params::Tree& tree, const std::string& section) {
  // The robot's limits first: the supervisor's defaults are the robot's, and it may only tighten.
  const model::RobotParams robot = model::load_robot_params(tree.section("robot"));
  SupervisorParams p;
  p.wheel_torque_limit_nm = robot.wheel_motor.peak_torque_nm;
  p.hip_torque_limit_nm = robot.hip_motor.peak_torque_nm;
  p.hip_speed_limit_rad_s = robot.hip_motor.max_speed_rad_s;
  p.hip_angle_min_rad = robot.hip_angle_min_rad;
  p.hip_angle_max_rad = robot.hip_angle_max_rad;
  p.height_min_m = robot.height_min_m;
  p.height_max_m = robot.height_max_m;
  params::load(tree.section(section), p);
  return p;
}

}  // namespace ascento::supervisor
