# measure: spot centroids, measurement units, triangulation, depth maps.
# Needs model only (brief section 3), never calib's solvers.
add_library(omma_measure
  measurement_unit.cc
  spot_centroid.cc
  spot_views.cc
  triangulation.cc
)
target_link_libraries(omma_measure
  PUBLIC omma_model opencv_core
  PRIVATE omma_warnings Threads::Threads opencv_imgproc opencv_imgcodecs)
