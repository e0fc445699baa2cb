#include "ascento/framework/signals.hpp"

#include <signal.h>

#include <cerrno>

namespace ascento::fw {
namespace {
sigset_t shutdown_set() {
  sigset_t s;
  sigemptyset(&s);
  sigaddset(&s, SIGINT);
  sigaddset(&s, SIGTERM);
  sigaddset(&s, SIGHUP);
  return s;
}
}  // namespace

void block_shutdown_signals() {
  const sigset_t s = shutdown_set();
  pthread_sigmask(SIG_BLOCK, &s, nullptr);
}

int wait_for_shutdown_signal(std::int64_t timeout_ns) {
  const sigset_t s = shutdown_set();
  timespec ts{static_cast<time_t>(timeout_ns / 1'000'000'000),
              static_cast<long>(timeout_ns % 1'000'000'000)};
  const int sig = sigtimedwait(&s, nullptr, &ts);
  if (sig < 0) return 0;  // EAGAIN (timeout) or EINTR
  return sig;
}

}  // namespace ascento::fw
