// A fixture for the layer check: plan predicts from the nominal unit and
// may not use eval's comparisons against truth, so this include must be
// reported (tests/layers/CMakeLists.txt).
#include "eval/calibration_errors.h"
