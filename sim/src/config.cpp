#include "ascento/sim/config.hpp"

#include <cmath>

namespace ascento::sim {
namespace {

using params::Node;

Eigen::Vector3d vec3(const Node& n, const char* key, const Eigen::Vector3d& def) {
  if (!n.has(key)) {
    (void)n.get<double>(key, 0.0);  // marks the key as known
    return def;
  }
  const auto a = n.require_array<double, 3>(key);
  return {a[0], a[1], a[2]};
}

params::Check<int> positive_int() {
  return [](const int& v) -> std::optional<std::string> {
    if (v > 0) return std::nullopt;
    return "must be > 0 (got " + std::to_string(v) + ")";
  };
}

}  // namespace

SimConfig load_sim_config(const Node& sim) {
  SimConfig c;
  c.control_rate_hz = sim.get<double>("control_rate_hz", 1000.0, params::positive());
  c.physics_rate_hz = sim.get<double>("physics_rate_hz", 4000.0, params::positive());
  const double ratio = c.physics_rate_hz / c.control_rate_hz;
  if (ratio < 1 || std::abs(ratio - std::round(ratio)) > 1e-9) {
    sim.fail("physics_rate_hz", "must be an integer multiple of control_rate_hz");
  }
  c.solver_iterations = sim.get<int>("solver_iterations", 50, params::int_in_range(1, 1000));
  c.linkage_erp = sim.get<double>("linkage_erp", 0.2, params::in_range(0.01, 1.0));
  c.fixed_base = sim.get<bool>("fixed_base", false);
  c.rolling_resistance_smooth_m_s =
      sim.get<double>("rolling_resistance_smooth_m_s", 0.02, params::positive());

  const Node g = sim.child("geometry");
  c.geometry.body_box_size_m = vec3(g, "body_box_size_m", c.geometry.body_box_size_m);
  c.geometry.body_box_center_m = vec3(g, "body_box_center_m", c.geometry.body_box_center_m);
  c.geometry.leg_plane_y_m = g.get<double>("leg_plane_y_m", 0.17, params::positive());
  c.geometry.wheel_width_m = g.get<double>("wheel_width_m", 0.03, params::positive());
  c.geometry.tyre_edge_radius_m = g.get<double>("tyre_edge_radius_m", 0.012, params::positive());
  if (c.geometry.tyre_edge_radius_m > 0.5 * c.geometry.wheel_width_m) {
    g.fail("tyre_edge_radius_m", "must be <= wheel_width_m / 2");
  }
  c.geometry.link_thickness_m = g.get<double>("link_thickness_m", 0.025, params::positive());
  c.geometry.body_friction = g.get<double>("body_friction", 0.6, params::non_negative());
  if (g.has("bumpers")) {
    for (const Node& b : g.require_children("bumpers")) {
      SimGeometry::Box box;
      box.center_m = vec3(b, "center_m", Eigen::Vector3d::Zero());
      box.size_m = vec3(b, "size_m", Eigen::Vector3d::Zero());
      if (!(box.size_m.minCoeff() > 0)) b.fail("size_m", "every edge must be > 0");
      b.reject_unknown_keys();
      c.geometry.bumpers.push_back(box);
    }
    if (c.geometry.bumpers.size() > 8) g.fail("bumpers", "at most 8 bumpers");
  }
  g.reject_unknown_keys();

  const Node hd = sim.child("hip_drive");
  c.hip_drive.position_kp_nm_rad = hd.get<double>("position_kp_nm_rad", 150.0, params::positive());
  c.hip_drive.position_kd_nm_s_rad =
      hd.get<double>("position_kd_nm_s_rad", 3.0, params::non_negative());
  c.hip_drive.torque_time_constant_s =
      hd.get<double>("torque_time_constant_s", 0.0, params::in_range(0.0, 0.05));
  hd.reject_unknown_keys();
  const Node wd = sim.child("wheel_drive");
  c.wheel_drive.torque_time_constant_s =
      wd.get<double>("torque_time_constant_s", 0.0, params::in_range(0.0, 0.05));
  wd.reject_unknown_keys();

  const Node imu = sim.require_child("imu");
  c.imu.position_body_m = vec3(imu, "position_body_m", Eigen::Vector3d::Zero());
  c.imu.gyro_noise_std_rad_s = imu.require<double>("gyro_noise_std_rad_s", params::non_negative());
  c.imu.gyro_bias_std_rad_s = imu.require<double>("gyro_bias_std_rad_s", params::non_negative());
  c.imu.gyro_bias_walk_rad_s_sqrt_s =
      imu.require<double>("gyro_bias_walk_rad_s_sqrt_s", params::non_negative());
  c.imu.accel_noise_std_m_s2 = imu.require<double>("accel_noise_std_m_s2", params::non_negative());
  c.imu.accel_bias_std_m_s2 = imu.require<double>("accel_bias_std_m_s2", params::non_negative());
  c.imu.accel_bias_walk_m_s2_sqrt_s =
      imu.require<double>("accel_bias_walk_m_s2_sqrt_s", params::non_negative());
  c.imu.gyro_range_rad_s = imu.require<double>("gyro_range_rad_s", params::positive());
  c.imu.accel_range_m_s2 = imu.require<double>("accel_range_m_s2", params::positive());
  c.imu.temperature_c = imu.get<double>("temperature_c", 25.0);
  imu.reject_unknown_keys();

  const Node we = sim.require_child("wheel_encoder");
  c.wheel_encoder.counts_per_rev = we.require<int>("counts_per_rev", positive_int());
  c.wheel_encoder.velocity_window_steps =
      we.get<int>("velocity_window_steps", 1, params::int_in_range(1, 64));
  c.wheel_encoder.torque_noise_std_nm =
      we.get<double>("torque_noise_std_nm", 0.0, params::non_negative());
  c.wheel_encoder.bus_voltage_v = we.get<double>("bus_voltage_v", 44.4, params::positive());
  we.reject_unknown_keys();

  const Node hs = sim.require_child("hip_sensor");
  c.hip_sensor.counts_per_rev = hs.require<int>("counts_per_rev", positive_int());
  c.hip_sensor.velocity_noise_std_rad_s =
      hs.get<double>("velocity_noise_std_rad_s", 0.0, params::non_negative());
  c.hip_sensor.torque_noise_std_nm =
      hs.get<double>("torque_noise_std_nm", 0.0, params::non_negative());
  c.hip_sensor.temperature_c = hs.get<double>("temperature_c", 35.0);
  hs.reject_unknown_keys();

  const Node tof = sim.require_child("tof");
  c.tof.rate_hz = tof.require<double>("rate_hz", params::positive());
  {
    const double r = c.control_rate_hz / c.tof.rate_hz;
    if (r < 1 || std::abs(r - std::round(r)) > 1e-9) {
      tof.fail("rate_hz", "must divide control_rate_hz");
    }
  }
  c.tof.min_range_m = tof.require<double>("min_range_m", params::non_negative());
  c.tof.max_range_m = tof.require<double>("max_range_m", params::positive());
  if (c.tof.max_range_m <= c.tof.min_range_m) tof.fail("max_range_m", "must be > min_range_m");
  c.tof.noise_std_m = tof.get<double>("noise_std_m", 0.0, params::non_negative());
  for (const Node& s : tof.require_children("sensors")) {
    TofSensorConfig sc;
    sc.position_body_m = vec3(s, "position_body_m", Eigen::Vector3d::Zero());
    sc.direction_body = vec3(s, "direction_body", Eigen::Vector3d::UnitX());
    if (!(sc.direction_body.norm() > 1e-9)) s.fail("direction_body", "must not be zero");
    sc.direction_body.normalize();
    s.reject_unknown_keys();
    c.tof.sensors.push_back(sc);
  }
  if (c.tof.sensors.size() > 8) tof.fail("sensors", "at most 8 sensors");
  tof.reject_unknown_keys();
  sim.reject_unknown_keys();
  return c;
}

WorldConfig load_world_config(const Node& world) {
  WorldConfig w;
  w.name = world.get<std::string>("name", "unnamed");
  w.ground_friction = world.get<double>("ground_friction", 1.0, params::non_negative());
  if (world.has("obstacles")) {
    for (const Node& o : world.require_children("obstacles")) {
      Obstacle ob;
      const std::string type = o.require<std::string>("type");
      ob.friction = o.get<double>("friction", w.ground_friction, params::non_negative());
      if (type == "box") {
        ob.kind = ObstacleKind::kBox;
        ob.center_m = vec3(o, "center_m", Eigen::Vector3d::Zero());
        ob.size_m = vec3(o, "size_m", Eigen::Vector3d::Ones());
        ob.yaw_rad = o.get<double>("yaw_rad", 0.0);
      } else if (type == "step") {
        // A raised floor from x_m onwards (perpendicular to W x unless yawed).
        ob.kind = ObstacleKind::kStep;
        const double x = o.require<double>("x_m");
        const double height = o.require<double>("height_m", params::positive());
        const double depth = o.get<double>("depth_m", 5.0, params::positive());
        const double width = o.get<double>("width_m", 10.0, params::positive());
        const double y = o.get<double>("y_m", 0.0);
        ob.size_m = {depth, width, height};
        ob.center_m = {x + depth / 2, y, height / 2};
      } else if (type == "wall") {
        ob.kind = ObstacleKind::kWall;
        const auto xy = o.require_array<double, 2>("position_m");  // centre of the wall's base
        const double length = o.require<double>("length_m", params::positive());
        const double height = o.require<double>("height_m", params::positive());
        const double thick = o.get<double>("thickness_m", 0.1, params::positive());
        ob.yaw_rad = o.get<double>("yaw_rad", 0.0);  // 0: the wall runs along W y
        ob.size_m = {thick, length, height};
        ob.center_m = {xy[0], xy[1], height / 2};
      } else if (type == "slope") {
        // A ramp rising along +x from ground level at x_m, angle_rad, over length_m (along the
        // incline), as a tilted slab whose top surface passes through (x_m, 0).
        ob.kind = ObstacleKind::kSlope;
        const double x = o.require<double>("x_m");
        const double angle = o.require<double>("angle_rad", params::in_range(0.0, 0.8));
        const double length = o.require<double>("length_m", params::positive());
        const double width = o.get<double>("width_m", 10.0, params::positive());
        const double thick = 0.2;
        ob.pitch_rad = -angle;  // rotation about +y by -angle tilts +x upwards
        ob.size_m = {length, width, thick};
        // Centre of the top surface, then down by half the thickness along the slab normal.
        const Eigen::Vector3d top_mid(x + 0.5 * length * std::cos(angle), 0.0,
                                      0.5 * length * std::sin(angle));
        const Eigen::Vector3d normal(-std::sin(angle), 0.0, std::cos(angle));
        ob.center_m = top_mid - 0.5 * thick * normal;
      } else {
        o.fail("type", "must be one of box, step, wall, slope (got '" + type + "')");
      }
      o.reject_unknown_keys();
      w.obstacles.push_back(ob);
    }
  }
  world.reject_unknown_keys();
  return w;
}

InitialState parse_initial_state(const Node& s, const std::string& name) {
  InitialState st;
  st.name = name;
  const std::string kind = s.require<std::string>("kind");
  if (kind == "standing") {
    st.kind = InitialKind::kStanding;
  } else if (kind == "resting") {
    st.kind = InitialKind::kResting;
  } else if (kind == "free") {
    st.kind = InitialKind::kFree;
  } else {
    s.fail("kind", "must be standing, resting or free (got '" + kind + "')");
  }
  st.height_m = s.get<double>("height_m", 0.45, params::positive());
  st.has_hip_angle = s.has("hip_angle_rad");
  st.hip_angle_rad = s.get<double>("hip_angle_rad", 0.0);
  if (s.has("position_xy_m")) {
    const auto p = s.require_array<double, 2>("position_xy_m");
    st.position_xy_m = {p[0], p[1]};
  }
  st.yaw_rad = s.get<double>("yaw_rad", 0.0);
  st.pitch_rad = s.get<double>("pitch_rad", 0.0, params::in_range(-3.2, 3.2));
  st.roll_rad = s.get<double>("roll_rad", 0.0, params::in_range(-3.2, 3.2));
  st.velocity_m_s = s.get<double>("velocity_m_s", 0.0);
  st.drop_height_m = s.get<double>("drop_height_m", 0.0, params::non_negative());
  st.settle_s = s.get<double>("settle_s", st.kind == InitialKind::kResting ? 2.0 : 0.0,
                              params::in_range(0.0, 30.0));
  s.reject_unknown_keys();
  return st;
}

InitialState load_initial_state(const Node& states, const std::string& name) {
  if (!states.has(name)) states.fail(name, "no such initial state");
  return parse_initial_state(states.require_child(name), name);
}

}  // namespace ascento::sim
