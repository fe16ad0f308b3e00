// Fixtures of the measure tests: a true unit and the perfect calibration
// that describes it.
#ifndef OMMA_TESTS_MEASURE_MEASURE_TEST_UTIL_H_
#define OMMA_TESTS_MEASURE_MEASURE_TEST_UTIL_H_

#include <string>

#include "datasets-synthetic/unit_generator.h"
#include "model/calibration.h"

namespace omma::testing {

inline CameraUnit PaperDefaultTrueUnit() {
  return GenerateTrueUnit(ReadSyntheticConfig(std::string(OMMA_CONFIG_DIR) +
                                              "/paper-default.json"))
      .unit;
}

// Every eye calibrated to its true values, every pair from the true rig.
inline Calibration PerfectCalibration(const CameraUnit& truth,
                                      const std::string& method) {
  return CalibrationFromUnit(truth, method);
}

}  // namespace omma::testing

#endif  // OMMA_TESTS_MEASURE_MEASURE_TEST_UTIL_H_
