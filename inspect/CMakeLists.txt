# inspect: judging a calibration without truth (residuals, coverage,
# uncertainty, cross-validation by the calibration's own strategy, verdicts)
# and its HTML page.
add_library(omma_inspect
  inspection.cc
  inspection_page.cc
)
omma_expose_folder(omma_inspect inspect)
target_link_libraries(omma_inspect
  PUBLIC omma_model omma_measure opencv_core nlohmann_json::nlohmann_json
  PRIVATE omma_calib omma_image omma_warnings Threads::Threads opencv_imgproc
          opencv_calib3d)
