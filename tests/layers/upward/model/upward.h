// A fixture for the layer check: model may include nothing above it, so
// this include must be reported (tests/layers/CMakeLists.txt).
#include "eval/calibration_errors.h"
