// One step of the LQR component: an estimate, the latest setpoint and whether the robot is in
// a mode where this controller holds the height in, one proposal out. Everything the node
// decides per estimate lives here (the gain-scheduled LQR, the height controller's reset and
// dt, the activity decision), so the node and replay tests drive the same code. Pure: no DDS,
// no clock, no allocation after construction, nothing throws in step().
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>

#include "ascento/lqr/gain_schedule.hpp"
#include "ascento/lqr/height_controller.hpp"
#include "ascento/lqr/lqr_config.hpp"
#include "ascento/lqr/lqr_controller.hpp"
#include "ascento/model/robot_params.hpp"

namespace ascento::lqr {

// The fields of a state estimate the LQR uses.
struct StageEstimate {
  std::int64_t stamp_ns = 0;  // sample stamp (sim or robot time)
  double theta_rad = 0;
  double theta_dot_rad_s = 0;
  double v_m_s = 0;
  double omega_rad_s = 0;
  double h_m = 0;
};

// The gated references of the supervisor's setpoint.
struct StageSetpoint {
  double v_m_s = 0;
  double omega_rad_s = 0;
  double h_m = 0;
};

struct StageProposal {
  std::int64_t stamp_ns = 0;  // the estimate's stamp
  // false: a non-finite estimate (or no height yet): wheels and hips disabled, torque zero.
  bool active = false;
  bool saturated = false;                           // a wheel torque was limited
  std::array<double, 2> wheel_torque_nm{0.0, 0.0};  // zero when not active
  HipTargets hips;
};

class LqrStage {
 public:
  // Throws std::invalid_argument for a bad height-controller configuration (configure time).
  LqrStage(const model::RobotParams& robot, const LqrConfig& config, const GainSchedule& schedule);

  // The latest setpoint. A non-finite one is refused (returns false) and the previous one kept.
  bool set_setpoint(const StageSetpoint& s) noexcept;
  // Balancing or jumping: the height follows the setpoint. Otherwise it follows the measured
  // height, so taking the hips back causes no jump in the targets.
  void set_in_charge(bool in_charge) noexcept { in_charge_ = in_charge; }

  // One proposal for one estimate. dt of the height controller = the stamp difference to the
  // previous estimate (at most 0.05 s), else the configured period.
  const StageProposal& step(const StageEstimate& e) noexcept;

 private:
  LqrController controller_;
  HeightController height_;
  double period_s_;
  std::optional<StageSetpoint> setpoint_;
  bool in_charge_ = false;
  bool height_started_ = false;
  std::optional<std::int64_t> last_stamp_ns_;
  StageProposal out_;
};

}  // namespace ascento::lqr
