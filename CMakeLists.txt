cmake_minimum_required(VERSION 3.22)
project(ascento VERSION 0.1.0 LANGUAGES C CXX)

# The software stack of the Ascento two-wheeled jumping robot: IDL messages over Fast DDS,
# components (pure core + node), hardware drivers, the Bullet simulator and the launcher.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(ASCENTO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ASCENTO_TSAN "Build with ThreadSanitizer (scripts/sanitize.sh tsan)" OFF)
option(ASCENTO_FUZZ "Build the fuzz targets (test/fuzz) with libFuzzer, ASan and UBSan (clang)" OFF)
option(ASCENTO_BUILD_TESTS "Build the tests" ON)
option(ASCENTO_BUILD_BENCHMARKS "Build the benchmarks under test/bench" ON)
option(ASCENTO_BUILD_HARDWARE "Build the hardware drivers" ON)
option(ASCENTO_BUILD_SIM "Build the Bullet simulator" ON)
option(ASCENTO_BUILD_GUI "Build the operator GUI clients" OFF)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(ASCENTO_CONFIG_DIR ${CMAKE_SOURCE_DIR}/config)

# Designated initializers that leave members at their defaults are intended, not a slip.
add_compile_options(-Wall -Wextra -Wno-missing-field-initializers)
if(ASCENTO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(ASCENTO_TSAN)
  if(ASCENTO_SANITIZE OR ASCENTO_FUZZ)
    message(FATAL_ERROR "ASCENTO_TSAN cannot be combined with ASCENTO_SANITIZE or ASCENTO_FUZZ")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(ASCENTO_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "ASCENTO_FUZZ needs clang (libFuzzer): scripts/fuzz.sh configures it")
  endif()
  # Every library the targets link is instrumented for coverage, so the fuzzer sees inside it.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# What the sanitizer runs report, and what they do not (test/sanitizers/README.md gives the
# reason for each exception): Fast DDS 2.9.1 frees every RTPSReader through a base pointer with a
# size its sized delete does not match (new_delete_type_mismatch, inside the library).
set(ASCENTO_ASAN_OPTIONS "new_delete_type_mismatch=0:detect_leaks=1:halt_on_error=1")
set(ASCENTO_UBSAN_OPTIONS "print_stacktrace=1:halt_on_error=1")
set(ASCENTO_TSAN_OPTIONS
    "suppressions=${CMAKE_SOURCE_DIR}/test/sanitizers/tsan.supp:halt_on_error=1:second_deadlock_stack=1")

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)
include(AscentoHelpers)

find_package(Threads REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(PkgConfig REQUIRED)

if(ASCENTO_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
endif()
if(ASCENTO_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_custom_target(bench
    COMMAND ${CMAKE_SOURCE_DIR}/test/bench/run_benchmarks.sh ${CMAKE_BINARY_DIR}
    WORKING_DIRECTORY ${CMAKE_BINARY_DIR}
    USES_TERMINAL
    COMMENT "Running every benchmark (one JSON object each)")
endif()

add_subdirectory(idl)
add_subdirectory(components)
if(ASCENTO_BUILD_HARDWARE AND (NOT ASCENTO_ONLY OR "hardware" MATCHES "^(${ASCENTO_ONLY})"))
  add_subdirectory(hardware)
endif()
if(ASCENTO_BUILD_SIM AND EXISTS ${CMAKE_SOURCE_DIR}/sim/CMakeLists.txt
   AND (NOT ASCENTO_ONLY OR "sim" MATCHES "^(${ASCENTO_ONLY})$"))
  add_subdirectory(sim)
endif()
add_subdirectory(orchestration)
add_subdirectory(test)

# Every tracked C++ file matches .clang-format (scripts/check_format.sh --fix formats them).
ascento_add_test(NAME format_check COMMAND ${CMAKE_SOURCE_DIR}/scripts/check_format.sh
                 LABELS style TIMEOUT 300)
# clang-tidy (.clang-tidy) on the sources a change touches (since $TIDY_BASE, default the last
# commit), and over the whole tree as a labelled run (ctest -L tidy: many minutes on 2 cores).
ascento_add_test(NAME tidy_changed COMMAND ${CMAKE_SOURCE_DIR}/scripts/tidy.sh ${CMAKE_BINARY_DIR}
                 LABELS style TIMEOUT 900)
ascento_add_test(NAME tidy_all COMMAND ${CMAKE_SOURCE_DIR}/scripts/tidy.sh --all ${CMAKE_BINARY_DIR}
                 LABELS tidy TIMEOUT 7200)

ascento_check_cores()
