# cli: the omma program; subcommands and flags only, each a thin call into
# the libraries. The one place that wires all folders together.
add_executable(omma
  board.cc
  calibrate.cc
  detect.cc
  eval.cc
  eval_distance.cc
  export.cc
  flags.cc
  info.cc
  measure.cc
  render_spot.cc
  main.cc
  simulate.cc
)
target_compile_definitions(omma PRIVATE OMMA_VERSION="${PROJECT_VERSION}")
target_link_libraries(omma PRIVATE
  omma_model omma_datasets_synthetic omma_calib omma_eval omma_export
  omma_measure gflags
  omma_warnings)
