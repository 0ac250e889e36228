find_package(benchmark REQUIRED)
add_executable(pipescan_bench ModelsBench.cpp ScanBench.cpp)
target_link_libraries(pipescan_bench PRIVATE pipescan::sim benchmark::benchmark_main)
pipescan_target_options(pipescan_bench)
