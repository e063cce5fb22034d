# Google Benchmark micro-benchmarks (not tests: CTest never times anything).
#   build/bench/posestream_bench [--benchmark_filter=...]
add_executable(posestream_bench tracker_bench.cc)
target_compile_options(posestream_bench PRIVATE ${POSESTREAM_WARNINGS})
target_link_libraries(posestream_bench PRIVATE posestream_core posestream_core_synth benchmark::benchmark)
