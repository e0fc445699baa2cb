#include "ascento/teleop/pad_timeline.hpp"

#include <array>

namespace ascento::teleop {
namespace {

constexpr std::array<PadAxis, 6> kAxes{PadAxis::kLeftX,       PadAxis::kLeftY,
                                       PadAxis::kRightX,      PadAxis::kRightY,
                                       PadAxis::kLeftTrigger, PadAxis::kRightTrigger};

bool is_trigger(PadAxis a) { return a == PadAxis::kLeftTrigger || a == PadAxis::kRightTrigger; }

PadEvent load_event(const params::Node& e) {
  PadEvent ev;
  ev.t_s = e.require<double>("t", params::non_negative());
  const params::Node buttons = e.child("buttons");
  for (const std::string& name : buttons.keys()) {
    if (!is_pad_button(name)) {
      std::string names;
      for (std::string_view n : kPadButtonNames)
        names += (names.empty() ? "" : ", ") + std::string(n);
      buttons.fail(name, "unknown game controller button (SDL names: " + names + ")");
    }
    ev.buttons.emplace_back(name, buttons.require<bool>(name));
  }
  const params::Node axes = e.child("axes");
  for (const std::string& name : axes.keys()) {
    bool known = false;
    for (PadAxis a : kAxes) {
      if (name_of(a) != name) continue;
      known = true;
      const double lo = is_trigger(a) ? 0.0 : -1.0;
      ev.axes.emplace_back(a, axes.require<double>(name, params::in_range(lo, 1.0)));
    }
    if (!known) {
      std::string names;
      for (PadAxis a : kAxes) names += (names.empty() ? "" : ", ") + std::string(name_of(a));
      axes.fail(name, "unknown game controller axis (SDL names: " + names + ")");
    }
  }
  ev.detach = e.get<bool>("detach", false);
  ev.attach = e.get<bool>("attach", false);
  if (ev.detach && ev.attach) e.fail("attach", "an entry either detaches or attaches");
  ev.quit = e.get<bool>("quit", false);
  e.reject_unknown_keys();
  return ev;
}

}  // namespace

PadTimeline load_pad_timeline(const std::string& file) {
  const params::Tree tree = params::Tree::load({file});
  const params::Node n = tree.section("virtual_gamepad");
  PadTimeline t;
  t.name = n.get<std::string>("name", t.name);
  if (t.name.empty()) n.fail("name", "must not be empty");
  double last = 0;
  for (const params::Node& e : n.require_children("timeline")) {
    PadEvent ev = load_event(e);
    if (ev.t_s < last) e.fail("t", "the timeline must be sorted by t");
    last = ev.t_s;
    t.events.push_back(std::move(ev));
  }
  n.reject_unknown_keys();
  return t;
}

std::span<const PadEvent> PadTimelinePlayer::due(double t_s) {
  const std::size_t first = next_;
  while (next_ < timeline_.events.size() && timeline_.events[next_].t_s <= t_s) ++next_;
  return {timeline_.events.data() + first, next_ - first};
}

}  // namespace ascento::teleop
