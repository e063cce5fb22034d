# The algorithm and the data formats, one library per stage of a frame's journey
# (docs/ARCHITECTURE.md). Each library links only the libraries below it, and the
# build checks every include against that list, so the arrows cannot be crossed by
# accident: geometry reaches nothing above support, the tracker never reaches the
# generator, and nothing here knows gRPC or protobuf.

# posestream_core_library(NAME SOURCES file... USES library... LIBS target...)
# USES names core libraries (without the prefix) that NAME may include and links.
function(posestream_core_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;USES;LIBS" ${ARGN})
  set(target posestream_core_${name})
  add_library(${target} ${ARG_SOURCES})
  target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR})
  target_compile_options(${target} PRIVATE ${POSESTREAM_WARNINGS} ${POSESTREAM_CORE_ARCH})
  set(allowed "core/${name}")
  foreach(used IN LISTS ARG_USES)
    target_link_libraries(${target} PUBLIC posestream_core_${used})
    get_property(below GLOBAL PROPERTY POSESTREAM_CORE_REACH_${used})
    list(APPEND allowed "core/${used}" ${below})
  endforeach()
  list(REMOVE_DUPLICATES allowed)
  set_property(GLOBAL PROPERTY POSESTREAM_CORE_REACH_${name} ${allowed})
  target_link_libraries(${target} PUBLIC ${ARG_LIBS})

  file(GLOB headers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.h)
  set(checked ${headers})
  foreach(source IN LISTS ARG_SOURCES)
    list(APPEND checked ${CMAKE_CURRENT_SOURCE_DIR}/${source})
  endforeach()
  set(stamp ${CMAKE_CURRENT_BINARY_DIR}/${name}.layering)
  add_custom_command(OUTPUT ${stamp}
    COMMAND ${CMAKE_COMMAND} -DLIBRARY=${name} "-DALLOWED=${allowed}" "-DSOURCES=${checked}"
            -DSTAMP=${stamp} -P ${PROJECT_SOURCE_DIR}/cmake/check_layering.cmake
    VERBATIM
    DEPENDS ${checked} ${PROJECT_SOURCE_DIR}/cmake/check_layering.cmake
    COMMENT "Checking core/${name}'s includes against the libraries it links")
  add_custom_target(${target}_layering DEPENDS ${stamp})
  add_dependencies(${target} ${target}_layering)
endfunction()

posestream_core_library(support
  SOURCES support/random.cc support/text_file.cc
  LIBS absl::status absl::statusor absl::strings absl::str_format)

posestream_core_library(concurrency
  SOURCES concurrency/library_threads.cc concurrency/side_task.cc concurrency/thread_team.cc
  LIBS opencv_core Threads::Threads)

posestream_core_library(geometry
  SOURCES geometry/body_model.cc geometry/camera.cc geometry/pose.cc geometry/skeleton.cc
  USES support
  LIBS Eigen3::Eigen)

posestream_core_library(formats
  SOURCES formats/acclaim_mocap.cc formats/humaneva.cc formats/jpeg_decoder.cc formats/pose_audit.cc
          formats/pose_csv.cc formats/video_writer.cc
  USES geometry support
  LIBS opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio PkgConfig::TURBOJPEG)

posestream_core_library(evidence
  SOURCES evidence/background_model.cc evidence/bit_mask.cc evidence/chamfer_distance.cc evidence/components.cc
          evidence/image_evidence.cc
          evidence/part_outline.cc evidence/renderer.cc
  USES geometry support
  LIBS opencv_core opencv_imgproc)

posestream_core_library(tracking
  SOURCES tracking/likelihood.cc tracking/metrics.cc tracking/motion_model.cc
          tracking/fixed_lag_smoother.cc tracking/kld_sampling.cc
          tracking/particle_filter.cc
          tracking/representation_floor.cc
          tracking/track_quality.cc tracking/tracking_session.cc
          tracking/silhouette_travel.cc
          tracking/travel_heading.cc
  USES evidence formats concurrency geometry support)

# The dataset generator stands apart: nothing in the tracker may use it.
posestream_core_library(synth
  SOURCES synth/synth.cc synth/synth_cmu_walk.cc synth/synth_hard.cc synth/synth_motion.cc
          synth/synth_occluder.cc synth/synth_person.cc synth/synth_scene.cc
          synth/synth_visibility.cc synth/synth_writing.cc
  USES formats geometry support
  LIBS opencv_imgproc opencv_videoio)
# The hard suite's default CMU walk: the repository's copy, never ../shared.
target_compile_definitions(posestream_core_synth PRIVATE
  POSESTREAM_CMU_MOCAP_DIR="${PROJECT_SOURCE_DIR}/tests/data/cmu_mocap_35")

# What the service and the tools build on: the whole tracker, without the generator.
add_library(posestream_core INTERFACE)
target_link_libraries(posestream_core INTERFACE posestream_core_tracking)
