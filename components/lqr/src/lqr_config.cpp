#include "ascento/lqr/lqr_config.hpp"

namespace ascento::lqr {

LqrConfig load_lqr_config(const params::Node& n, const model::RobotParams& robot) {
  LqrConfig c;
  c.torque_limit_nm = robot.wheel_motor.peak_torque_nm;
  params::load(n, c, robot);
  return c;
}

}  // namespace ascento::lqr
