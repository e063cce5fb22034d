# One GoogleTest executable per area, registered with CTest.
# Facts the tests read (a real HumanEva-I calibration, ...) travel with the repo.
set(POSESTREAM_TEST_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")
set(POSESTREAM_TEST_DATASET "${CMAKE_BINARY_DIR}/test_data/synth")
# Seconds a test may run; the sanitizer presets raise it (TSan runs 5-15x slower).
set(POSESTREAM_TEST_TIMEOUT 300 CACHE STRING "CTest timeout of each test (s)")

add_library(posestream_test_main STATIC test_main.cc)
target_compile_options(posestream_test_main PRIVATE ${POSESTREAM_WARNINGS})
target_link_libraries(posestream_test_main PUBLIC posestream_core_concurrency GTest::gtest)

# posestream_test(AREA/NAME libraries...): tests/AREA/NAME.cc, grouped like core/.
function(posestream_test path)
  get_filename_component(name ${path} NAME)
  add_executable(${name} ${path}.cc)
  target_compile_options(${name} PRIVATE ${POSESTREAM_WARNINGS})
  target_link_libraries(${name} PRIVATE ${ARGN} posestream_test_main GTest::gtest GTest::gmock)
  target_compile_definitions(${name} PRIVATE
    POSESTREAM_TEST_DATA_DIR="${POSESTREAM_TEST_DATA_DIR}"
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

# Grouped like core/: each suite links the libraries it tests (and the generator
# where it makes its own scenes).
posestream_test(support/random_test posestream_core_support posestream_core_synth)
posestream_test(geometry/camera_test posestream_core_geometry)
posestream_test(geometry/pose_test posestream_core_geometry posestream_core_synth)
posestream_test(formats/jpeg_decoder_test posestream_core_formats)
posestream_test(formats/pose_csv_test posestream_core_formats)
posestream_test(formats/pose_audit_test posestream_core_formats posestream_core_synth)
posestream_test(formats/humaneva_test posestream_core_formats)
posestream_test(evidence/bit_mask_test posestream_core_evidence)
posestream_test(evidence/chamfer_distance_test posestream_core_evidence)
posestream_test(evidence/components_test posestream_core_evidence)
posestream_test(evidence/renderer_test posestream_core_evidence posestream_core_synth)
posestream_test(evidence/part_outline_test posestream_core_evidence posestream_core_synth)
posestream_test(evidence/silhouette_test posestream_core_evidence posestream_core_formats)
posestream_test(tracking/motion_model_test posestream_core_tracking posestream_core_synth)
posestream_test(tracking/silhouette_travel_test posestream_core_tracking)
posestream_test(tracking/travel_heading_test posestream_core_tracking)
posestream_test(tracking/likelihood_test posestream_core_tracking posestream_core_synth)
posestream_test(tracking/particle_filter_test posestream_core_tracking posestream_core_synth)
posestream_test(tracking/metrics_test posestream_core_tracking posestream_core_synth)
posestream_test(tracking/track_quality_test posestream_core_tracking)
posestream_test(tracking/kld_sampling_test posestream_core_tracking)
posestream_test(tracking/fixed_lag_smoother_test posestream_core_tracking posestream_core_formats)
posestream_test(tracking/tracking_session_test posestream_core_tracking posestream_core_formats)
posestream_test(synth/synth_motion_test posestream_core_synth)
posestream_test(synth/synth_test posestream_core_synth)
posestream_test(proto/proto_test posestream_proto)
posestream_test(client/cli_test posestream_core_formats)
posestream_test(client/client_test posestream_client_lib posestream_server_lib)
posestream_test(client/frame_streamer_test posestream_client_lib)
posestream_test(server/server_test posestream_server_lib posestream_client_lib)
posestream_test(server/security_test posestream_server_lib posestream_client_lib)
posestream_test(server/snapshot_test posestream_server_lib)
posestream_test(server/snapshot_writer_test posestream_server_lib)
# Starts redis-server (Debian's package) itself; skipped without it.
posestream_test(server/redis_snapshot_test posestream_server_lib)
posestream_test(server/fault_test posestream_server_lib)
posestream_test(server/server_metrics_test posestream_server_lib)
posestream_test(server/delayed_calls_test posestream_server_lib)
posestream_test(server/identity_rate_quota_test posestream_server_lib)
posestream_test(server/particle_budget_test posestream_server_lib)
posestream_test(server/worker_pool_test posestream_server_lib)
# Needs the source tree: it checks deploy/grafana's dashboard against /metrics.
posestream_test(server/dashboard_test posestream_server_lib posestream_client_lib)
target_compile_definitions(dashboard_test PRIVATE POSESTREAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# A short hostile-client soak (bench/hostile_soak.sh is the long one); it needs
# the bench library of the hostile clients.
if(TARGET posestream_hostile_clients)
  posestream_test(server/hostile_clients_test posestream_server_lib posestream_hostile_clients)
  set_tests_properties(hostile_clients_test PROPERTIES FIXTURES_REQUIRED synth_dataset)
endif()
set_tests_properties(humaneva_test silhouette_test cli_test particle_filter_test fixed_lag_smoother_test tracking_session_test client_test
  server_test security_test snapshot_test redis_snapshot_test fault_test dashboard_test PROPERTIES FIXTURES_REQUIRED synth_dataset)

add_test(NAME npz_to_csv_test
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/client/npz_to_csv_test.py $<TARGET_FILE:posestream>
          ${POSESTREAM_TEST_DATA_DIR}/humaneva_camera/S1_C1.cal)
set_tests_properties(npz_to_csv_test PROPERTIES TIMEOUT 60)

# The layering check itself can fail: a fixture whose evidence source reaches the
# tracker must be refused.
add_test(NAME layering_check_test
  COMMAND ${CMAKE_COMMAND} -DLIBRARY=evidence "-DALLOWED=core/evidence;core/geometry;core/support"
          -DSOURCES=${CMAKE_CURRENT_SOURCE_DIR}/data/layering/reaches_up.cc
          -P ${PROJECT_SOURCE_DIR}/cmake/check_layering.cmake)
set_tests_properties(layering_check_test PROPERTIES
  PASS_REGULAR_EXPRESSION "core/evidence includes what it may not:.*core/tracking/particle_filter.h.*proto/posestream/v1/tracker.pb.h"
  TIMEOUT 60)

add_subdirectory(fuzz)

posestream_test(formats/acclaim_mocap_test posestream_core_formats)
posestream_test(synth/synth_hard_test posestream_core_synth posestream_core_tracking)
