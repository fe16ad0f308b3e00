// Fixtures of the measure tests: the paper-default true unit (its perfect
// calibration is CalibrationFromUnit).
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

}  // namespace omma::testing

#endif  // OMMA_TESTS_MEASURE_MEASURE_TEST_UTIL_H_
