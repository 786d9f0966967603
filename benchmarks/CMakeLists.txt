find_package(benchmark REQUIRED)
find_package(CLI11 REQUIRED)

add_executable(peer_box peer_box.cpp)
target_link_libraries(peer_box PRIVATE viscodem::viscodem viscodem_warnings CLI11::CLI11)

add_executable(bench_engine bench_engine.cpp)
target_link_libraries(bench_engine PRIVATE viscodem::viscodem viscodem_warnings benchmark::benchmark)
target_compile_definitions(bench_engine PRIVATE VISCODEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
