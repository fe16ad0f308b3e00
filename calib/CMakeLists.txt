# calib: detection (CALTag, sub-images), the zhang-pairs baseline, global BA.
add_library(omma_calib
  caltag_detector.cc
  circle_fit.cc
  global_ba.cc
  raw_detection.cc
  subimage_extraction.cc
  views.cc
  zhang_pairs.cc
)
target_link_libraries(omma_calib
  PUBLIC omma_model opencv_core
  PRIVATE omma_warnings Threads::Threads Ceres::ceres opencv_imgproc
          opencv_calib3d)
