# The tracking service: sessions, limits, the gRPC service, and posestream-server.
add_library(posestream_server_lib
  answer_history.cc
  delayed_calls.cc
  directory_snapshot_store.cc
  identity_rate_quota.cc
  limit_refusal.cc
  log.cc
  particle_budget.cc
  pose_tracker_service.cc
  process_memory.cc
  redis_snapshot_store.cc
  server_metrics.cc
  session_manager.cc
  session_snapshot.cc
  snapshot_writer.cc
  status_mapping.cc
  token_authenticator.cc
  tracker_server.cc
  worker_pool.cc
)
target_include_directories(posestream_server_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(posestream_server_lib PRIVATE ${POSESTREAM_WARNINGS})
target_link_libraries(posestream_server_lib PUBLIC posestream_core posestream_proto posestream_proto_conversion
  posestream_snapshot_proto ZLIB::ZLIB gRPC::grpc++
  gRPC::grpc++_reflection prometheus-cpp::core PkgConfig::MICROHTTPD PkgConfig::HIREDIS absl::time)

add_executable(posestream-server server_main.cc)
target_compile_options(posestream-server PRIVATE ${POSESTREAM_PROGRAM_WARNINGS})
target_link_libraries(posestream-server PRIVATE posestream_server_lib absl::flags absl::flags_parse absl::flags_usage)
