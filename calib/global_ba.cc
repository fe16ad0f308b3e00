// The global strategy's options and summary (global_ba.h) and its entry
// point; the problem itself is calib/global_problem.h.
#include "calib/global_ba.h"

#include <cmath>
#include <stdexcept>

#include "calib/global_problem.h"
#include "calib/record_json.h"

namespace omma {
namespace {

// Far-field tracks from outside measure/far_field.h are checked as input.
void CheckFarFieldTracks(const std::vector<FarFieldTrack>& tracks,
                         int eye_count) {
  for (size_t k = 0; k < tracks.size(); ++k) {
    for (size_t i = 0; i < tracks[k].views.size(); ++i) {
      const FarFieldView& v = tracks[k].views[i];
      const std::string where = "far-field track " + std::to_string(k) +
                                ", view " + std::to_string(i) + ": ";
      if (v.eye < 1 || v.eye > eye_count) {
        throw std::invalid_argument(where + "eye " + std::to_string(v.eye) +
                                    " is not an eye of the unit (1.." +
                                    std::to_string(eye_count) + ")");
      }
      if (!v.pixel.allFinite() || !std::isfinite(v.sigma_px) ||
          !(v.sigma_px > 0.0)) {
        throw std::invalid_argument(
            where + "expected a finite pixel and a sigma_px > 0");
      }
    }
  }
}

}  // namespace

void GlobalConfig::Check() const {
  const auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(what);
  };
  require(position_sigma_mm > 0, "position_sigma_mm must be > 0");
  require(axis_sigma_deg > 0, "axis_sigma_deg must be > 0");
  require(min_markers_per_view >= 1, "min_markers_per_view must be >= 1");
  require(min_corners_per_exposure >= 4,
          "min_corners_per_exposure must be >= 4");
  require(min_corners_per_eye >= 1, "min_corners_per_eye must be >= 1");
  require(min_views_per_eye >= 1, "min_views_per_eye must be >= 1");
  require(!(estimate_shell_radius && !shell_prior),
          "estimate_shell_radius needs the shell prior");
  require(prior_scale_iterations >= 1, "prior_scale_iterations must be >= 1");
  FixedDistortionIndices();  // throws on a name the model does not have
  require(fixed_distortion.empty() || !fix_intrinsics,
          "fixed_distortion does not apply with fix_intrinsics");
  require(!fix_intrinsics || init_intrinsics_from_zhang,
          "fix_intrinsics holds Zhang's intrinsics: set "
          "init_intrinsics_from_zhang");
}

std::string GlobalConfig::SupportProblem(const EyeSupport& support) const {
  if (support.corners < min_corners_per_eye) {
    return "only " + std::to_string(support.corners) +
           " corners in exposures with a board pose (needs " +
           std::to_string(min_corners_per_eye) + ")";
  }
  if (support.views < min_views_per_eye) {
    return "only " + std::to_string(support.views) +
           " views of >= " + std::to_string(min_corners_per_exposure) +
           " corners in exposures with a board pose (needs " +
           std::to_string(min_views_per_eye) +
           "; fewer do not separate its focal length from its pose)";
  }
  return "";
}

std::vector<std::pair<int, std::string>> GlobalConfig::UnlinkedEyes(
    const ViewIndex& index, const std::vector<int>& solvable) const {
  std::vector<std::pair<int, std::string>> unlinked;
  if (!shell_prior || solvable.size() < 2) return unlinked;
  for (const std::vector<int>& group :
       ConnectedEyeGroups(index, solvable, min_corners_per_exposure)) {
    if (group.size() != 1) continue;
    unlinked.emplace_back(
        group.front(),
        "shares no exposure with another eye (both seeing >= " +
            std::to_string(min_corners_per_exposure) +
            " corners): the shell prior holds its centre and axis, not its "
            "roll, and no shared board pose fixes it");
  }
  return unlinked;
}

std::vector<int> GlobalConfig::FixedDistortionIndices() const {
  try {
    return lens_model.DistortionIndices(fixed_distortion);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("fixed_distortion: ") + e.what());
  }
}

std::string GlobalConfig::MethodName() const {
  if (!shell_prior) return "global/no-shell-prior";
  if (fix_intrinsics) return "global/fixed-intrinsics";
  return "global";
}

void GlobalSolverOptions::Check() const {
  const auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(what);
  };
  require(noise_sigma_px > 0, "noise_sigma_px must be > 0");
  require(huber_sigmas >= 0, "huber_sigmas must be >= 0");
  require(outlier_sigmas > 0, "outlier_sigmas must be > 0");
  require(outlier_passes >= 0, "outlier_passes must be >= 0");
  require(max_iterations >= 1, "max_iterations must be >= 1");
  require(threads >= 1, "threads must be >= 1");
}

nlohmann::json GlobalOptionsToJson(const GlobalOptions& options) {
  const GlobalConfig& c = options.problem;
  const GlobalSolverOptions& s = options.solve;
  return {{"problem",
           {{"lens_model", c.lens_model.name()},
            {"fixed_distortion", c.fixed_distortion},
            {"shell_prior", c.shell_prior},
            {"fix_intrinsics", c.fix_intrinsics},
            {"estimate_board_warp", c.estimate_board_warp},
            {"estimate_shell_radius", c.estimate_shell_radius},
            {"init_intrinsics_from_zhang", c.init_intrinsics_from_zhang},
            {"position_sigma_mm", c.position_sigma_mm},
            {"axis_sigma_deg", c.axis_sigma_deg},
            {"estimate_prior_scale", c.estimate_prior_scale},
            {"prior_scale_iterations", c.prior_scale_iterations},
            {"min_markers_per_view", c.min_markers_per_view},
            {"min_corners_per_exposure", c.min_corners_per_exposure},
            {"min_corners_per_eye", c.min_corners_per_eye},
            {"min_views_per_eye", c.min_views_per_eye}}},
          {"solve",
           {{"noise_sigma_px", s.noise_sigma_px},
            {"huber_sigmas", s.huber_sigmas},
            {"outlier_sigmas", s.outlier_sigmas},
            {"outlier_passes", s.outlier_passes},
            {"trust_region", s.dogleg ? "dogleg" : "lm"},
            {"max_iterations", s.max_iterations},
            {"function_tolerance", s.function_tolerance},
            {"gradient_tolerance", s.gradient_tolerance},
            {"parameter_tolerance", s.parameter_tolerance},
            {"covariance", s.covariance}}}};
}

namespace {

GlobalConfig GlobalConfigFromJson(const JsonNode& node) {
  GlobalConfig c;
  c.lens_model = LensModelFromJson(node["lens_model"]);
  c.fixed_distortion = StringsFromJson(node["fixed_distortion"]);
  c.shell_prior = node["shell_prior"].Bool();
  c.fix_intrinsics = node["fix_intrinsics"].Bool();
  c.estimate_board_warp = node["estimate_board_warp"].Bool();
  c.estimate_shell_radius = node["estimate_shell_radius"].Bool();
  c.init_intrinsics_from_zhang = node["init_intrinsics_from_zhang"].Bool();
  c.position_sigma_mm = node.NumberAbove("position_sigma_mm", 0.0);
  c.axis_sigma_deg = node.NumberAbove("axis_sigma_deg", 0.0);
  c.estimate_prior_scale = node["estimate_prior_scale"].Bool();
  c.prior_scale_iterations = node.IntAtLeast("prior_scale_iterations", 1);
  c.min_markers_per_view = node.IntAtLeast("min_markers_per_view", 1);
  c.min_corners_per_exposure = node.IntAtLeast("min_corners_per_exposure", 4);
  c.min_corners_per_eye = node.IntAtLeast("min_corners_per_eye", 1);
  c.min_views_per_eye = node.IntAtLeast("min_views_per_eye", 1);
  return c;
}

GlobalSolverOptions GlobalSolverOptionsFromJson(const JsonNode& node) {
  GlobalSolverOptions s;
  s.noise_sigma_px = node.NumberAbove("noise_sigma_px", 0.0);
  s.huber_sigmas = node.NumberAtLeast("huber_sigmas", 0.0);
  s.outlier_sigmas = node.NumberAbove("outlier_sigmas", 0.0);
  s.outlier_passes = node.IntAtLeast("outlier_passes", 0);
  const std::string trust_region = node.String("trust_region");
  if (trust_region != "dogleg" && trust_region != "lm") {
    node["trust_region"].Fail("expected \"dogleg\" or \"lm\", got \"" +
                              OneLine(trust_region) + "\"");
  }
  s.dogleg = trust_region == "dogleg";
  s.max_iterations = node.IntAtLeast("max_iterations", 1);
  s.function_tolerance = node.NumberAbove("function_tolerance", 0.0);
  s.gradient_tolerance = node.NumberAbove("gradient_tolerance", 0.0);
  s.parameter_tolerance = node.NumberAbove("parameter_tolerance", 0.0);
  s.covariance = node["covariance"].Bool();
  return s;
}

nlohmann::json FarFieldSummaryToJson(const GlobalSummary::FarField& f) {
  nlohmann::json json = {{"tracks_given", f.tracks_given},
                         {"tracks_used", f.tracks_used},
                         {"views_used", f.views_used},
                         {"views_rejected", f.views_rejected},
                         {"rms_whitened", f.rms_whitened}};
  if (f.source) json["source"] = FarFieldSourceToJson(*f.source);
  return json;
}

GlobalSummary::FarField FarFieldSummaryFromJson(const JsonNode& node) {
  GlobalSummary::FarField f;
  f.tracks_given = node.IntAtLeast("tracks_given", 0);
  f.tracks_used = node.IntAtLeast("tracks_used", 0);
  f.views_used = node.IntAtLeast("views_used", 0);
  f.views_rejected = node.IntAtLeast("views_rejected", 0);
  f.rms_whitened = node.NumberAtLeast("rms_whitened", 0.0);
  if (node.Has("source")) f.source = FarFieldSourceFromJson(node["source"]);
  return f;
}

nlohmann::json PriorScaleToJson(const GlobalSummary::PriorScale& p) {
  nlohmann::json steps = nlohmann::json::array();
  for (const GlobalSummary::PriorScaleStep& s : p.iterations) {
    steps.push_back({{"iteration", s.iteration},
                     {"solve_position_sigma_mm", s.solve_position_sigma_mm},
                     {"solve_axis_sigma_deg", s.solve_axis_sigma_deg},
                     {"redundancy_position", s.redundancy_position},
                     {"redundancy_axis", s.redundancy_axis},
                     {"s2_corners", s.s2_corners},
                     {"s2_position", s.s2_position},
                     {"s2_axis", s.s2_axis}});
  }
  return {{"stated_position_sigma_mm", p.stated_position_sigma_mm},
          {"stated_axis_sigma_deg", p.stated_axis_sigma_deg},
          {"estimated_position_sigma_mm", p.estimated_position_sigma_mm},
          {"estimated_axis_sigma_deg", p.estimated_axis_sigma_deg},
          {"solve_position_sigma_mm", p.solve_position_sigma_mm},
          {"solve_axis_sigma_deg", p.solve_axis_sigma_deg},
          {"iterations", steps}};
}

GlobalSummary::PriorScale PriorScaleFromJson(const JsonNode& node) {
  GlobalSummary::PriorScale p;
  p.stated_position_sigma_mm = node.NumberAbove("stated_position_sigma_mm", 0);
  p.stated_axis_sigma_deg = node.NumberAbove("stated_axis_sigma_deg", 0.0);
  p.estimated_position_sigma_mm =
      node.NumberAtLeast("estimated_position_sigma_mm", 0.0);
  p.estimated_axis_sigma_deg =
      node.NumberAtLeast("estimated_axis_sigma_deg", 0.0);
  p.solve_position_sigma_mm = node.NumberAbove("solve_position_sigma_mm", 0.0);
  p.solve_axis_sigma_deg = node.NumberAbove("solve_axis_sigma_deg", 0.0);
  const JsonNode steps = node["iterations"];
  for (size_t i = 0; i < steps.Size(); ++i) {
    const JsonNode s = steps[i];
    p.iterations.push_back(
        {s.IntAtLeast("iteration", 1), s.Number("solve_position_sigma_mm"),
         s.Number("solve_axis_sigma_deg"), s.Number("redundancy_position"),
         s.Number("redundancy_axis"), s.Number("s2_corners"),
         s.Number("s2_position"), s.Number("s2_axis")});
  }
  return p;
}

}  // namespace

GlobalOptions GlobalOptionsFromJson(const JsonNode& node) {
  GlobalOptions options;
  options.problem = GlobalConfigFromJson(node["problem"]);
  options.solve = GlobalSolverOptionsFromJson(node["solve"]);
  node.CheckNoUnknownKeys();
  try {
    options.problem.Check();
    options.solve.Check();
  } catch (const std::invalid_argument& e) {
    node.Fail(std::string("expected consistent options: ") + e.what());
  }
  return options;
}

nlohmann::json GlobalSummaryToJson(const GlobalSummary& s) {
  nlohmann::json json = {{"library", s.library},
                         {"linear_solver", s.linear_solver},
                         {"shell_radius_mm", s.shell_radius_mm},
                         {"held_distortion", s.held_distortion},
                         {"corners_rejected", s.corners_rejected},
                         {"exposures_skipped", s.exposures_skipped},
                         {"corner_residuals", s.corner_residuals},
                         {"parameters", s.parameters},
                         {"residuals", s.residuals},
                         {"iterations", s.iterations},
                         {"solve_seconds", s.solve_seconds},
                         {"termination", s.termination},
                         {"covariance", s.covariance},
                         {"log", s.log}};
  if (s.far_field) json["far_field"] = FarFieldSummaryToJson(*s.far_field);
  if (s.shell_prior_scale) {
    json["shell_prior_scale"] = PriorScaleToJson(*s.shell_prior_scale);
  }
  return json;
}

GlobalSummary GlobalSummaryFromJson(const JsonNode& node) {
  GlobalSummary s;
  s.library = node.String("library");
  s.linear_solver = node.String("linear_solver");
  s.shell_radius_mm = node.NumberAbove("shell_radius_mm", 0.0);
  s.held_distortion = StringsFromJson(node["held_distortion"]);
  s.corners_rejected = node.IntAtLeast("corners_rejected", 0);
  s.exposures_skipped = node.IntAtLeast("exposures_skipped", 0);
  s.corner_residuals = node.IntAtLeast("corner_residuals", 0);
  s.parameters = node.IntAtLeast("parameters", 0);
  s.residuals = node.IntAtLeast("residuals", 0);
  s.iterations = node.IntAtLeast("iterations", 0);
  s.solve_seconds = node.NumberAtLeast("solve_seconds", 0.0);
  s.termination = node.String("termination");
  s.covariance = node.String("covariance");
  s.log = StringsFromJson(node["log"]);
  if (node.Has("far_field")) {
    s.far_field = FarFieldSummaryFromJson(node["far_field"]);
  }
  if (node.Has("shell_prior_scale")) {
    s.shell_prior_scale = PriorScaleFromJson(node["shell_prior_scale"]);
  }
  node.CheckNoUnknownKeys();
  return s;
}

GlobalOptions RecordedGlobalOptions(const Calibration& calibration) {
  return GlobalOptionsFromJson(RecordOptionsNode(calibration, "global"));
}

GlobalSummary RecordedGlobalSummary(const Calibration& calibration) {
  return GlobalSummaryFromJson(RecordSummaryNode(calibration, "global"));
}

Calibration CalibrateGlobal(const Dataset& dataset, const GlobalConfig& config,
                            const GlobalSolverOptions& options,
                            const ProgressFunction& progress,
                            const std::vector<FarFieldTrack>& far_field,
                            const std::optional<FarFieldSource>& far_source) {
  config.Check();
  options.Check();
  CheckFarFieldTracks(far_field, dataset.manifest.shell.EyeCount());
  global_internal::GlobalProblem problem(dataset, config, options, progress,
                                         far_field, far_source);
  return problem.Run();
}

}  // namespace omma
