// Small pieces the four driver nodes share: rate-limited logging and the section a node reads.
#pragma once

#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <string>

#include "ascento/data/system.hpp"
#include "ascento/framework/node.hpp"
#include "ascento/hardware/supply_monitor.hpp"

namespace ascento::hardware::nodes {

// The hardware.yaml section of a driver node: `default_section` for the default node name, else
// a section named like the node (two drivers of one kind in one deployment).
inline std::string section_of(const std::string& node_name, const char* default_node_name,
                              const char* default_section) {
  return node_name == default_node_name ? std::string(default_section) : node_name;
}

// Logs at most once per `period_ns`, with how many events were folded into the line.
class RateLimitedLog {
 public:
  explicit RateLimitedLog(std::int64_t period_ns = 1'000'000'000) : period_ns_(period_ns) {}
  // Counts an event at `now_ns`; prints "[node] <text> (n since the last report)" when due.
  void event(std::int64_t now_ns, const std::string& node, const char* fmt, ...)
      __attribute__((format(printf, 4, 5))) {
    ++pending_;
    if (printed_ && now_ns - last_ns_ < period_ns_) return;
    char text[256];
    va_list ap;
    va_start(ap, fmt);
    std::vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    std::fprintf(stderr, "[%s] %s (%llu since the last report)\n", node.c_str(), text,
                 static_cast<unsigned long long>(pending_));
    printed_ = true;
    last_ns_ = now_ns;
    pending_ = 0;
  }

 private:
  std::int64_t period_ns_;
  std::int64_t last_ns_ = 0;
  bool printed_ = false;
  std::uint64_t pending_ = 0;
};

// The low-battery sit-down request of a CAN driver into the node's heartbeat (Heartbeat.request,
// which the supervisor acts on), logged once per change.
inline void hold_sit_down(fw::Node& node, bool requested, const char* reason,
                          const SupplyLimits& limits) {
  if (requested) {
    node.set_request(data::NodeRequest::kSitDown, reason);
    std::fprintf(stderr, "[%s] LOW BATTERY: %s: sit-down requested\n", node.name().c_str(), reason);
  } else {
    node.set_request(data::NodeRequest::kNone, "");
    std::fprintf(stderr,
                 "[%s] supply at or above %.1f V for %.1f s on both drives: sit-down request "
                 "withdrawn\n",
                 node.name().c_str(), limits.clear_v, 1e-9 * limits.clear_time_ns);
  }
}

}  // namespace ascento::hardware::nodes
