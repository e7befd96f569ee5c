cmake_minimum_required(VERSION 3.18)
project(shearfarm VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SHEARFARM_NATIVE "Tune for this machine's CPU (-march=native, overrides SHEARFARM_ARCH)" OFF)
# An x86-64 instruction set level for -march, empty for the compiler's default (baseline x86-64).
# x86-64-v3 (AVX2 and FMA: Haswell, Zen and later) vectorises the pair loop four pairs wide (7%
# faster at N = 500), but GCC 12 then reports false -Warray-bounds/-Wmaybe-uninitialized in Eigen's
# AVX code, which SHEARFARM_WERROR turns into errors; hence not the default.
set(SHEARFARM_ARCH "" CACHE STRING "x86-64 instruction set level for -march (e.g. x86-64-v3), empty for the default")
option(SHEARFARM_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(SHEARFARM_WERROR "Treat warnings as errors" OFF)
option(SHEARFARM_TESTS "Build the tests" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(SQLite3 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(PkgConfig REQUIRED)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)

add_library(shearfarm_warnings INTERFACE)
target_compile_options(shearfarm_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wno-unused-parameter)
if(SHEARFARM_WERROR)
  target_compile_options(shearfarm_warnings INTERFACE -Werror)
endif()
if(SHEARFARM_NATIVE)
  add_compile_options(-march=native)
elseif(SHEARFARM_ARCH AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  add_compile_options(-march=${SHEARFARM_ARCH})
endif()
# No fused multiply-adds by contraction: every operation rounds as written, so that the explicit
# integrator gives the same bits whatever the instruction set (FMA available or not). (Eigen's
# dynamic-size reductions, as in the implicit solve, still sum in packet-wide order.)
add_compile_options(-ffp-contract=off)
if(SHEARFARM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# Build provenance recorded with every sweep.
execute_process(COMMAND git rev-parse --short HEAD WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
  OUTPUT_VARIABLE SHEARFARM_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT SHEARFARM_GIT_COMMIT)
  set(SHEARFARM_GIT_COMMIT "unknown")
endif()
string(TOUPPER "${CMAKE_BUILD_TYPE}" _bt)
set(SHEARFARM_BUILD_FLAGS "${CMAKE_BUILD_TYPE} ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_bt}} native=${SHEARFARM_NATIVE} arch=${SHEARFARM_ARCH} sanitize=${SHEARFARM_SANITIZE}")

add_subdirectory(engine)
add_subdirectory(sweep)
add_subdirectory(app)

if(SHEARFARM_TESTS)
  enable_testing()
  add_subdirectory(tests)
  add_subdirectory(bench)
endif()
