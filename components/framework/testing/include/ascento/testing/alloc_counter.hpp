// Heap allocations counted, for tests and benchmarks that show a path does not allocate
// (STYLE 5). Linking the library `ascento_alloc_counter` replaces the global operator new and
// delete of the executable with malloc/free versions that count every allocation, in every
// thread, from the start of the process.
//
//   const long before = ascento::testing::allocations();
//   core.update(input);
//   EXPECT_EQ(ascento::testing::allocations() - before, 0);
#pragma once

namespace ascento::testing {

// Allocations made so far through operator new / new[] (and count_allocation()).
long allocations() noexcept;
// Those the calling thread made (operator new / new[] only). Code that cannot link this
// library asks through the C symbol `ascento_thread_allocations`, declared weak where it is
// used: present only in executables that link the counter (ascento_test_container).
long thread_allocations() noexcept;

// Counts one allocation made elsewhere (a library's own allocator hook, e.g. Bullet's
// btAlignedAllocSetCustom), so one figure covers both.
void count_allocation() noexcept;

}  // namespace ascento::testing

extern "C" long ascento_thread_allocations() noexcept;
