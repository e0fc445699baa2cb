// Hip position targets for the commanded leg height and body roll while balancing: the height
// reference is clamped to the working range, the roll reference beta to the roll limit (the cap
// and what the legs' range leaves about that height) and smoothed (ReferenceFilter: critically
// damped, roll rate limited), each leg's height h +- (track/2) tan(beta) is rate-limited, mapped
// through the inverse leg kinematics, and each hip angle step is rate-limited again. Pure; update
// is noexcept and allocation-free.
//
// Roll convention: the estimator's beta (idl/estimate.idl): + left side up, tan(beta) =
// (h_left - h_right) / track with both wheels on the ground (model/lean.hpp).
#pragma once

#include <array>

#include "ascento/lqr/lqr_config.hpp"
#include "ascento/lqr/reference_filter.hpp"
#include "ascento/model/leg_kinematics.hpp"

namespace ascento::lqr {

struct HipTargets {
  std::array<double, 2> position_rad{0.0, 0.0};    // [0] left, [1] right, leg-model convention
  std::array<double, 2> velocity_rad_s{0.0, 0.0};  // feed-forward of the rate-limited motion
  // Static feed-forward (Nm, + extends): the hip torque that holds `load_per_leg_n` at the target
  // angle, minus what the knee spring already gives there.
  std::array<double, 2> torque_ff_nm{0.0, 0.0};
  std::array<double, 2> leg_height_m{0.0, 0.0};  // each leg's rate-limited height, [0] left
  double height_m = 0;          // their mean: the rate-limited height being commanded
  double roll_rad = 0;          // the roll they give, atan2(left - right, track)
  double roll_goal_rad = 0;     // the roll reference after the roll limit (the filter's input)
  double roll_rate_rad_s = 0;   // the filtered roll reference's rate
  bool roll_limited = false;    // the roll reference was beyond the roll limit this step
  bool reference_valid = true;  // false: non-finite reference, target held
};

// The body's roll by the legs.
struct RollConfig {
  double track_width_m = 0;     // between the wheels' contact points (m, >= 0)
  double max_roll_rad = 0;      // largest |beta| commanded (rad, >= 0); 0: both legs always equal
  double smoothing_s = 0.15;    // roll reference filter: both poles at -1/smoothing_s (> 0)
  double rate_max_rad_s = 1.0;  // its roll rate limit (> 0)
};

class HeightController {
 public:
  // Keeps a copy of the kinematics. `load_per_leg_n` (N, >= 0) is the vertical wheel force one leg
  // carries standing (half the weight of body and legs); 0 gives a spring-only feed-forward.
  // Throws std::invalid_argument for non-positive rates, a negative load, a negative roll limit,
  // a roll limit > 0 with a track <= 0, or a non-positive roll smoothing or rate.
  HeightController(const model::LegKinematics& legs, const HeightControllerConfig& config,
                   double load_per_leg_n = 0.0, const RollConfig& roll = {});

  // Starts from the measured height, both legs equal and the roll filter at rest at 0 (e.g. on
  // becoming active): no jump in the mean target.
  void reset(double height_m) noexcept;

  // One step of dt_s (> 0) toward h_ref_m with the body level (beta = 0).
  HipTargets update(double h_ref_m, double dt_s) noexcept;
  // One step toward mean height h_ref_m rolled by beta_ref_rad. The mean goal is h_ref clamped to
  // the height range; beta is clamped to +-L, L = min(max_roll_rad, model::max_roll_rad(mean
  // goal)), then filtered (the filter's output kept within +-L too), so both legs' goals
  // h +- (track/2) tan(beta) lie in the range and their mean is the mean goal: near an end of the
  // range the roll gives way, never the height (at 0.31 and 0.66 m there is no room to roll at
  // all). Each leg then moves toward its goal at height_rate_m_s and its hip at hip_rate_rad_s.
  // With beta_ref = 0 throughout this is exactly update(h_ref_m, dt_s). A non-finite h_ref,
  // beta_ref or dt holds the last targets.
  HipTargets update(double h_ref_m, double beta_ref_rad, double dt_s) noexcept;

  // The mean of both legs' commanded heights.
  double commanded_height() const noexcept { return 0.5 * (h_[0] + h_[1]); }

 private:
  model::LegKinematics legs_;
  HeightControllerConfig config_;
  double load_n_ = 0;
  RollConfig roll_;
  ReferenceFilter roll_filter_;        // "velocity" = beta (rad), "acceleration" = its rate
  std::array<double, 2> h_{0.0, 0.0};  // per leg, [0] left
  std::array<double, 2> q_{0.0, 0.0};
};

}  // namespace ascento::lqr
