// A true camera unit: the nominal shell plus the manufacturing and
// intrinsic spread of a config (docs/simulator.md), seeded.
#ifndef OMMA_DATASETS_SYNTHETIC_UNIT_GENERATOR_H_
#define OMMA_DATASETS_SYNTHETIC_UNIT_GENERATOR_H_

#include <Eigen/Core>
#include <vector>

#include "datasets-synthetic/synthetic_config.h"
#include "model/camera_unit.h"

namespace omma {

struct GeneratedUnit {
  CameraUnit unit;
  // Per eye (index id - 1): the constant offset its detector adds to every
  // corner (realism.detection_bias_sigma_px), upright pixels.
  std::vector<Eigen::Vector2d> detection_bias_px;
};

// Per eye, in id order, from the kUnit random stream:
//   position   = nominal + N(0, position_sigma) per rig axis;
//   rig_from_eye = nominal * Rx(N(0, tilt)) * Ry(N(0, tilt)) * Rz(N(0, roll))
//                (tilts about the eye's own x and y, roll about its axis);
//   fx = f (1 + N(0, focal_sigma_rel)), fy = fx (1 + N(0, aspect_sigma_rel));
//   (cx, cy) = sub-image disc centre + N(0, principal_point_sigma) each;
//   k1 k2 p1 p2 k3 from their spreads; OpenCV's rational k4..k6 and thin
//   prism s1..s4 from N(0, rational_sigma) and N(0, thin_prism_sigma),
//   k4 about rational_k4_mean.
// The true eyes' lens model is the smallest that carries those terms:
// opencv12 with thin prism, else opencv8 with rational terms, else
// opencv5 (the draws are made either way, so the other draws do not
// depend on the sigmas); with realism.true_lens_model, that eye's
// least-squares fit in the named model over its disc (FitLensModel).
GeneratedUnit GenerateTrueUnit(const SyntheticConfig& config);

}  // namespace omma

#endif  // OMMA_DATASETS_SYNTHETIC_UNIT_GENERATOR_H_
