#include "ascento/recovery/recovery_config.hpp"

namespace ascento::recovery {

RecoveryConfig load_recovery_config(const params::Node& n, const model::RobotParams& robot) {
  return params::load<RecoveryConfig>(n, robot);
}

}  // namespace ascento::recovery
