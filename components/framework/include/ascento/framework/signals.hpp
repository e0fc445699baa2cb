// SIGINT / SIGTERM handling without async handlers: the signals are blocked in every thread
// (before any thread starts, so DDS threads inherit the mask) and the main thread waits for them.
#pragma once

#include <cstdint>

namespace ascento::fw {

// Blocks SIGINT, SIGTERM and SIGHUP in the calling thread; call before any thread exists.
void block_shutdown_signals();
// Waits up to `timeout_ns` for one of them; returns the signal number, or 0 on timeout.
int wait_for_shutdown_signal(std::int64_t timeout_ns);

}  // namespace ascento::fw
