# eval: comparisons against truth, studies, reports.
add_library(omma_eval
  calibration_errors.cc
  calibration_report.cc
  comparison.cc
  depth_evaluation.cc
  detection_errors.cc
  distance_experiment.cc
  predicted_error.cc
  inspection.cc
  inspection_page.cc
  pair_disparity.cc
)
omma_expose_folder(omma_eval eval)
target_link_libraries(omma_eval
  PUBLIC omma_model omma_datasets_synthetic omma_measure opencv_core
  PRIVATE omma_calib omma_image omma_warnings opencv_imgproc opencv_imgcodecs
          opencv_calib3d)
