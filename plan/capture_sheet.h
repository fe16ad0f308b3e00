// The capture sheet of a plan (plan.html): per pose, in the order to shoot
// them, the distance, the angles and two small pictures of where the board
// goes (the view from the rig, the view from above), and the predicted
// error against distance for the plan and the plan it is compared with.
// Self-contained: inline SVG, no script, font or style from elsewhere.
#ifndef OMMA_PLAN_CAPTURE_SHEET_H_
#define OMMA_PLAN_CAPTURE_SHEET_H_

#include <string>

#include "model/board.h"
#include "model/unit_design.h"
#include "plan/calibration_planner.h"

namespace omma {

std::string CaptureSheetHtml(const PlannerResult& result,
                             const UnitDesign& design, const Board& board,
                             const PlannerOptions& options);

}  // namespace omma

#endif  // OMMA_PLAN_CAPTURE_SHEET_H_
