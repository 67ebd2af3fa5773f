cmake_minimum_required(VERSION 3.20)
project(dpm VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

option(DPM_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
# ThreadSanitizer over the OpenMP kernels (scripts/test-tsan): clang, LLVM's
# libomp with its Archer tool, and a Kokkos built with -fsanitize=thread
option(DPM_SANITIZE_THREAD "Build with ThreadSanitizer (clang; see scripts/test-tsan)" OFF)
option(DPM_BUILD_TESTS "Build the Catch2 tests" ON)
option(DPM_BUILD_PERF "Build the benchmarks" ON)
# Code for the CPU of the build machine (-march=native: AVX2/AVX-512 and FMA
# where it has them). Off by default: the binary then runs on any CPU of the
# architecture. Results are bitwise reproducible for a given binary on any
# thread count either way, but differ between a native and a generic build
# (fused multiply-adds round once).
# The scene reader's libFuzzer target (tests/fuzz/, clang only): builds
# fuzz_scene beside the rest; build only it with --target fuzz_scene.
option(DPM_FUZZ "Build the libFuzzer target of the scene reader (clang)" OFF)
option(DPM_NATIVE "Optimise for the build machine's CPU (-march=native)" OFF)
set(DPM_REQUIRE_BACKEND "" CACHE STRING "Kokkos backend the preset needs (OPENMP, CUDA, or empty)")

find_package(Kokkos REQUIRED)
if(DPM_REQUIRE_BACKEND)
  if(NOT "${Kokkos_DEVICES}" MATCHES "${DPM_REQUIRE_BACKEND}")
    message(FATAL_ERROR
      "dpm: this preset needs a Kokkos with the ${DPM_REQUIRE_BACKEND} backend, but the Kokkos "
      "found at ${Kokkos_DIR} has devices '${Kokkos_DEVICES}'. Run scripts/setup (it builds "
      "Kokkos 3.4.01 with OpenMP into .cache/kokkos) or point Kokkos_ROOT at a suitable Kokkos.")
  endif()
endif()
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)

# git hash of the build, refreshed at every build (cmake/git_hash.cmake)
set(DPM_GENERATED ${CMAKE_BINARY_DIR}/generated)
add_custom_target(dpm_git_hash
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${DPM_GENERATED}/dpm_git_hash.hpp
          -P ${CMAKE_SOURCE_DIR}/cmake/git_hash.cmake
  BYPRODUCTS ${DPM_GENERATED}/dpm_git_hash.hpp)

set(DPM_WARNINGS -Wall -Wextra)
if(DPM_NATIVE)
  add_compile_options(-march=native)
endif()
if(DPM_SANITIZE)
  # -O1 (after the build type's -O0): what AddressSanitizer recommends; the
  # Kokkos abstractions are not inlined at -O0, and the suite then takes
  # hours. -g1 (after the build type's -g): line tables only, which is what
  # the sanitizers' reports need for file and line; the full debug
  # information took 40 % of the compile time.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -O1 -g1)
  add_link_options(-fsanitize=address,undefined)
endif()
if(DPM_SANITIZE_THREAD)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "dpm: DPM_SANITIZE_THREAD needs clang with LLVM's libomp (scripts/test-tsan)")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

add_subdirectory(core)
if(DPM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DPM_BUILD_PERF)
  add_subdirectory(perf)
endif()
if(DPM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
