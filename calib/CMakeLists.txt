# calib: the calibration strategies (the zhang-pairs baseline and the
# global bundle adjustment) behind one registry, their typed options
# records, the uncertainties, and the corner model plan/ reuses.
add_library(omma_calib
  cost_functions.cc
  coverage.cc
  global_ba.cc
  global_covariance.cc
  global_results.cc
  global_setup.cc
  global_solve.cc
  global_staging.cc
  global_strategy.cc
  global_variance.cc
  record_json.cc
  strategy.cc
  views.cc
  zhang_pairs.cc
  zhang_pairs_strategy.cc
)
omma_expose_folder(omma_calib calib)
target_link_libraries(omma_calib
  PUBLIC omma_model opencv_core
  PRIVATE omma_warnings Threads::Threads Ceres::ceres opencv_imgproc
          opencv_calib3d)
