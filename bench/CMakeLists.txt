find_package(benchmark REQUIRED)
add_executable(pdlee_bench bench_kernels.cpp)
target_link_libraries(pdlee_bench PRIVATE pdlee_core benchmark::benchmark)
target_compile_definitions(pdlee_bench PRIVATE PDLEE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
