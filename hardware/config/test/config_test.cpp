// The shipped hardware.yaml loads through every driver's loader, unknown keys rejected.
#include <gtest/gtest.h>

#include <ascento/framework/params.hpp>
#include <cstdlib>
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
}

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
