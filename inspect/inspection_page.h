// The report of omma inspect: DIR/index.html, a self-contained page (no
// script or style from elsewhere) whose figures are PNG files in
// DIR/figures/, and DIR/inspect.json (docs/formats.md). Figures are drawn
// with OpenCV (docs/inspect.md lists them).
#ifndef OMMA_INSPECT_INSPECTION_PAGE_H_
#define OMMA_INSPECT_INSPECTION_PAGE_H_

#include <string>

#include "inspect/inspection.h"
#include "model/calibration.h"
#include "model/file_io.h"

namespace omma {

// Writes index.html, inspect.json and figures/ into `out` (not committed).
void WriteInspectionReport(AtomicDirectory& out, const Inspection& inspection,
                           const Calibration& calibration,
                           const InspectionOptions& options,
                           const std::string& calibration_file);

}  // namespace omma

#endif  // OMMA_INSPECT_INSPECTION_PAGE_H_
