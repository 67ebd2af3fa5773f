# Two libraries. dpm_host: the host-side code that runs no particle
# kernel (the scene reader, placement, the gas solver, the output and
# checkpoint files, the memory estimate and `dpm check`); it is also what
# the scene reader's fuzz target (tests/fuzz/) and the sanitizer stage of
# CI (scripts/test-sanitize --ci) build, without the stepper instances,
# which are most of the build time. dpm_core: the steppers (the Kokkos
# kernels of both particle models and the coupling, instantiated once per
# execution space) and the commands of the dpm binary.
set(DPM_HOST_SOURCES
  scene/scene.cpp scene/parse_scene.cpp scene/table_reader.cpp
  scene/read_run.cpp scene/read_particles.cpp scene/read_collisions.cpp scene/read_contact_models.cpp
  scene/read_effects.cpp scene/read_gas.cpp scene/read_probes.cpp scene/read_statistics.cpp scene/read_tracers.cpp
  placement/placement.cpp placement/rng.cpp placement/separate.cpp placement/initial_state.cpp
  gas/gas_solver.cpp gas/boundaries.cpp gas/momentum.cpp gas/pressure_correction.cpp gas/pressure_system.cpp
  gas/bubbles.cpp
  output/output_file.cpp output/xdmf.cpp output/snapshot_reader.cpp output/hdf5_helpers.cpp
  output/series.cpp output/state_file.cpp output/statistics_output.cpp output/tracer_output.cpp
  steppers/memory_estimate.cpp common/machine_memory.cpp
  app/check.cpp app/thread_count.cpp)
list(TRANSFORM DPM_HOST_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/ OUTPUT_VARIABLE DPM_HOST_SOURCE_PATHS)
set(DPM_HOST_SOURCES ${DPM_HOST_SOURCE_PATHS} PARENT_SCOPE)
add_library(dpm_host ${DPM_HOST_SOURCES})
target_include_directories(dpm_host PUBLIC ${CMAKE_SOURCE_DIR} ${HDF5_INCLUDE_DIRS})
target_link_libraries(dpm_host PUBLIC Kokkos::kokkos Eigen3::Eigen tomlplusplus::tomlplusplus ${HDF5_C_LIBRARIES})
target_compile_options(dpm_host PRIVATE ${DPM_WARNINGS})

add_library(dpm_core
  steppers/simulation.cpp steppers/gas_only.cpp
  steppers/instance_default.cpp steppers/instance_serial.cpp
  steppers/instance_hs_default.cpp steppers/instance_hs_serial.cpp
  app/version.cpp app/info.cpp app/run.cpp app/summary.cpp app/bubble_reports.cpp
  app/flow_balance.cpp)
target_link_libraries(dpm_core PUBLIC dpm_host)
target_compile_options(dpm_core PRIVATE ${DPM_WARNINGS})
# only app/version.cpp needs the version (nvcc_wrapper's host-only path mangles
# quoted definitions, so the TOML files must not get it)
set_source_files_properties(app/version.cpp PROPERTIES COMPILE_DEFINITIONS DPM_VERSION="${PROJECT_VERSION}")
target_include_directories(dpm_core PRIVATE ${DPM_GENERATED})
# what a checkpoint must match to resume (core/app/version.cpp, dpm_build_id)
set(DPM_BUILD_CONFIG "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}, ${CMAKE_BUILD_TYPE}, DPM_NATIVE=${DPM_NATIVE}, DPM_SANITIZE=${DPM_SANITIZE}, Kokkos ${Kokkos_VERSION} (${Kokkos_DEVICES}), CXXFLAGS '${CMAKE_CXX_FLAGS}'")
configure_file(${CMAKE_SOURCE_DIR}/cmake/build_config.hpp.in ${DPM_GENERATED}/dpm_build_config.hpp)
add_dependencies(dpm_core dpm_git_hash)

# The hard-sphere stepper's pair predictions run in vector lanes
# (kernels/laws/hard_sphere.hpp, predict_pairs): sqrt without errno
# semantics, so that the compiler can vectorise it. Same values (IEEE sqrt
# is correctly rounded either way); only errno is not set.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang" AND NOT CMAKE_CXX_COMPILER MATCHES "nvcc_wrapper")
  set(DPM_HS_OPTIONS "-fno-math-errno")
else()
  set(DPM_HS_OPTIONS "")
endif()

# The TOML parsing (toml++, which nvcc cannot parse) is host-only: with a
# CUDA Kokkos nvcc_wrapper compiles those files with the host compiler alone.
if("${Kokkos_DEVICES}" MATCHES "CUDA" AND CMAKE_CXX_COMPILER MATCHES "nvcc_wrapper")
  set_source_files_properties(scene/parse_scene.cpp scene/table_reader.cpp PROPERTIES COMPILE_OPTIONS "--host-only")
endif()

add_executable(dpm app/main.cpp)
target_link_libraries(dpm PRIVATE dpm_core CLI11::CLI11)
target_compile_options(dpm PRIVATE ${DPM_WARNINGS})
if(DPM_DEFAULT_BACKEND)
  target_compile_definitions(dpm PRIVATE DPM_DEFAULT_BACKEND="${DPM_DEFAULT_BACKEND}")
endif()
set_target_properties(dpm PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# The hard-sphere model compiles without floating-point contraction: a
# prediction or a collision must give the same bits wherever it is inlined
# (the serial reference, the parallel processor's slabs, a refresh or a fresh
# prediction), and a fused multiply-add rounds differently from a multiply
# and an add, depending on how the optimiser combined the inlined copy.
# With CUDA, nvcc gets the same request (--fmad=false).
if("${Kokkos_DEVICES}" MATCHES "CUDA" AND CMAKE_CXX_COMPILER MATCHES "nvcc_wrapper")
  list(APPEND DPM_HS_OPTIONS "-ffp-contract=off" "--fmad=false")
else()
  list(APPEND DPM_HS_OPTIONS "-ffp-contract=off")
endif()
set_source_files_properties(steppers/instance_hs_default.cpp steppers/instance_hs_serial.cpp PROPERTIES COMPILE_OPTIONS "${DPM_HS_OPTIONS}")

# Under the sanitizers (DPM_SANITIZE): Eigen 3.4's IncompleteLUT (the
# preconditioner of BiCGSTAB, gas.linear_solver = "iterative" with outflow
# cells) leaves its m_info unset until the first factorisation, and
# IterativeSolverBase::analyzePattern copies it; the value is overwritten by
# factorize before anything reads it. UBSan's enum check reports that load
# (the whole run aborts: no recovery); it is Eigen's, not dpm's, so the check
# is off for the one translation unit that instantiates the solver. A
# runtime suppression file cannot do this: non-recoverable reports ignore it.
if(DPM_SANITIZE)
  set_property(SOURCE gas/pressure_system.cpp APPEND PROPERTY COMPILE_OPTIONS -fno-sanitize=enum)
endif()
