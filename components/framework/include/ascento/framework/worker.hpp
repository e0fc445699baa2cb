// A thread a node runs beside its callbacks: a wall-clock watchdog, a bus loop, a file writer.
// Nodes start them with Node::start_worker / Node::start_wall_timer; Node::shutdown() asks every
// worker to stop before on_shutdown() runs and joins them after, so nothing a worker does can
// come after the node's last words (its safe command). A worker can also be stopped on its own,
// in the order a node's shutdown needs (stop()).
#pragma once

#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

namespace ascento::fw {

class Worker {
 public:
  using Body = std::function<void(Worker&)>;

  // Starts `body` on a thread of its own; it should return once stop_requested().
  Worker(std::string name, Body body);
  ~Worker();  // stop()
  Worker(const Worker&) = delete;
  Worker& operator=(const Worker&) = delete;

  const std::string& name() const { return name_; }
  bool stop_requested() const noexcept;
  // Waits `d` of wall time, or less if a stop is requested; false once stopping.
  bool wait_for(std::chrono::nanoseconds d);
  // Asks the body to end (wakes wait_for); does not wait.
  void request_stop();
  // request_stop() and join. Idempotent; must not be called from the worker itself.
  void stop();

 private:
  std::string name_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace ascento::fw
