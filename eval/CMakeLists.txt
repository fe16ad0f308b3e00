# eval: comparisons against truth only: calibration errors, the distance
# experiment, depth studies, strategy comparison, reports. It never
# calibrates (no calib/).
add_library(omma_eval
  calibration_errors.cc
  calibration_report.cc
  comparison.cc
  depth_evaluation.cc
  detection_errors.cc
  distance_experiment.cc
)
omma_expose_folder(omma_eval eval)
target_link_libraries(omma_eval
  PUBLIC omma_model omma_datasets_synthetic omma_measure opencv_core
  PRIVATE omma_image omma_warnings opencv_imgproc opencv_imgcodecs)
