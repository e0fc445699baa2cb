// ascento_model_budget: prints the jump and torque budgets of config/robot.yaml as one JSON
// object. Usage: ascento_model_budget [ROBOT_YAML] (default $ASCENTO_CONFIG_DIR/robot.yaml).
#include <cstdio>
#include <cstdlib>
#include <string>

#include "ascento/framework/params.hpp"
#include "ascento/model/budget.hpp"

int main(int argc, char** argv) {
  const char* env = std::getenv("ASCENTO_CONFIG_DIR");
  std::string file = std::string(env ? env : "config") + "/robot.yaml";
  if (argc > 1) file = argv[1];
  try {
    const auto tree = ascento::params::Tree::load({file});
    const auto robot = ascento::model::load_robot_params(tree.section("robot"));
    const auto legs = ascento::model::make_leg_kinematics(robot);
    const auto j = ascento::model::jump_budget(robot, legs);
    std::printf(
        "{\"jump\": {\"hip_work_j\": %.2f, \"spring_energy_j\": %.2f, "
        "\"damping_loss_j\": %.2f, \"potential_gain_j\": %.2f, \"takeoff_kinetic_j\": %.2f, "
        "\"takeoff_speed_m_s\": %.3f, \"liftoff_speed_m_s\": %.3f, "
        "\"com_apex_rise_m\": %.3f, \"extension_time_s\": %.3f, "
        "\"peak_hip_speed_rad_s\": %.2f, \"time_speed_limited_s\": %.3f, "
        "\"retraction_time_s\": %.3f, \"flight_time_to_apex_s\": %.3f, "
        "\"wheel_clearance_m\": %.3f}, \"torque\": [",
        j.hip_work_j, j.spring_energy_j, j.damping_loss_j, j.potential_gain_j, j.takeoff_kinetic_j,
        j.takeoff_speed_m_s, j.liftoff_speed_m_s, j.com_apex_rise_m, j.extension_time_s,
        j.peak_hip_speed_rad_s, j.time_speed_limited_s, j.retraction_time_s,
        j.flight_time_to_apex_s, j.wheel_clearance_m);
    const double hs[] = {robot.height_min_m, 0.5 * (robot.height_min_m + robot.height_max_m),
                         robot.height_max_m};
    for (int i = 0; i < 3; ++i) {
      const auto t = ascento::model::torque_budget(robot, legs, hs[i]);
      std::printf(
          "%s{\"height_m\": %.3f, \"com_height_m\": %.3f, \"static_tilt_limit_deg\": %.2f, "
          "\"max_acceleration_m_s2\": %.2f, \"tilt_at_max_acceleration_deg\": %.2f, "
          "\"hold_torque_per_hip_nm\": %.2f, \"spring_hip_torque_nm\": %.2f, "
          "\"top_speed_m_s\": %.2f}",
          i ? ", " : "", t.height_m, t.com_height_m, t.static_tilt_limit_rad * 57.29578,
          t.max_acceleration_m_s2, t.tilt_at_max_acceleration_rad * 57.29578,
          t.hold_torque_per_hip_nm, t.spring_hip_torque_nm, t.top_speed_m_s);
    }
    std::printf("]}\n");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ascento_model_budget: %s\n", e.what());
    return 1;
  }
  return 0;
}
