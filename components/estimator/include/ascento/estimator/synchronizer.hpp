// Matches wheel and hip samples to IMU samples: the estimator's input side, pure and
// deterministic (no clock, no threads; the node serialises the calls).
//
// Exact mode (lockstep simulation): an IMU sample of stamp k is handed out once the wheel and hip
// samples of stamp k have arrived, in whatever order the three came. Whether one of them is
// missing is decided when it can no longer come: a later stamp of that topic arrived (each topic
// is delivered in order), or the next IMU sample arrived. Then k is handed out with what is there
// (has_wheel / has_hip false), or when the simulator's clock said the step does not carry it
// (expect: the clock goes out before the step's samples, so a dropout is decided in sim steps),
// or when the caller gives up on it (resolve_pending: in lockstep nothing else arrives while a
// step waits). Step k is never matched with a sample of another step.
//
// Latest mode (hardware): every IMU sample is handed out at once with the latest wheel and hip
// samples whose stamps lie within max_age_s of it (either side); wheel_new / hip_new say whether
// the filter has seen that sample before.
//
// Rejected (counted, FusedInput::rejected): samples whose stamp does not increase on their topic
// (time going backwards or a duplicate). The wheel and hip samples are kept in fw::StampRing,
// whose matching rule (a topic is settled for step k when sample k or a later one is here) the
// supervisor shares. Nothing here allocates or throws after construction.
#pragma once

#include <array>
#include <cstdint>

#include "ascento/data/system.hpp"
#include "ascento/estimator/estimator_params.hpp"
#include "ascento/estimator/types.hpp"
#include "ascento/framework/stamp_ring.hpp"

namespace ascento::estimator {

// Up to two inputs ready after one push (the previous step resolved and the new one complete).
struct Ready {
  int count = 0;
  std::array<FusedInput, 2> items{};
};

class Synchronizer {
 public:
  explicit Synchronizer(const SyncParams& params) noexcept;

  // Samples as received (header.stamp_ns pairs them; the rest is handed on untouched).
  Ready push_imu(const data::Imu& s) noexcept;
  Ready push_wheel(const data::WheelState& s) noexcept;
  Ready push_hip(const data::HipState& s) noexcept;

  std::uint32_t rejected_total() const noexcept { return rejected_total_; }
  // An IMU sample is waiting for its wheel or hip sample (exact mode).
  bool pending() const noexcept { return has_pending_; }
  std::int64_t pending_stamp() const noexcept {
    return has_pending_ ? pending_imu_.header.stamp_ns : 0;
  }
  // Hands the waiting IMU sample out with what has arrived (exact mode): the caller decided that
  // the rest will not come (the node: after SyncParams::exact_wait_s of wall time).
  Ready resolve_pending() noexcept;
  // The newest wheel or hip stamp no IMU sample has come for yet (exact mode; 0 if none): in
  // lockstep an IMU dropout leaves the step's wheel and hip samples without their IMU sample.
  std::int64_t orphan_stamp() const noexcept;
  // Hands that step out with its IMU sample marked missing (FusedInput::imu_missing): the caller
  // decided it will not come. An IMU sample of that stamp arriving later is rejected (counted).
  Ready resolve_missing_imu() noexcept;
  // Exact mode: what the step of `stamp` publishes (data::ClockSensors bits of the simulator's
  // clock, kStated set; otherwise ignored). A topic the step does not carry is settled for it at
  // once; a step without its IMU sample goes out (imu_missing) once the samples it does carry
  // are here. Only the newest step's announcement is kept.
  Ready expect(std::int64_t stamp, std::uint8_t sensors) noexcept;
  // An announcement for the waiting step (or the orphaned one) has come: whatever is still
  // missing was announced and is late, not dropped.
  bool announced(std::int64_t stamp) const noexcept {
    return announced_stamp_ != 0 && announced_stamp_ == stamp;
  }

 private:
  static constexpr int kRing = 16;  // wheel/hip samples kept for matching (16 steps)
  template <class S>
  using Ring = fw::StampRing<S, kRing>;

  template <class S>
  Ready push_encoder(Ring<S>& ring, const S& s) noexcept;
  void count_rejected() noexcept {
    ++rejected_since_;
    ++rejected_total_;
  }
  void try_resolve(Ready& out, bool force) noexcept;
  // The announced step carries no IMU sample and its wheel and hip samples are here.
  void try_missing_imu(Ready& out) noexcept;
  // Step k out with its IMU sample marked missing.
  void emit_missing_imu(Ready& out, std::int64_t k) noexcept;
  bool carries(std::int64_t k, std::uint8_t bit) const noexcept {
    return announced_stamp_ != k || (announced_ & bit) != 0;
  }
  void emit(Ready& out) noexcept;

  SyncParams params_;
  Ring<data::WheelState> wheels_;
  Ring<data::HipState> hips_;
  data::Imu pending_imu_{};
  bool pending_missing_ = false;  // pending_imu_ stands for a sample that never came
  bool has_pending_ = false;
  bool have_imu_ = false;
  std::int64_t last_imu_stamp_ = 0;
  std::int64_t last_used_wheel_ = INT64_MIN, last_used_hip_ = INT64_MIN;
  std::uint32_t rejected_since_ = 0;
  std::uint32_t rejected_total_ = 0;
  std::int64_t announced_stamp_ = 0;  // the newest step the clock announced
  std::uint8_t announced_ = 0;        // its data::ClockSensors bits
};

}  // namespace ascento::estimator
