# image: raw-image reading and checks, PNG reading and writing (libpng),
# folder listings and flat/dark correction; shared by detection,
# measurement and the simulator.
add_library(omma_image
  png_codec.cc
  raw_image.cc
)
omma_expose_folder(omma_image image)
target_link_libraries(omma_image
  PUBLIC omma_model opencv_core
  PRIVATE omma_warnings PNG::PNG opencv_imgproc opencv_imgcodecs)
