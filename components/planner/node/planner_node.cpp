// The planner node: binds the navigator core to its topics.
//
// In:  state_estimate (drives the loop; the core runs every 1/rate_hz of stamps), tof (mapping
//      and the stop), robot_mode (who holds control, the mode), goal.
// Out: operator_command (while it drives a goal: one more command source under the
//      supervisor's one-in-control rule), path, navigation_status, map (tiles), and
//      maneuver_status (MANEUVER_NAVIGATE: refusals and results).
// Parameters: `planner:` (config/planner.yaml; components/planner/README.md), `robot:`.
// The map file named by planner.map.file is loaded before the node starts (a file that does not
// parse stops the process with its reason); planner.map.save_file is written at shutdown.
#include <cstdio>
#include <vector>

#include "ascento/framework/controller_node.hpp"
#include "ascento/framework/registry.hpp"
#include "ascento/planner/map_io.hpp"
#include "ascento/planner/navigator.hpp"
#include "ascento/topics.hpp"

namespace ascento::planner {

namespace {

OccupancyGrid start_map(const PlannerConfig& c) {
  if (!c.map_file.empty()) return load_map(c.map_file);
  GridInfo g;
  g.resolution_m = c.resolution_m;
  g.width = static_cast<int>(std::lround(c.map_size_m[0] / c.resolution_m));
  g.height = static_cast<int>(std::lround(c.map_size_m[1] / c.resolution_m));
  g.origin_x_m = c.initial_pose[0] - 0.5 * g.width * c.resolution_m;
  g.origin_y_m = c.initial_pose[1] - 0.5 * g.height * c.resolution_m;
  return OccupancyGrid(g);
}

class PlannerNode final : public fw::Node {
 public:
  struct Params {
    model::RobotParams robot;
    PlannerConfig config;
    std::shared_ptr<OccupancyGrid> map;  // loaded at configuration
  };

  static Params load_params(const params::Tree& tree, const std::string& name) {
    Params p;
    p.robot = model::load_robot_params(tree.section("robot"));
    p.config =
        load_planner_config(tree.section(tree.has_section(name) ? name : "planner"), p.robot);
    p.map = std::make_shared<OccupancyGrid>(start_map(p.config));
    return p;
  }

  PlannerNode(fw::Context& ctx, std::string name, const Params& p)
      : Node(ctx, std::move(name)),
        config_(p.config),
        core_(p.config, p.robot, *p.map, fw::source_id_of(this->name())),
        cmd_pub_(create_publisher(topics::kOperatorCommand)),
        path_pub_(create_publisher(topics::kPath)),
        status_pub_(create_publisher(topics::kNavigationStatus)),
        map_pub_(create_publisher(topics::kMap)),
        event_pub_(create_publisher(topics::kManeuverStatus)) {
    core_.grid().mark_all_dirty();
    dirty_.reserve(static_cast<std::size_t>(core_.grid().tiles_x()) *
                   static_cast<std::size_t>(core_.grid().tiles_y()));
    subscribe(topics::kRobotMode,
              [this](const data::RobotMode& m, const fw::SampleMeta&) { core_.on_mode(m); });
    subscribe(topics::kGoal,
              [this](const data::Goal& g, const fw::SampleMeta&) { core_.on_goal(g); });
    subscribe(topics::kTof, [this](const data::Tof& t, const fw::SampleMeta&) {
      const auto before = core_.mapper_rejected();
      core_.on_tof(t);
      if (core_.mapper_rejected() != before) count_rejected_input();
    });
    subscribe(
        topics::kStateEstimate,
        [this](const data::StateEstimate& e, const fw::SampleMeta&) { step(e); },
        fw::SubscribeOptions::loop_driver());
  }

 protected:
  void on_shutdown() override {
    if (config_.save_file.empty()) return;
    try {
      save_map(core_.grid(), config_.save_file);
      std::fprintf(stderr, "[%s] map saved to %s\n", name().c_str(), config_.save_file.c_str());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "[%s] map not saved: %s\n", name().c_str(), e.what());
    }
  }

 private:
  void step(const data::StateEstimate& e) {
    const NavOutput* out = core_.on_estimate(e);
    if (out == nullptr) return;
    if (out->has_command) {
      cmd_ = out->command;
      cmd_pub_.publish(cmd_);
    }
    for (int i = 0; i < out->events; ++i) {
      event_ = out->event[static_cast<std::size_t>(i)];
      event_pub_.publish(event_);
      log_event(event_);
    }
    if (out->has_status) {
      status_ = out->status;
      status_pub_.publish(status_);
      if (status_.state != logged_state_ || !(status_.detail == logged_detail_.view())) {
        logged_state_ = status_.state;
        logged_detail_ = status_.detail.view();
        const std::string_view st = data::to_string(status_.state);
        const std::string_view d = status_.detail.view();
        std::fprintf(stderr, "[%s] t = %.3f s at (%.2f, %.2f) %.*s: %.*s\n", name().c_str(),
                     static_cast<double>(status_.header.stamp_ns) * 1e-9, status_.x_m, status_.y_m,
                     static_cast<int>(st.size()), st.data(), static_cast<int>(d.size()), d.data());
      }
    }
    if (out->has_path) {
      path_ = out->path;
      path_pub_.publish(path_);
    }
    publish_map(e.header.stamp_ns);
  }

  // Changed tiles at map.publish_hz, and sweep_tiles more in turn, so a late reader has all.
  void publish_map(std::int64_t t_ns) {
    const auto period = static_cast<std::int64_t>(1e9 / config_.map_publish_hz);
    if (next_map_ns_ >= 0 && t_ns < next_map_ns_) return;
    next_map_ns_ = t_ns + period;
    dirty_.clear();
    core_.grid().take_dirty_tiles(dirty_);
    const int total = core_.grid().tiles_x() * core_.grid().tiles_y();
    for (int k = 0; k < config_.sweep_tiles && total > 0; ++k) {
      sweep_ = (sweep_ + 1) % total;
      dirty_.push_back(sweep_);
    }
    for (const int index : dirty_) {
      core_.cut_tile(index, t_ns, tile_);
      map_pub_.publish(tile_);
    }
  }

  void log_event(const data::ManeuverStatus& m) {
    const std::string_view result = data::to_string(m.result);
    const std::string_view detail = m.detail.view();
    std::fprintf(stderr, "[%s] t = %.3f s goal %.0f %.*s: %.*s\n", name().c_str(),
                 static_cast<double>(m.header.stamp_ns) * 1e-9, m.value,
                 static_cast<int>(result.size()), result.data(), static_cast<int>(detail.size()),
                 detail.data());
  }

  PlannerConfig config_;
  Navigator core_;
  fw::Publisher<data::OperatorCommand>& cmd_pub_;
  fw::Publisher<data::Path>& path_pub_;
  fw::Publisher<data::NavigationStatus>& status_pub_;
  fw::Publisher<data::MapTile>& map_pub_;
  fw::Publisher<data::ManeuverStatus>& event_pub_;
  data::OperatorCommand cmd_;
  data::Path path_;
  data::NavigationStatus status_;
  data::MapTile tile_;
  data::ManeuverStatus event_;
  std::vector<int> dirty_;
  data::NavState logged_state_ = data::NavState::kIdle;
  data::BoundedString<96> logged_detail_;
  std::int64_t next_map_ns_ = -1;
  int sweep_ = -1;
};

}  // namespace

ASCENTO_REGISTER_NODE(PlannerNode, "planner",
                      "planner: operator_command, path, map and navigation_status from goal, "
                      "state_estimate, tof and robot_mode");

}  // namespace ascento::planner
