# image: raw-image reading and checks, PNG reading and writing (libpng),
# folder listings, flat/dark correction and the raster figures' pieces
# (labels, colour bars, titled pictures, tiling); shared by detection,
# measurement, the simulator and the reports.
add_library(omma_image
  figure.cc
  png_codec.cc
  raw_image.cc
)
omma_expose_folder(omma_image image)
target_link_libraries(omma_image
  PUBLIC omma_model opencv_core
  PRIVATE omma_warnings PNG::PNG opencv_imgproc opencv_imgcodecs)
