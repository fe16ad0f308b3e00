# detect: sub-image extraction, the CALTag detector, raw-image detection
# and the per-image loop over a set of photographs.
add_library(omma_detect
  caltag_detector.cc
  circle_fit.cc
  image_set_detection.cc
  raw_detection.cc
  subimage_extraction.cc
)
omma_expose_folder(omma_detect detect)
target_link_libraries(omma_detect
  PUBLIC omma_model omma_image opencv_core
  PRIVATE omma_warnings Threads::Threads opencv_imgproc opencv_calib3d)
