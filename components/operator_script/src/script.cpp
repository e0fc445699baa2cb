#include "ascento/operator_script/script.hpp"

namespace ascento::operator_script {

Script load_script(const params::Node& n) {
  Script p;
  p.rate_hz = n.get<double>("rate_hz", p.rate_hz, params::in_range(1, 1000));
  p.end_s = n.get<double>("end_s", 0, params::non_negative());
  p.initial_h_m = n.get<double>("initial_h_m", p.initial_h_m, params::positive());
  p.control = require_name(n, "control", "control", std::optional(data::Control::kTakeOver));
  double last = -1;
  for (const auto& e : n.require_children("timeline")) {
    Entry x;
    x.t_s = e.require<double>("t", params::non_negative());
    if (x.t_s < last) e.fail("t", "the timeline must be sorted by t");
    last = x.t_s;
    if (e.has("enable")) x.enable = e.require<bool>("enable");
    if (e.has("v")) x.v = e.require<double>("v", params::in_range(-5, 5));
    if (e.has("omega")) x.omega = e.require<double>("omega", params::in_range(-5, 5));
    if (e.has("h")) x.h = e.require<double>("h", params::in_range(0.1, 1.0));
    if (e.has("beta")) x.beta = e.require<double>("beta", params::in_range(-1, 1));
    x.request = require_name(e, "request", "request", std::optional(data::Request::kNone));
    if (e.has("on_mode")) x.on_mode = require_name<data::Mode>(e, "on_mode", "robot mode");
    if (e.has("control")) x.control = require_name<data::Control>(e, "control", "control");
    e.reject_unknown_keys();
    p.timeline.push_back(x);
  }
  n.reject_unknown_keys();
  return p;
}

}  // namespace ascento::operator_script
