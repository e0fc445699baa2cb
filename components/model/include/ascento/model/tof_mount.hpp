// Where a time-of-flight sensor sits on the body and where it looks (body frame B: x forward,
// y left, z up, origin at the hip axis centre). The simulator casts its rays from these mounts
// (sim.tof.sensors) and the planner places its readings with them (planner.mapping.sensors).
#pragma once

#include <Eigen/Core>
#include <optional>

#include "ascento/framework/params.hpp"

namespace ascento::model {

struct TofMount {
  Eigen::Vector3d position_body_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction_body = Eigen::Vector3d::UnitX();  // normalised by the loaders

  std::optional<params::Invalid> validate() const {
    if (!(direction_body.norm() > 1e-9))
      return params::Invalid{"direction_body", "must not be zero"};
    return std::nullopt;
  }
};

inline auto describe(params::Tag<TofMount>) {
  using T = TofMount;
  return params::fields(
      params::field("position_body_m", &T::position_body_m, "m", "the sensor in B"),
      params::field("direction_body", &T::direction_body, "",
                    "where it looks, in B (normalised; not zero)"));
}

}  // namespace ascento::model
