# Helpers for functional tests: child processes, paths, temporary folders.
add_library(ascento_testing STATIC src/process.cpp)
target_include_directories(ascento_testing PUBLIC include)
target_link_libraries(ascento_testing PUBLIC ascento_process Threads::Threads)
