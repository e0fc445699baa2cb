# Helpers for functional tests: child processes, paths, temporary folders.
add_library(ascento_testing STATIC src/process.cpp)
target_include_directories(ascento_testing PUBLIC include)
target_link_libraries(ascento_testing PUBLIC ascento_process Threads::Threads)

# Counted heap allocations: replaces the global operator new of the executable that links it
# (an object library, so the replacement is always linked in).
add_library(ascento_alloc_counter OBJECT src/alloc_counter.cpp)
target_include_directories(ascento_alloc_counter PUBLIC include)
