// The floating-point members of an actuator command by their paths ("hip_kd_nm_s_rad[1]"),
// walked from the IDL's field list, so a member added to the IDL is covered by the drivers'
// refusal tests without a line there.
#pragma once

#include <gtest/gtest.h>

#include <cstddef>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "ascento/data/actuator.hpp"

namespace ascento::hardware::testing {

template <class F>
void for_each_double(data::ActuatorTargets& t, F&& f) {
  data::for_each_field(t, [&](const data::FieldInfo& info, auto& m) {
    using M = std::remove_cvref_t<decltype(m)>;
    if constexpr (std::is_floating_point_v<M>) {
      f(std::string(info.name), m);
    } else if constexpr (data::is_std_array_v<M>) {
      if constexpr (std::is_floating_point_v<typename M::value_type>) {
        for (std::size_t i = 0; i < m.size(); ++i) {
          f(std::string(info.name) + "[" + std::to_string(i) + "]", m[i]);
        }
      }
    }
  });
}

inline void set_member(data::ActuatorTargets& t, const std::string& path, double value) {
  int found = 0;
  for_each_double(t, [&](const std::string& p, double& x) {
    if (p == path) x = value, ++found;
  });
  ASSERT_EQ(found, 1) << path;
}

// Every floating-point member's path, in the IDL's order.
inline std::vector<std::string> member_paths() {
  std::vector<std::string> paths;
  data::ActuatorTargets probe;
  for_each_double(probe, [&](const std::string& p, double&) { paths.push_back(p); });
  return paths;
}

// The values no member may take, by name.
inline constexpr std::pair<const char*, double> kNonFinite[] = {
    {"nan", std::numeric_limits<double>::quiet_NaN()},
    {"plus_inf", std::numeric_limits<double>::infinity()},
    {"minus_inf", -std::numeric_limits<double>::infinity()}};

}  // namespace ascento::hardware::testing
