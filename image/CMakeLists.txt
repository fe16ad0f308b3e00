# image: raw-image reading and checks, folder listings, flat/dark
# correction and robust statistics; shared by detection and measurement.
add_library(omma_image
  raw_image.cc
  robust_statistics.cc
)
omma_expose_folder(omma_image image)
target_link_libraries(omma_image
  PUBLIC omma_model opencv_core
  PRIVATE omma_warnings opencv_imgproc opencv_imgcodecs)
