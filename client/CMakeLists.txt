# The user's side: the `posestream` CLI and what it is built from.
add_library(posestream_client_lib
  connection.cc
  frame_streamer.cc
  health_check.cc
  html_report.cc
  jpeg_frames.cc
  latency_summary.cc
  load_command.cc
  overlay.cc
  replay_command.cc
  replay_setup.cc
  project_command.cc
  track_command.cc
  train_command.cc
)
target_include_directories(posestream_client_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(posestream_client_lib PRIVATE ${POSESTREAM_WARNINGS})
target_link_libraries(posestream_client_lib PUBLIC posestream_core posestream_core_synth posestream_proto posestream_proto_conversion gRPC::grpc++)

add_executable(posestream posestream_main.cc)
target_compile_options(posestream PRIVATE ${POSESTREAM_PROGRAM_WARNINGS})
target_link_libraries(posestream PRIVATE posestream_client_lib absl::flags absl::flags_parse absl::flags_usage)
