# export: a calibration written in other tools' formats (OpenCV
# FileStorage YAML, a Kalibr camchain, mrcal .cameramodel files).
add_library(omma_export
  calibration_export.cc
  export_plan.cc
  kalibr_export.cc
  lens_export.cc
  mrcal_export.cc
  opencv_export.cc
  text_numbers.cc
)
omma_expose_folder(omma_export export)
target_compile_definitions(omma_export PRIVATE
  OMMA_VERSION="${PROJECT_VERSION}")
target_link_libraries(omma_export
  PUBLIC omma_model
  PRIVATE omma_warnings opencv_core)
