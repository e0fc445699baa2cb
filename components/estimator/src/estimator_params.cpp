#include "ascento/estimator/estimator_params.hpp"

namespace ascento::estimator {

EstimatorParams load_estimator_params(const params::Node& section) {
  return params::load<EstimatorParams>(section);
}

}  // namespace ascento::estimator
