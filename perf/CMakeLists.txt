# Benchmarks (docs/performance.md). Results go to perf/results/ (git-ignored).
add_executable(bench_soft_sphere bench_soft_sphere.cpp)
target_link_libraries(bench_soft_sphere PRIVATE dpm_core)
target_compile_options(bench_soft_sphere PRIVATE ${DPM_WARNINGS})
target_compile_definitions(bench_soft_sphere PRIVATE DPM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
set_target_properties(bench_soft_sphere PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

add_executable(bench_hard_sphere bench_hard_sphere.cpp)
target_link_libraries(bench_hard_sphere PRIVATE dpm_core)
target_compile_options(bench_hard_sphere PRIVATE ${DPM_WARNINGS})
target_compile_definitions(bench_hard_sphere PRIVATE DPM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
set_target_properties(bench_hard_sphere PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

add_executable(bench_gas bench_gas.cpp)
target_link_libraries(bench_gas PRIVATE dpm_core)
target_compile_options(bench_gas PRIVATE ${DPM_WARNINGS})
target_compile_definitions(bench_gas PRIVATE DPM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
set_target_properties(bench_gas PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
