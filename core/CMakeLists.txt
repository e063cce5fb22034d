# The algorithm and the data formats. Knows nothing of gRPC or protobuf.
add_library(posestream_core
  background_model.cc
  bit_mask.cc
  body_model.cc
  camera.cc
  humaneva.cc
  image_evidence.cc
  jpeg_decoder.cc
  library_threads.cc
  side_task.cc
  likelihood.cc
  metrics.cc
  particle_filter.cc
  motion_model.cc
  pose.cc
  pose_csv.cc
  random.cc
  renderer.cc
  skeleton.cc
  synth.cc
  tracking_session.cc
  synth_motion.cc
  synth_scene.cc
  video_writer.cc
  text_file.cc
  thread_team.cc
)
target_include_directories(posestream_core PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(posestream_core PRIVATE ${POSESTREAM_WARNINGS} ${POSESTREAM_CORE_ARCH})
target_link_libraries(posestream_core PUBLIC
  Eigen3::Eigen
  opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio
  absl::status absl::statusor absl::strings absl::str_format
  PkgConfig::TURBOJPEG
  Threads::Threads
)
