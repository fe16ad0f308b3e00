# measure: spot centroids, measurement units, triangulation, depth maps,
# and the predictions that inspect/ and plan/ share (pair disparities,
# predicted errors, spot points). Needs model and image only, never calib's
# solvers.
add_library(omma_measure
  box_sums.cc
  correspondences.cc
  depth_core.cc
  depth_fusion.cc
  depth_map.cc
  depth_outliers.cc
  depth_outputs.cc
  depth_refinement.cc
  depth_selection.cc
  depth_sweep.cc
  depth_triangulation.cc
  far_field.cc
  measurement_output.cc
  measurement_unit.cc
  pair_disparity.cc
  panorama.cc
  predicted_error.cc
  spot_centroid.cc
  spot_points.cc
  spot_views.cc
  sub_image_levels.cc
  triangulation.cc
)
omma_expose_folder(omma_measure measure)
target_link_libraries(omma_measure
  PUBLIC omma_model opencv_core nlohmann_json::nlohmann_json
  PRIVATE omma_image omma_warnings Threads::Threads opencv_imgproc
          opencv_imgcodecs)
