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

# Clients that misbehave against a running server, for bench/hostile_soak.sh;
# the library is also driven by tests/server/hostile_clients_test.
add_library(posestream_hostile_clients hostile_clients.cc)
target_compile_options(posestream_hostile_clients PRIVATE ${POSESTREAM_WARNINGS})
target_link_libraries(posestream_hostile_clients PUBLIC posestream_client_lib)
add_executable(posestream_hostile_clients_tool hostile_clients_main.cc)
set_target_properties(posestream_hostile_clients_tool PROPERTIES OUTPUT_NAME posestream_hostile_clients)
target_compile_options(posestream_hostile_clients_tool PRIVATE ${POSESTREAM_PROGRAM_WARNINGS})
target_link_libraries(posestream_hostile_clients_tool PRIVATE posestream_hostile_clients
  absl::flags absl::flags_parse absl::flags_usage)
