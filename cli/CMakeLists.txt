# cli: the omma program; subcommands and flags only, each a thin call into
# the libraries. The one place that wires all folders together.
add_executable(omma
  board.cc
  calibrate.cc
  design.cc
  detect.cc
  eval.cc
  eval_depth.cc
  eval_distance.cc
  eval_inputs.cc
  export.cc
  flags.cc
  info.cc
  inspect.cc
  measure.cc
  plan.cc
  reconstruct.cc
  render_scene.cc
  render_spot.cc
  main.cc
  simulate.cc
)
omma_expose_folder(omma cli PRIVATE)
target_compile_definitions(omma PRIVATE OMMA_VERSION="${PROJECT_VERSION}"
  OMMA_STANDARD_SCENES_DIR="${PROJECT_SOURCE_DIR}/datasets-synthetic/scenes")
target_link_libraries(omma PRIVATE
  omma_model omma_image omma_datasets_synthetic omma_detect omma_calib
  omma_measure omma_inspect omma_eval omma_export omma_plan gflags glog::glog
  omma_warnings)
