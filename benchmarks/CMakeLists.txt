find_package(benchmark REQUIRED)
find_package(CLI11 REQUIRED)

# Benchmarks are built for the machine they time (they are never shipped): -march=native lets
# the compiler use the FMA and vector units a user's own Release build would get with the same
# flag. OFF gives the generic x86-64 code the rest of the project builds with.
option(VISCODEM_BENCHMARK_NATIVE "Build the benchmarks with -march=native" ON)
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-march=native VISCODEM_HAS_MARCH_NATIVE)

add_executable(peer_box peer_box.cpp)
target_link_libraries(peer_box PRIVATE viscodem::viscodem viscodem_warnings CLI11::CLI11)

add_executable(bench_engine bench_engine.cpp)
target_link_libraries(bench_engine PRIVATE viscodem::viscodem viscodem_warnings benchmark::benchmark)
target_compile_definitions(bench_engine PRIVATE VISCODEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(VISCODEM_BENCHMARK_NATIVE AND VISCODEM_HAS_MARCH_NATIVE)
  target_compile_options(peer_box PRIVATE -march=native)
  target_compile_options(bench_engine PRIVATE -march=native)
endif()

# The Burgers law's two schemes per contact-step (docs/performance.md, "Exact Burgers step").
add_executable(bench_burgers bench_burgers.cpp)
target_link_libraries(bench_burgers PRIVATE viscodem::viscodem viscodem_warnings benchmark::benchmark)
if(VISCODEM_BENCHMARK_NATIVE AND VISCODEM_HAS_MARCH_NATIVE)
  target_compile_options(bench_burgers PRIVATE -march=native)
endif()

# The measured inputs of the scale-out model (docs/scale-out.md).
add_executable(scale_inputs scale_inputs.cpp)
target_link_libraries(scale_inputs PRIVATE viscodem::viscodem viscodem_warnings CLI11::CLI11)
if(VISCODEM_BENCHMARK_NATIVE AND VISCODEM_HAS_MARCH_NATIVE)
  target_compile_options(scale_inputs PRIVATE -march=native)
endif()

# Fixed against automatic time step on a pour (docs/performance.md, "Automatic time step").
add_executable(pour_time_step pour_time_step.cpp)
target_link_libraries(pour_time_step PRIVATE viscodem::viscodem viscodem_warnings CLI11::CLI11)
if(VISCODEM_BENCHMARK_NATIVE AND VISCODEM_HAS_MARCH_NATIVE)
  target_compile_options(pour_time_step PRIVATE -march=native)
endif()
