# Fuzz targets (libFuzzer's entry point). With POSESTREAM_FUZZ (clang,
# scripts/fuzz) each is a fuzzer; otherwise each replays its corpus in CTest,
# so that the seeds and every crash reproducer kept in corpus/ stay tested.
set(POSESTREAM_FUZZ_TARGETS
  fuzz_jpeg fuzz_cal fuzz_pose_csv fuzz_motion_model fuzz_snapshot fuzz_session_frames
  fuzz_tracked_frames fuzz_service_messages)
foreach(target IN LISTS POSESTREAM_FUZZ_TARGETS)
  if(POSESTREAM_FUZZ)
    add_executable(${target} ${target}.cc)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${target} ${target}.cc replay_main.cc)
    add_test(NAME ${target}_corpus
      COMMAND ${target} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
  endif()
  target_compile_options(${target} PRIVATE ${POSESTREAM_WARNINGS})
  target_link_libraries(${target} PRIVATE posestream_core posestream_core_synth)
endforeach()
target_link_libraries(fuzz_snapshot PRIVATE posestream_server_lib)
target_link_libraries(fuzz_service_messages PRIVATE posestream_server_lib)

if(NOT POSESTREAM_FUZZ)
  add_executable(make_fuzz_seeds make_seed_corpus.cc)
  target_compile_options(make_fuzz_seeds PRIVATE ${POSESTREAM_WARNINGS})
  target_link_libraries(make_fuzz_seeds PRIVATE posestream_core posestream_core_synth posestream_server_lib)
endif()
