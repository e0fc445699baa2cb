// The simulator's physics core: the Ascento robot of config/robot.yaml in a Bullet world, its
// drives, its sensors, ground truth and disturbance injection. No DDS, no threads, no clock: the
// caller (the sim node, a test) steps it.
//
// Protocol: after construction the sensor samples of step 0 (t = 0) are ready. step(cmd)
// applies `cmd` over one control period (1 / control_rate_hz, internal physics substeps at
// physics_rate_hz) and leaves the samples of the next step. Same robot, config, world, initial
// state, seed, command sequence and disturbances give a bit-identical state (state_hash()).
//
// Robot model: the body is the multibody base; each leg is its closed four-bar (thigh on the
// hip joint, shank on the knee joint carrying the wheel, coupler on its body pivot). The loop is
// closed by two joint-space constraints holding the knee and coupler angles on the linkage's
// closure (from ascento::model::LegKinematics), so the wheel path, the hip angle and the
// torque transmission are those of the kinematic model; the geometric closure error is reported
// in GroundTruth. The knee torsion spring acts on the knee joint. Wheels are rounded-profile
// cylinders on revolute joints with Coulomb friction (robot.yaml) and rolling resistance.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <memory>

#include "ascento/data/actuator.hpp"
#include "ascento/data/sensors.hpp"
#include "ascento/data/sim.hpp"
#include "ascento/model/leg_kinematics.hpp"
#include "ascento/model/robot_params.hpp"
#include "ascento/sim/config.hpp"

namespace ascento::sim {

// Per-leg internals for tests and tools (body frame B unless stated).
struct LegDebug {
  double hip_angle_rad = 0;  // q
  double hip_velocity_rad_s = 0;
  double knee_angle_rad = 0;   // psi as simulated
  double wheel_angle_rad = 0;  // wheel relative to the shank
  double wheel_velocity_rad_s = 0;
  Eigen::Vector2d wheel_center_xz_m = Eigen::Vector2d::Zero();  // (x, z) in the leg plane of B
  Eigen::Vector3d wheel_center_world_m = Eigen::Vector3d::Zero();
  double hip_torque_nm = 0;          // drive output torque applied in the last substep
  double hip_drive_speed_rad_s = 0;  // the joint speed the drive computed that torque at
  double wheel_torque_nm = 0;
  double wheel_drive_speed_rad_s = 0;
  double spring_knee_torque_nm = 0;  // applied on the knee joint (positive extends)
  double closure_error_m = 0;
  double slip_speed_m_s = 0;  // horizontal speed of the wheel's lowest point (0 if no contact)
};

// Which parts of the robot touch the floor or an obstacle (ground-truth detail).
struct ContactSet {
  bool body = false;  // the body box
  std::array<bool, 2> thigh{}, shank{}, coupler{}, wheel{};
  bool obstacle = false;  // some part touches a world obstacle (a box, wall, step or slope)
  bool legs() const {
    return thigh[0] || thigh[1] || shank[0] || shank[1] || coupler[0] || coupler[1];
  }
};

class SimCoreTestAccess;

class SimCore {
 public:
  // Throws std::invalid_argument for an inconsistent set-up (e.g. an initial height outside the
  // leg's reach). `seed` drives every noise source.
  SimCore(const model::RobotParams& robot, const SimConfig& sim, const WorldConfig& world,
          const InitialState& initial, std::uint64_t seed);
  ~SimCore();
  SimCore(const SimCore&) = delete;
  SimCore& operator=(const SimCore&) = delete;

  // One control period with `cmd` (subject to command drop/delay disturbances). Does not
  // allocate; non-finite command fields are treated as zero torque.
  void step(const data::ActuatorTargets& cmd) noexcept;

  std::int64_t time_ns() const noexcept;  // sim time of the current samples
  std::uint64_t step_count() const noexcept;

  // The samples of the current step (stamp = time_ns()). A sensor under a dropout disturbance
  // still has a sample here; sensor_available() says whether the driver would publish it.
  const data::Imu& imu() const noexcept;
  const data::WheelState& wheel_state() const noexcept;
  const data::HipState& hip_state() const noexcept;
  const data::Tof& tof() const noexcept;
  bool tof_due() const noexcept;  // a new ToF sample was taken at this step (sensor rate)
  bool sensor_available(data::Sensor sensor) const noexcept;
  const data::GroundTruth& ground_truth() const noexcept;
  // The command the drives executed in the last step (after command drop/delay faults).
  const data::ActuatorTargets& applied_command() const noexcept;

  // Queues a disturbance (kinds of sim.idl) to apply at its start_ns. Returns false (and
  // ignores it) if it is malformed or the queue (64 entries) is full. Expired entries free their
  // slot. Impulses are applied as a force over the first physics substep at or after start_ns.
  bool apply_disturbance(const data::Disturbance& d) noexcept;

  // False once any body or joint state is not finite (the physics has failed): the caller
  // should stop and report rather than publish.
  bool state_finite() const noexcept;

  // FNV-1a 64 hash of the full dynamic state (base pose and twist, joint positions and
  // velocities, sensor biases, time) for determinism checks.
  std::uint64_t state_hash() const noexcept;

  // ---- tools and tests
  LegDebug leg(int side) const noexcept;
  const ContactSet& contacts() const noexcept;  // at the current step
  const model::LegKinematics& kinematics() const noexcept;
  const model::RobotParams& robot() const noexcept;
  const SimConfig& config() const noexcept;
  // Total mass of the simulated multibody (kg), payload included, and its centre of mass (W).
  double total_mass() const noexcept;
  Eigen::Vector3d center_of_mass() const noexcept;

 private:
  // Test rigs and benchmarks reach inside through this (src/sim_core_test_access.hpp, not part of
  // this interface).
  friend class SimCoreTestAccess;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ascento::sim
