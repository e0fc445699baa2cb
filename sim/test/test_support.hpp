// Helpers shared by the simulator tests: set-ups from the repository's files, command builders
// and a balancing stand-in controller.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "ascento/sim/setup.hpp"
#include "ascento/sim/sim_core.hpp"

namespace ascento::sim::test {

SimSetup setup(const std::string& initial_state, const std::vector<std::string>& overrides = {},
               const std::string& world = "flat");
std::unique_ptr<SimCore> make_core(const SimSetup& s, std::uint64_t seed = 1);

// Hips holding angle q in the drive's position mode, wheels in torque mode with `wheel_nm`.
data::ActuatorTargets hold_hips(double q, double wheel_nm = 0.0);

// A stand-in balancing controller: wheel torques from tilt, tilt rate, forward velocity and yaw
// rate with gains from a discrete LQR of the model's linearisation at the current height, hips
// holding their angle. Uses the sensor samples only: tilt from the integrated gyro, levelled
// once from the accelerometer at start (with a slow accelerometer correction), velocity from
// the wheel encoders.
class StandInBalancer {
 public:
  StandInBalancer(const SimCore& core, double hip_angle);
  data::ActuatorTargets update(const SimCore& core);
  double tilt_estimate() const { return theta_; }

 private:
  double q_;
  double theta_ = 0;
  double theta_eq_ = 0;
  double dt_;
  double r_;
  Eigen::Matrix<double, 2, 4> K_;
};

}  // namespace ascento::sim::test
