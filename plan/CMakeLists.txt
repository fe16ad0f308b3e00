# plan: capture plans for a target working distance (omma plan): the
# predicted information of board exposures at the nominal unit, the n-view
# error it implies, the search over board poses and the capture sheet. Each
# corner's residual is calib's (calib/cost_functions.h).
add_library(omma_plan
  calibration_planner.cc
  capture_sheet.cc
  information.cc
  range_prediction.cc
)
omma_expose_folder(omma_plan plan)
target_link_libraries(omma_plan
  PUBLIC omma_model omma_datasets_synthetic omma_measure
  PRIVATE omma_calib omma_warnings Ceres::ceres Threads::Threads)
