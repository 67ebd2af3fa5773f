# The scene reader's libFuzzer target (docs/architecture.md, Testing), built
# with -DDPM_FUZZ=ON and clang: the host-only part of core/ that `dpm check`
# runs (parser, placement, restart-file reader, memory estimate, the check's
# printout), compiled with the fuzzer's coverage and AddressSanitizer +
# UBSan, without the Kokkos kernels (their headers only, for the laws'
# KOKKOS_INLINE_FUNCTION).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "dpm: DPM_FUZZ needs clang (libFuzzer), e.g. -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
endif()
set(DPM_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
set(core ${CMAKE_SOURCE_DIR}/core)
add_library(dpm_scene_fuzz STATIC
  ${core}/scene/scene.cpp ${core}/scene/parse_scene.cpp ${core}/scene/table_reader.cpp
  ${core}/scene/read_run.cpp ${core}/scene/read_particles.cpp ${core}/scene/read_collisions.cpp
  ${core}/scene/read_contact_models.cpp ${core}/scene/read_effects.cpp ${core}/scene/read_gas.cpp
  ${core}/scene/read_probes.cpp ${core}/scene/read_statistics.cpp
  ${core}/placement/placement.cpp ${core}/placement/rng.cpp ${core}/placement/separate.cpp
  ${core}/placement/initial_state.cpp
  ${core}/output/snapshot_reader.cpp ${core}/steppers/memory_estimate.cpp ${core}/common/machine_memory.cpp
  ${core}/app/check.cpp)
target_include_directories(dpm_scene_fuzz PUBLIC ${CMAKE_SOURCE_DIR} ${HDF5_INCLUDE_DIRS}
  $<TARGET_PROPERTY:Kokkos::kokkos,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(dpm_scene_fuzz PUBLIC Eigen3::Eigen tomlplusplus::tomlplusplus ${HDF5_C_LIBRARIES})
target_compile_options(dpm_scene_fuzz PUBLIC ${DPM_FUZZ_FLAGS})

add_executable(fuzz_scene fuzz_scene.cpp)
target_link_libraries(fuzz_scene PRIVATE dpm_scene_fuzz)
target_link_options(fuzz_scene PRIVATE -fsanitize=fuzzer,address,undefined)
