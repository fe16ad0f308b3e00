# calib: detection (CALTag, sub-images), the zhang-pairs baseline, global BA.
add_library(omma_calib
  global_ba.cc
  views.cc
  zhang_pairs.cc
)
target_link_libraries(omma_calib
  PUBLIC omma_model
  PRIVATE omma_warnings Threads::Threads Ceres::ceres opencv_core opencv_calib3d)
