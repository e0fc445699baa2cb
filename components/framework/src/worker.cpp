#include "ascento/framework/worker.hpp"

namespace ascento::fw {

Worker::Worker(std::string name, Body body) : name_(std::move(name)) {
  thread_ = std::thread([this, body = std::move(body)] { body(*this); });
}

Worker::~Worker() { stop(); }

bool Worker::stop_requested() const noexcept {
  std::lock_guard<std::mutex> l(mu_);
  return stop_;
}

bool Worker::wait_for(std::chrono::nanoseconds d) {
  std::unique_lock<std::mutex> l(mu_);
  cv_.wait_for(l, d, [this] { return stop_; });
  return !stop_;
}

void Worker::request_stop() {
  {
    std::lock_guard<std::mutex> l(mu_);
    stop_ = true;
  }
  cv_.notify_all();
}

void Worker::stop() {
  request_stop();
  if (thread_.joinable() && thread_.get_id() != std::this_thread::get_id()) thread_.join();
}

}  // namespace ascento::fw
