# datasets-synthetic: the simulator (true units with manufacturing spread,
# exposure planner, corner simulation) and its configs.
add_library(omma_datasets_synthetic
  corner_simulator.cc
  exposure_planner.cc
  spot_renderer.cc
  synthetic_config.cc
  synthetic_dataset.cc
  unit_generator.cc
  visibility.cc
)
target_link_libraries(omma_datasets_synthetic
  PUBLIC omma_model
  PRIVATE omma_warnings Threads::Threads)
# The spot renderer's images are cv::Mat (in its header); PNG writing is
# private.
target_link_libraries(omma_datasets_synthetic
  PUBLIC opencv_core
  PRIVATE opencv_imgcodecs)
