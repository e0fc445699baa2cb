// The shipped hardware.yaml loads through every driver's loader to the values it sets, unknown
// keys rejected, and a bad value in it is named at its line.
#include <gtest/gtest.h>

#include <ascento/framework/params.hpp>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "ascento/hardware/hips/hip_config.hpp"
#include "ascento/hardware/hips/hip_driver.hpp"
#include "ascento/hardware/serial/serial_config.hpp"
#include "ascento/hardware/wheels/epos4_config.hpp"
#include "ascento/hardware/wheels/epos4_driver.hpp"

namespace {

using namespace ascento::hardware;

std::string config_file() {
  const char* src = std::getenv("ASCENTO_SOURCE_DIR");
  return std::string(src ? src : ".") + "/hardware/config/hardware.yaml";
}

TEST(HardwareYaml, EverySectionLoads) {
  const auto tree = ascento::params::Tree::load({config_file()});
  const auto w = wheels::load_epos4_config(tree.section("wheels"));
  EXPECT_EQ(w.interface, "can_wheels");
  EXPECT_EQ(w.node_id[1], 2);
  EXPECT_DOUBLE_EQ(w.max_torque_nm, 3.5);
  const auto h = hips::load_hip_config(tree.section("hips"));
  EXPECT_EQ(h.interface, "can_hips");
  EXPECT_NE(h.interface, w.interface);  // the wheel and hip buses are separate
  EXPECT_DOUBLE_EQ(h.max_torque_nm, 40.0);
  EXPECT_EQ(serial::load_imu_config(tree.section("imu")).baud, 1000000);
  EXPECT_EQ(serial::load_tof_config(tree.section("tof")).tof.channel[1], 1);
  // The drivers accept what the loaders produced.
  EXPECT_NO_THROW(wheels::Epos4Driver{w});
  EXPECT_NO_THROW(validate(h));
}

// The robot's wiring fits a sensor at every position of the ToF mount the planner maps with
// (config/planner.yaml mapping.sensors, the simulator's sim.tof.sensors): tof publishes them in
// that order, so the map of the real robot places each reading as the simulated one does.
TEST(HardwareYaml, TofChannelsCoverThePlannersMount) {
  const char* src = std::getenv("ASCENTO_SOURCE_DIR");
  const auto planner =
      ascento::params::Tree::load({std::string(src ? src : ".") + "/config/planner.yaml"});
  const auto mount =
      planner.section("planner").require_child("mapping").require_children("sensors");
  const auto tof =
      serial::load_tof_config(ascento::params::Tree::load({config_file()}).section("tof"));
  ASSERT_LE(mount.size(), tof.tof.channel.size());
  for (std::size_t k = 0; k < tof.tof.channel.size(); ++k) {
    if (k < mount.size()) {
      EXPECT_NE(tof.tof.channel[k], serial::kTofNotFitted) << "mount position " << k;
    } else {
      EXPECT_EQ(tof.tof.channel[k], serial::kTofNotFitted) << "position " << k << " not mounted";
    }
  }
  EXPECT_NO_THROW(serial::MultiflexParser{tof.tof});
}

// The values the file sets, as the drivers get them (milliseconds become nanoseconds).
TEST(HardwareYaml, SectionsLoadToTheFilesValues) {
  constexpr std::int64_t kMs = 1'000'000;
  const auto tree = ascento::params::Tree::load({config_file()});
  const auto w = wheels::load_epos4_config(tree.section("wheels"));
  EXPECT_EQ(w.node_id[0], 1);
  EXPECT_EQ(w.direction[1], -1);
  EXPECT_EQ(w.vendor_id, 0xFBu);
  EXPECT_EQ(w.product_code, 0x65520000u);
  EXPECT_EQ(w.product_code_mask, 0xFFFF0000u);
  EXPECT_DOUBLE_EQ(w.increments_per_rev, 20000.0);
  EXPECT_DOUBLE_EQ(w.supply.low_v, 39.6);
  EXPECT_EQ(w.supply.low_time_ns, 2000 * kMs);
  EXPECT_DOUBLE_EQ(w.supply.clear_v, 45.6);
  EXPECT_EQ(w.supply.clear_time_ns, 5000 * kMs);
  EXPECT_EQ(w.cycle_ns, 1 * kMs);
  EXPECT_EQ(w.command_timeout_ns, 20 * kMs);
  EXPECT_EQ(w.heartbeat_period_ms, 100);
  EXPECT_EQ(w.heartbeat_timeout_ns, 350 * kMs);
  EXPECT_EQ(w.pdo_timeout_ns, 10 * kMs);
  const auto h = hips::load_hip_config(tree.section("hips"));
  EXPECT_EQ(h.actuator_id[1], 2);
  EXPECT_DOUBLE_EQ(h.min_angle_rad, -0.2);
  EXPECT_DOUBLE_EQ(h.max_angle_rad, 2.0);
  EXPECT_DOUBLE_EQ(h.safe_damping_nm_s_rad, 3.0);
  EXPECT_EQ(h.zeroing, hips::ZeroingMethod::kEndStop);
  EXPECT_DOUBLE_EQ(h.endstop_angle_rad, -0.1);
  EXPECT_DOUBLE_EQ(h.search_velocity_rad_s, -0.3);
  EXPECT_DOUBLE_EQ(h.search_torque_nm, 4.0);
  EXPECT_EQ(h.command_timeout_ns, 20 * kMs);
  EXPECT_EQ(h.feedback_timeout_ns, 10 * kMs);
  EXPECT_EQ(h.supply.clear_time_ns, 5000 * kMs);
  const auto imu = serial::load_imu_config(tree.section("imu"));
  EXPECT_EQ(imu.device, "/dev/ascento-imu");
  EXPECT_EQ(imu.calibration.window_samples, 2000);
  EXPECT_DOUBLE_EQ(imu.calibration.reference_pitch_rad, 0.0);
  const auto tof = serial::load_tof_config(tree.section("tof"));
  EXPECT_EQ(tof.device, "/dev/ascento-tof");
  EXPECT_EQ(tof.baud, 115200);
  EXPECT_EQ(tof.tof.channel[0], 0);
  EXPECT_DOUBLE_EQ(tof.tof.min_range_m, 0.05);
  EXPECT_DOUBLE_EQ(tof.tof.max_range_m, 2.0);
}

// One value of the shipped file made bad: the error names the file, the value's line and the key.
struct BadValue {
  const char* section;
  const char* key;
  const char* value;
  const char* reason;
};
class HardwareYamlBadValue : public ::testing::TestWithParam<BadValue> {};

TEST_P(HardwareYamlBadValue, IsNamedAtItsLine) {
  const BadValue& b = GetParam();
  std::ifstream in(config_file());
  std::stringstream text, edited;
  text << in.rdbuf();
  // Replace the key's value inside its section; remember the line.
  int line = 0, at = 0;
  std::string section;
  for (std::string l; std::getline(text, l);) {
    ++line;
    if (!l.empty() && l[0] != ' ' && l[0] != '#') section = l.substr(0, l.find(':'));
    const std::string prefix = std::string("  ") + b.key + ":";
    if (section == b.section && l.rfind(prefix, 0) == 0) {
      l = prefix + " " + b.value;
      at = line;
    }
    edited << l << "\n";
  }
  ASSERT_GT(at, 0) << b.section << "." << b.key << " is not in hardware.yaml";
  const auto tree = ascento::params::Tree::from_string(edited.str(), "hardware.yaml");
  const std::string want =
      "hardware.yaml:" + std::to_string(at) + ": " + b.section + "." + b.key + ": " + b.reason;
  try {
    const auto n = tree.section(b.section);
    const std::string s = b.section;
    if (s == "wheels") wheels::load_epos4_config(n);
    if (s == "hips") hips::load_hip_config(n);
    if (s == "imu") serial::load_imu_config(n);
    if (s == "tof") serial::load_tof_config(n);
    FAIL() << "accepted " << b.value << "; wanted " << want;
  } catch (const ascento::params::ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), want);
  }
}

INSTANTIATE_TEST_SUITE_P(
    EverySection, HardwareYamlBadValue,
    ::testing::Values(
        BadValue{"wheels", "cycle_ms", "0", "must be in [1, 100] (got 0)"},
        BadValue{"wheels", "command_timeout_ms", "0.5", "must be in [1, 1000] (got 0.5)"},
        BadValue{"wheels", "pdo_timeout_ms", "1.5", "must be >= two cycles (2 x cycle_ms = 2 ms)"},
        BadValue{"wheels", "low_voltage_clear_v", "39",
                 "must exceed low_voltage_v (39.60 V): the hysteresis"},
        BadValue{"wheels", "product_code", "0x1FFFFFFFF", "expected an integer, got '0x1FFFFFFFF'"},
        BadValue{"wheels", "node_id", "[1, 1]", "the two nodes must have different ids"},
        BadValue{"hips", "max_angle_rad", "-0.3", "must exceed min_angle_rad"},
        BadValue{"hips", "zeroing", "manual", "must be endstop or offset (got 'manual')"},
        BadValue{"hips", "search_torque_nm", "41", "must be in [0.1, max_torque_nm (40)] (got 41)"},
        BadValue{"hips", "feedback_timeout_ms", "0", "must be in [1, 1000] (got 0)"},
        BadValue{"imu", "baud", "1000001", "not a standard baud rate (got 1000001)"},
        BadValue{"imu", "calibration_samples", "50", "must be in [100, 100000] (got 50)"},
        BadValue{"tof", "channels", "[1, 1, 2, 3, 4, 5, 6, 7]",
                 "board channel 1 is given to sensors 0 and 1"},
        BadValue{"tof", "max_range_m", "0.01", "must exceed min_range_m"}),
    [](const ::testing::TestParamInfo<BadValue>& i) {
      return std::string(i.param.section) + "_" + i.param.key;
    });

TEST(HardwareYaml, OverrideOutOfRangeIsNamed) {
  try {
    const auto tree = ascento::params::Tree::load({config_file()}, {"wheels.max_torque_nm=50"});
    wheels::load_epos4_config(tree.section("wheels"));
    FAIL() << "accepted 50 Nm";
  } catch (const ascento::params::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("wheels.max_torque_nm"), std::string::npos) << e.what();
  }
}

}  // namespace
