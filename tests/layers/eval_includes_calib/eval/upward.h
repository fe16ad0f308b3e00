// A fixture for the layer check: eval compares against truth and never
// calibrates, so this include must be reported (tests/layers/CMakeLists.txt).
#include "calib/global_ba.h"
