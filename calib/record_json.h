// Reading a calibration's solve record (model/calibration.h SolveRecord)
// back into the strategies' typed structs: the pieces every strategy's
// FromJson shares.
#ifndef OMMA_CALIB_RECORD_JSON_H_
#define OMMA_CALIB_RECORD_JSON_H_

#include <string>
#include <vector>

#include "model/calibration.h"
#include "model/file_io.h"
#include "model/lens_models.h"

namespace omma {

// A registered lens model's name; FormatError listing the names otherwise.
LensModelId LensModelFromJson(const JsonNode& node);
// An array of strings.
std::vector<std::string> StringsFromJson(const JsonNode& node);

// The record's options or summary object of a calibration made by
// `strategy`, as a document of its own whose messages name the
// calibration's file and "solver.options" / "solver.summary". Throws
// FormatError naming the file when the calibration has no record (a file
// written before records) or another strategy made it.
JsonNode RecordOptionsNode(const Calibration& calibration,
                           const std::string& strategy);
JsonNode RecordSummaryNode(const Calibration& calibration,
                           const std::string& strategy);

}  // namespace omma

#endif  // OMMA_CALIB_RECORD_JSON_H_
