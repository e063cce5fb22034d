# The wire API (DESIGN §6): protobuf messages and the gRPC service stubs.
add_library(posestream_proto posestream/v1/tracker.proto)
target_link_libraries(posestream_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
target_include_directories(posestream_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(TARGET posestream_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(TARGET posestream_proto LANGUAGE grpc
  GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
  PLUGIN "protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>"
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})

# Wire messages <-> core types, shared by the server and the client.
add_library(posestream_proto_conversion proto_conversion.cc)
target_include_directories(posestream_proto_conversion PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(posestream_proto_conversion PRIVATE ${POSESTREAM_WARNINGS})
target_link_libraries(posestream_proto_conversion PUBLIC posestream_proto posestream_core)

# Session snapshots written by a draining server (not part of the wire API).
add_library(posestream_snapshot_proto posestream/snapshot/v1/session_snapshot.proto)
target_link_libraries(posestream_snapshot_proto PUBLIC protobuf::libprotobuf)
target_include_directories(posestream_snapshot_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(TARGET posestream_snapshot_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
