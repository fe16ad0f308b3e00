# datasets-synthetic: the simulator (true units with manufacturing spread,
# exposure planner, corner simulation) and its configs.
add_library(omma_datasets_synthetic
  board_printer.cc
  capture_plan.cc
  corner_simulator.cc
  exposure_planner.cc
  printed_sheet.cc
  raw_renderer.cc
  scene.cc
  scene_renderer.cc
  subimage_optics.cc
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
  PRIVATE omma_image omma_warnings PkgConfig::CAIRO Threads::Threads)
# The renderers' images are cv::Mat (in their headers); the PSF blur is
# private.
target_link_libraries(omma_datasets_synthetic
  PUBLIC opencv_core
  PRIVATE opencv_imgcodecs opencv_imgproc)
