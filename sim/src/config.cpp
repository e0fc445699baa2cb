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

}  // namespace

bool ModelErrorConfig::neutral() const noexcept {
  const auto zero = [](const std::array<double, 3>& a) {
    return a[0] == 0 && a[1] == 0 && a[2] == 0;
  };
  return body_mass_scale == 1 && body_inertia_scale == 1 && zero(body_com_offset_m) &&
         friction_scale == 1 && sensor_noise_scale == 1 && actuator_delay_steps == 0 &&
         zero(gyro_bias_rad_s) && zero(accel_bias_m_s2);
}

model::RobotParams with_model_error(model::RobotParams r, const ModelErrorConfig& e) {
  // The whole robot's mass follows the body's: robot.yaml's parts add up to it.
  const double added = (e.body_mass_scale - 1) * r.body_mass_kg;
  r.body_mass_kg *= e.body_mass_scale;
  r.total_mass_kg += added;
  r.body_inertia_kg_m2 *= e.body_inertia_scale;
  for (int i = 0; i < 3; ++i) r.body_com_m[i] += e.body_com_offset_m[i];
  r.wheel_friction_coefficient *= e.friction_scale;
  return r;
}

SimConfig SimConfig::with_model_error() const {
  SimConfig c = *this;
  const double k = model_error.sensor_noise_scale;
  c.imu.gyro_noise_std_rad_s *= k;
  c.imu.accel_noise_std_m_s2 *= k;
  c.wheel_encoder.torque_noise_std_nm *= k;
  c.hip_sensor.velocity_noise_std_rad_s *= k;
  c.hip_sensor.torque_noise_std_nm *= k;
  c.tof.noise_std_m *= k;
  c.geometry.body_friction *= model_error.friction_scale;
  return c;
}

std::optional<params::Invalid> SimConfig::validate() const {
  const double ratio = physics_rate_hz / control_rate_hz;
  if (ratio < 1 || std::abs(ratio - std::round(ratio)) > 1e-9) {
    return params::Invalid{"physics_rate_hz", "must be an integer multiple of control_rate_hz"};
  }
  const double r = control_rate_hz / tof.rate_hz;
  if (r < 1 || std::abs(r - std::round(r)) > 1e-9) {
    return params::Invalid{"tof.rate_hz", "must divide control_rate_hz"};
  }
  return std::nullopt;
}

SimConfig load_sim_config(const Node& sim) {
  SimConfig c = params::load<SimConfig>(sim);
  for (TofSensorConfig& s : c.tof.sensors) s.direction_body.normalize();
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
