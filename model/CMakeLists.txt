# model: camera model, poses, shell layout, boards, file formats, robust
# statistics and the pieces of the HTML pages. No solver library and no
# image processing.
add_library(omma_model
  board.cc
  camera_unit.cc
  dataset.cc
  calibration.cc
  caltag_codes.cc
  eye_camera.cc
  eye_parameters.cc
  far_field.cc
  file_io.cc
  html.cc
  lens_fit.cc
  lens_models.cc
  observations.cc
  pose.cc
  shell_layout.cc
  statistics.cc
  unit_design.cc
)
omma_expose_folder(omma_model model)
add_dependencies(omma_model omma_check_layers)
target_link_libraries(omma_model
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE omma_warnings)
# model/ links no solver; lens_fit.cc uses Ceres' header-only dense solver
# (ceres/tiny_solver.h, which needs Eigen alone), so it takes Ceres'
# include folders without linking libceres (or its glog and gflags).
target_include_directories(omma_model PRIVATE
  $<TARGET_PROPERTY:Ceres::ceres,INTERFACE_INCLUDE_DIRECTORIES>)
