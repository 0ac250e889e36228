find_package(benchmark REQUIRED)
add_executable(pipescan_bench ModelsBench.cpp ScanBench.cpp StartupBench.cpp)
target_link_libraries(pipescan_bench PRIVATE pipescan::sim benchmark::benchmark_main)
target_compile_definitions(pipescan_bench PRIVATE PIPESCAN_EXE="$<TARGET_FILE:pipescan>"
  PIPESCAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(pipescan_bench pipescan)
pipescan_target_options(pipescan_bench)
