# calib: the zhang-pairs baseline and the global bundle adjustment.
add_library(omma_calib
  coverage.cc
  global_ba.cc
  views.cc
  zhang_pairs.cc
)
omma_expose_folder(omma_calib calib)
target_link_libraries(omma_calib
  PUBLIC omma_model opencv_core
  PRIVATE omma_warnings Threads::Threads Ceres::ceres opencv_imgproc
          opencv_calib3d)
