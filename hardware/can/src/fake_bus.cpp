#include "ascento/hardware/can/fake_bus.hpp"

namespace ascento::hardware::can {

FakeBus::Endpoint& FakeBus::add_endpoint() {
  auto ep = std::make_unique<Endpoint>();
  ep->bus_ = this;
  ep->index_ = static_cast<int>(endpoints_.size());
  endpoints_.push_back(std::move(ep));
  return *endpoints_.back();
}

bool FakeBus::Endpoint::send(const Frame& f) noexcept {
  FakeBus& b = *bus_;
  if (b.state_ == BusState::kBusOff || b.state_ == BusState::kDown) return false;
  b.log_.push_back({index_, b.now_ns_, f});
  if (b.drop_ > 0) {
    --b.drop_;
    return true;  // the sender cannot tell: the frame is lost on the wire
  }
  for (auto& ep : b.endpoints_) {
    if (ep.get() != this) ep->rx_.push_back({f, b.now_ns_});
  }
  return true;
}

bool FakeBus::Endpoint::receive(StampedFrame& out) noexcept {
  if (rx_.empty()) return false;
  out = rx_.front();
  rx_.pop_front();
  return true;
}

}  // namespace ascento::hardware::can
