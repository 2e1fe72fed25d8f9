cmake_minimum_required(VERSION 3.25)
project(Ejecta VERSION 0.1.0 LANGUAGES C CXX DESCRIPTION "Explicit hybrid FEM-SPH code for buried-charge loading")

include(FeatureSummary)
include(CMakeDependentOption)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(EJECTA_ENABLE_OPENMP "Build the OpenMP backend" ON)
option(EJECTA_ENABLE_MPI "Build with MPI (distributed runs; detected, off when missing)" ON)
option(EJECTA_ENABLE_FFTW "Use FFTW where available" ON)
option(EJECTA_ENABLE_TESTS "Build the GoogleTest suites" ON)
option(EJECTA_ENABLE_PERF "Build the Google Benchmark suites" ON)
option(EJECTA_ENABLE_CUDA_GUARD "Compile kernels/ as CUDA device code with nvcc (compile only)" ON)
option(EJECTA_WERROR "Treat warnings as errors" OFF)
option(EJECTA_NATIVE "Tune for the build machine (-march=native)" OFF)
option(EJECTA_FUZZ "Build the libFuzzer deck target (clang; preset fuzz)" OFF)
option(EJECTA_CHECK_MEMORY_SPACES
       "Device arrays in a space host code may not index (the memory-space discipline check)" OFF)

add_feature_info(OpenMP EJECTA_ENABLE_OPENMP "OpenMP backend")
add_feature_info(Tests EJECTA_ENABLE_TESTS "GoogleTest suites (ctest)")
add_feature_info(Perf EJECTA_ENABLE_PERF "Google Benchmark suites (perf/)")

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
set_package_properties(Eigen3 PROPERTIES TYPE REQUIRED PURPOSE "host-side geometry and test references")
set_package_properties(tomlplusplus PROPERTIES TYPE REQUIRED PURPOSE "TOML deck reader")
set_package_properties(CLI11 PROPERTIES TYPE REQUIRED PURPOSE "command line")
set_package_properties(nlohmann_json PROPERTIES TYPE REQUIRED PURPOSE "summary.json")

# HDF5 (serial C library): field output (XDMF/HDF5) and restart files.
find_package(HDF5 REQUIRED COMPONENTS C)
set_package_properties(HDF5 PROPERTIES TYPE REQUIRED PURPOSE "field output and restart (XDMF/HDF5)")

if(EJECTA_ENABLE_OPENMP)
  find_package(OpenMP REQUIRED COMPONENTS CXX)
endif()

if(EJECTA_ENABLE_MPI)
  find_package(MPI QUIET COMPONENTS CXX)
  if(NOT MPI_FOUND)
    message(STATUS "MPI not found: EJECTA_ENABLE_MPI switched off")
    set(EJECTA_ENABLE_MPI OFF CACHE BOOL "" FORCE)
  endif()
endif()
add_feature_info(MPI EJECTA_ENABLE_MPI "distributed-memory runs (MPI)")

if(EJECTA_ENABLE_FFTW)
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(FFTW3 QUIET IMPORTED_TARGET fftw3)
  endif()
  if(NOT FFTW3_FOUND)
    message(STATUS "FFTW not found: EJECTA_ENABLE_FFTW switched off")
    set(EJECTA_ENABLE_FFTW OFF CACHE BOOL "" FORCE)
  endif()
endif()
add_feature_info(FFTW EJECTA_ENABLE_FFTW "spectral diagnostics (FFTW)")

# Version at configure time; the commit at every build (cmake/commit.cmake, target
# ejecta_commit, which the library depends on), so it never goes stale.
configure_file(cmake/version.hpp.in ${CMAKE_BINARY_DIR}/generated/ejecta_version.hpp @ONLY)
add_custom_target(ejecta_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
          -DOUT=${CMAKE_BINARY_DIR}/generated/ejecta_commit.hpp -P ${CMAKE_SOURCE_DIR}/cmake/commit.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/ejecta_commit.hpp
  COMMENT "" VERBATIM)

# Compiler warnings shared by all project targets.
add_library(ejecta_warnings INTERFACE)
target_compile_options(ejecta_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                       -Wno-sign-conversion $<$<BOOL:${EJECTA_WERROR}>:-Werror>)
# errno is never read after sqrt/pow/log: let the compiler use the instructions directly.
# (Results are unchanged: no value-changing floating-point option is used anywhere.)
target_compile_options(ejecta_warnings INTERFACE -fno-math-errno)
if(EJECTA_NATIVE)
  target_compile_options(ejecta_warnings INTERFACE -march=native)
elseif(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  # The element pass in AVX-512 / AVX2 / baseline copies chosen at load time (EJ_ISA_CLONES,
  # D-83). No fused multiply-add contraction, so that every copy gives the baseline's bits (the
  # baseline x86-64 has no FMA instruction: nothing else changes).
  target_compile_definitions(ejecta_warnings INTERFACE EJECTA_ISA_CLONES=1)
  target_compile_options(ejecta_warnings INTERFACE -ffp-contract=off)
endif()

add_subdirectory(backends)
add_subdirectory(kernels)
add_subdirectory(core)

if(EJECTA_ENABLE_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(EJECTA_ENABLE_PERF)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(perf)
  else()
    message(STATUS "Google Benchmark not found: perf/ not built")
  endif()
endif()

feature_summary(WHAT ENABLED_FEATURES DISABLED_FEATURES PACKAGES_FOUND PACKAGES_NOT_FOUND)
