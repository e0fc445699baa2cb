// Hip position targets for the commanded leg height while balancing: the height reference is
// clamped to the working range and rate-limited, mapped through the inverse leg kinematics, and
// the hip angle step is rate-limited again. Pure; update is noexcept and allocation-free.
#pragma once

#include <array>

#include "ascento/lqr/lqr_config.hpp"
#include "ascento/model/leg_kinematics.hpp"

namespace ascento::lqr {

struct HipTargets {
  std::array<double, 2> position_rad{0.0, 0.0};    // [0] left, [1] right, leg-model convention
  std::array<double, 2> velocity_rad_s{0.0, 0.0};  // feed-forward of the rate-limited motion
  // Static feed-forward (Nm, + extends): the hip torque that holds `load_per_leg_n` at the target
  // angle, minus what the knee spring already gives there.
  std::array<double, 2> torque_ff_nm{0.0, 0.0};
  double height_m = 0;          // the rate-limited height being commanded
  bool reference_valid = true;  // false: non-finite reference, target held
};

class HeightController {
 public:
  // Keeps a copy of the kinematics. `load_per_leg_n` (N, >= 0) is the vertical wheel force one leg
  // carries standing (half the weight of body and legs); 0 gives a spring-only feed-forward.
  // Throws std::invalid_argument for non-positive rates or a negative load.
  HeightController(const model::LegKinematics& legs, const HeightControllerConfig& config,
                   double load_per_leg_n = 0.0);

  // Starts from the measured height (e.g. on becoming active): no jump in the targets.
  void reset(double height_m) noexcept;

  // One step of dt_s (> 0) toward h_ref_m. A non-finite h_ref or dt holds the last target.
  HipTargets update(double h_ref_m, double dt_s) noexcept;

  double commanded_height() const noexcept { return h_; }

 private:
  model::LegKinematics legs_;
  HeightControllerConfig config_;
  double load_n_ = 0;
  double h_ = 0;
  double q_ = 0;
};

}  // namespace ascento::lqr
