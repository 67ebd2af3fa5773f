# One executable per tests/<group>/test_*.cpp, grouped by what they test:
# laws/ (the pure laws), kernels/ (Kokkos kernels against brute-force
# references and each other), model/ (the parts of core/: gas solver,
# scene parsing, placement, coupling stage, series), physics/ (runs of the
# models against analytic results and the thesis), scenes/ (runs of the dpm
# binary), tools/ (the Python tools); all sharing a Catch2 main that
# initialises Kokkos (support/). Tests that need the dpm binary or the
# Python tools get their paths through compile definitions.
# Catch2's test discovery runs each test executable after it is built; a
# build on a machine without the backend's runtime (a CUDA build on a host
# without a GPU driver) cannot run them, and registers one ctest test per
# executable instead.
option(DPM_DISCOVER_TESTS "register each Catch2 test case with ctest (runs the test executables at build time)" ON)
find_package(Catch2 REQUIRED)
include(Catch)
find_package(Python3 COMPONENTS Interpreter)

add_library(dpm_test_main OBJECT support/test_main.cpp)
target_link_libraries(dpm_test_main PUBLIC Kokkos::kokkos Catch2::Catch2)
# Catch2's own implementation (compiled here, CATCH_CONFIG_RUNNER) is
# neither what the tests time nor what the sanitizers test: unoptimised,
# and without the sanitizers, it compiles in half the time of a Release
# build and a sixth of a sanitizer build (the tests themselves keep the
# build's options)
target_compile_options(dpm_test_main PRIVATE -O0)
if(DPM_SANITIZE)
  target_compile_options(dpm_test_main PRIVATE -fno-sanitize=all)
endif()

# Tests of the host-side code alone (the pure laws, the scene reader and
# its fuzz corpus, placement, the gas solver, the output and restart files)
# and of the particle kernels compiled in the test itself: they link
# dpm_host, not the stepper instances of dpm_core, and do not run the dpm
# binary, so that they build in a fraction of the project's time (the
# sanitizer stage of CI, scripts/test-sanitize --ci; the target
# dpm_host_tests builds them all).
set(DPM_HOST_TESTS test_coupling_laws test_gas_laws test_hard_sphere_law test_soft_sphere_law
    test_fuzz_corpus test_placement test_gas test_output test_restart_file test_series test_kernels test_tracking)
add_custom_target(dpm_host_tests)

file(GLOB DPM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/test_*.cpp)
list(REMOVE_ITEM DPM_TEST_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/support/test_main.cpp)
foreach(src ${DPM_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  # ctest labels: the group (the folder), the executable, and `host` for
  # DPM_HOST_TESTS, so that a subset can be chosen with ctest -L
  # (scripts/test-sanitize)
  get_filename_component(group_dir ${src} DIRECTORY)
  get_filename_component(group ${group_dir} NAME)
  set(labels "${group};${name}")
  if(name IN_LIST DPM_HOST_TESTS)
    list(APPEND labels host)
  endif()
  add_executable(${name} ${src} $<TARGET_OBJECTS:dpm_test_main>)
  if(name IN_LIST DPM_HOST_TESTS)
    target_link_libraries(${name} PRIVATE dpm_host Catch2::Catch2)
    add_dependencies(dpm_host_tests ${name})
  else()
    target_link_libraries(${name} PRIVATE dpm_core Catch2::Catch2)
    add_dependencies(${name} dpm)
  endif()
  target_compile_options(${name} PRIVATE ${DPM_WARNINGS})
  target_compile_definitions(${name} PRIVATE
    DPM_BINARY="$<TARGET_FILE:dpm>"
    DPM_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    DPM_TEST_SCENES="${CMAKE_CURRENT_SOURCE_DIR}/data/scenes"
    DPM_PYTHON="/usr/bin/python3")
  # ctest runs two tests at a time on two cores: one OpenMP thread each, and
  # passive waiting, so that they do not spin against each other. Tests that
  # need two threads ask for them (the kernel tests here, the determinism
  # tests with --threads 2).
  set(threads 1)
  if(name STREQUAL "test_hard_sphere_parallel")
    # parallel processor vs serial reference on the default space with two threads
    set(threads 2)
  endif()
  if(name STREQUAL "test_layouts")
    # the two layouts are two compilations of the same IEEE operations; with
    # floating-point contraction (DPM_NATIVE on an FMA machine) the compiler
    # may fuse them differently in the two (as test_kernels below)
    target_compile_options(${name} PRIVATE -ffp-contract=off)
  endif()
  if(name STREQUAL "test_kernels")
    set(threads 2)
    # The half-list == full-list tests compare two evaluation orders of the
    # same operations bit for bit; that identity holds for IEEE operations,
    # not for fused multiply-adds placed differently in the two paths (a
    # DPM_NATIVE build on an FMA machine), so this test compiles without
    # contraction. The dpm binary itself is tested as built (determinism,
    # verification).
    target_compile_options(${name} PRIVATE -ffp-contract=off)
  endif()
  # the lane form of the pair prediction as the stepper's TUs build it
  # (core/CMakeLists.txt): vectorised sqrt, and no floating-point
  # contraction, under which the lane form and predict_pair are the same
  # IEEE operations (with contraction the compiler may fuse them differently
  # in the two, and the bits then depend on the optimiser)
  if(name STREQUAL "test_hard_sphere_law" AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang"
     AND NOT CMAKE_CXX_COMPILER MATCHES "nvcc_wrapper")
    target_compile_options(${name} PRIVATE -fno-math-errno -ffp-contract=off)
  endif()
  set(env "OMP_PROC_BIND=false;OMP_WAIT_POLICY=passive;OMP_NUM_THREADS=${threads}")
  if(NOT DPM_DISCOVER_TESTS)
    # one ctest test per executable (its Catch2 cases run in one process)
    add_test(NAME ${name} COMMAND ${name})
    set_tests_properties(${name} PROPERTIES ENVIRONMENT "${env}" LABELS "${labels}")
    continue()
  endif()
  # The environment is set on the discovered tests by a script of our own:
  # catch_discover_tests(... PROPERTIES ENVIRONMENT "a;b;c") flattens the
  # list on its way to the discovery script and sets only "a" (the others
  # become bogus property names), so the tests would run with the OpenMP
  # defaults (all cores, active waiting).
  catch_discover_tests(${name})
  set(env_script "${CMAKE_CURRENT_BINARY_DIR}/${name}_environment.cmake")
  file(WRITE "${env_script}"
    "foreach(test IN LISTS ${name}_TESTS)\n"
    "  set_tests_properties(\"\${test}\" PROPERTIES ENVIRONMENT \"${env}\" LABELS \"${labels}\")\n"
    "endforeach()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${env_script}")
endforeach()
