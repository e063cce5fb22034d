# One GoogleTest executable per area, registered with CTest.
set(POSESTREAM_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "The shared/ folder beside the checkout")
set(POSESTREAM_TEST_DATASET "${CMAKE_BINARY_DIR}/test_data/synth")
# Seconds a test may run; the sanitizer presets raise it (TSan runs 5-15x slower).
set(POSESTREAM_TEST_TIMEOUT 300 CACHE STRING "CTest timeout of each test (s)")

add_library(posestream_test_main STATIC test_main.cc)
target_compile_options(posestream_test_main PRIVATE ${POSESTREAM_WARNINGS})
target_link_libraries(posestream_test_main PUBLIC posestream_core GTest::gtest)

function(posestream_test name)
  add_executable(${name} ${name}.cc)
  target_compile_options(${name} PRIVATE ${POSESTREAM_WARNINGS})
  target_link_libraries(${name} PRIVATE ${ARGN} posestream_test_main GTest::gtest GTest::gmock)
  target_compile_definitions(${name} PRIVATE
    POSESTREAM_SHARED_DIR="${POSESTREAM_SHARED_DIR}"
    POSESTREAM_TEST_DATASET="${POSESTREAM_TEST_DATASET}"
    POSESTREAM_CLI="$<TARGET_FILE:posestream>")
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES TIMEOUT ${POSESTREAM_TEST_TIMEOUT})
endfunction()

# A small generated dataset shared by the tests that need video.
add_test(NAME generate_test_dataset
  COMMAND posestream synth --out ${POSESTREAM_TEST_DATASET} --seed 7 --frames 150
          --train_frames 300 --background_frames 30)
set_tests_properties(generate_test_dataset PROPERTIES FIXTURES_SETUP synth_dataset TIMEOUT ${POSESTREAM_TEST_TIMEOUT})

posestream_test(camera_test posestream_core)
posestream_test(pose_test posestream_core)
posestream_test(random_test posestream_core)
posestream_test(jpeg_decoder_test posestream_core)
posestream_test(pose_csv_test posestream_core)
posestream_test(renderer_test posestream_core)
posestream_test(bit_mask_test posestream_core)
posestream_test(synth_motion_test posestream_core)
posestream_test(synth_test posestream_core)
posestream_test(humaneva_test posestream_core)
posestream_test(silhouette_test posestream_core)
posestream_test(cli_test posestream_core)
posestream_test(motion_model_test posestream_core)
posestream_test(likelihood_test posestream_core)
posestream_test(particle_filter_test posestream_core)
posestream_test(proto_test posestream_proto)
set_tests_properties(humaneva_test silhouette_test cli_test particle_filter_test PROPERTIES FIXTURES_REQUIRED synth_dataset)

add_test(NAME npz_to_csv_test
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/npz_to_csv_test.py $<TARGET_FILE:posestream>
          ${POSESTREAM_SHARED_DIR}/data/humaneva_camera/S1_C1.cal)
set_tests_properties(npz_to_csv_test PROPERTIES TIMEOUT 60)

posestream_test(server_test posestream_server_lib posestream_client_lib)
set_tests_properties(server_test PROPERTIES FIXTURES_REQUIRED synth_dataset)
posestream_test(security_test posestream_server_lib posestream_client_lib)
posestream_test(snapshot_test posestream_server_lib)
set_tests_properties(snapshot_test PROPERTIES FIXTURES_REQUIRED synth_dataset)
posestream_test(fault_test posestream_server_lib)
set_tests_properties(fault_test PROPERTIES FIXTURES_REQUIRED synth_dataset)
set_tests_properties(security_test PROPERTIES FIXTURES_REQUIRED synth_dataset)
posestream_test(metrics_test posestream_core)
posestream_test(client_test posestream_client_lib posestream_server_lib)
set_tests_properties(client_test PROPERTIES FIXTURES_REQUIRED synth_dataset)

add_subdirectory(fuzz)
