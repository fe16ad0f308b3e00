# model: camera model, poses, shell layout, boards, file formats and the
# pieces of the HTML pages.
# No solver and no image processing.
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
