# datasets-synthetic: the simulator (true units with manufacturing spread,
# exposure planner, corner simulation) and its configs.
add_library(omma_datasets_synthetic
  board_printer.cc
  capture_plan.cc
  corner_simulator.cc
  exposure_planner.cc
  png_file.cc
  printed_sheet.cc
  raw_renderer.cc
  sensor_model.cc
  spot_renderer.cc
  synthetic_config.cc
  synthetic_dataset.cc
  unit_generator.cc
  visibility.cc
)
omma_expose_folder(omma_datasets_synthetic datasets-synthetic)
target_link_libraries(omma_datasets_synthetic
  PUBLIC omma_model
  PRIVATE omma_warnings Threads::Threads)
# The renderers' images are cv::Mat (in their headers); PNG writing and the
# PSF blur are private.
target_link_libraries(omma_datasets_synthetic
  PUBLIC opencv_core
  PRIVATE opencv_imgcodecs opencv_imgproc)
