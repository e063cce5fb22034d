# Google Benchmark micro-benchmarks (not tests: CTest never times anything).
#   build/bench/posestream_bench [--benchmark_filter=...]
add_executable(posestream_bench tracker_bench.cc)
target_compile_options(posestream_bench PRIVATE ${POSESTREAM_WARNINGS})
target_link_libraries(posestream_bench PRIVATE posestream_core posestream_core_synth benchmark::benchmark)

# A snapshot's encoding and its write to each store (the Redis cases need
# POSESTREAM_BENCH_REDIS=redis://HOST:PORT/DB).
#   build/bench/posestream_snapshot_bench
add_executable(posestream_snapshot_bench snapshot_store_bench.cc)
target_compile_options(posestream_snapshot_bench PRIVATE ${POSESTREAM_WARNINGS})
target_link_libraries(posestream_snapshot_bench PRIVATE posestream_server_lib benchmark::benchmark)
