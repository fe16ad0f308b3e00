#include "inspect/inspection.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <string>

#include "calib/global_ba.h"
#include "calib/strategy.h"
#include "calib/zhang_pairs.h"
#include "eval/calibration_errors.h"
#include "inspect/inspection_page.h"
#include "measure/pair_disparity.h"
#include "tests/calib/simulated_case.h"
#include "tests/model/test_dir.h"

namespace omma {
namespace {

using testing::Simulate;
using testing::SimulatedCase;
using testing::SmallConfig;

// The damaged eyes of the small unit: a ring-1 eye, a ring-2 eye and the
// centre eye.
constexpr int kMovedLensEye = 3;
constexpr int kFewExposuresEye = 10;
constexpr int kHalfDiscEye = 19;
// The moved lens: this shift in the later half of the eye's exposures.
constexpr double kLensShiftPx = 0.5;
constexpr int kExposuresLeft = 4;

const SimulatedCase& Healthy() {
  static const SimulatedCase c = Simulate(SmallConfig());
  return c;
}

Calibration Calibrate(const Dataset& dataset) {
  GlobalSolverOptions options;
  options.threads = 2;
  return CalibrateGlobal(dataset, GlobalConfig{}, options);
}

InspectionOptions FastOptions() {
  InspectionOptions options;
  options.cross_validation = false;
  options.error_distances_m = {1.0, 3.0, 10.0};
  return options;
}

std::vector<int> EyesNotOk(const Inspection& inspection) {
  std::vector<int> eyes;
  for (const EyeInspection& e : inspection.eyes) {
    if (e.verdict != "ok") eyes.push_back(e.eye);
  }
  return eyes;
}

std::string Describe(const Inspection& inspection) {
  std::string text;
  for (const EyeInspection& e : inspection.eyes) {
    text += "eye " + std::to_string(e.eye) + ": " + e.verdict + " (rms " +
            std::to_string(e.rms_px) + ", bias z " +
            std::to_string(e.view_bias_z) + ", exposures " +
            std::to_string(e.exposures_used) + ", coverage " +
            std::to_string(e.coverage) + ")\n";
  }
  return text;
}

// The exposures in which `eye` has observations, ascending.
std::vector<int> ExposuresOf(const Dataset& dataset, int eye) {
  std::vector<int> exposures;
  for (const Observation& o : dataset.observations) {
    if (o.eye == eye) exposures.push_back(o.exposure);
  }
  std::sort(exposures.begin(), exposures.end());
  exposures.erase(std::unique(exposures.begin(), exposures.end()),
                  exposures.end());
  return exposures;
}

TEST(InspectionTest, AHealthyUnitIsOkEverywhere) {
  const Calibration calibration = Calibrate(Healthy().dataset);
  InspectionOptions options = FastOptions();
  options.cross_validation = true;
  const Inspection inspection =
      InspectCalibration(Healthy().dataset, calibration, options);
  EXPECT_TRUE(EyesNotOk(inspection).empty()) << Describe(inspection);
  ASSERT_EQ(inspection.eyes.size(), 19u);
  for (const EyeInspection& e : inspection.eyes) {
    // The corner noise is 0.25 px: the residuals sit at that floor.
    EXPECT_NEAR(e.rms_px, 0.25, 0.03) << e.eye;
    EXPECT_TRUE(e.has_uncertainty);
    EXPECT_GT(e.sigma_fx_px, 0.0);
    ASSERT_EQ(e.projection_sigma_median_px.size(), 3u);
    // Far points project with a finite, small uncertainty.
    EXPECT_GT(e.projection_sigma_median_px[2], 0.0);
    EXPECT_LT(e.projection_sigma_median_px[2], 20.0);
  }
  // The predicted error grows with distance.
  const PooledErrorCurve& nview = inspection.pooled_error[0];
  ASSERT_EQ(nview.method, "nview");
  EXPECT_LT(nview.median_error_pct[0], nview.median_error_pct[2]);
  // Cross-validation ran and its prediction is of the right size.
  ASSERT_TRUE(inspection.cross_validation.run)
      << inspection.cross_validation.note;
  for (double z : inspection.cross_validation.z_rms) {
    EXPECT_GT(z, 0.4);
    EXPECT_LT(z, 2.5);
  }
  const nlohmann::json json = InspectionToJson(inspection, options);
  EXPECT_EQ(json["eyes"].size(), 19u);
  EXPECT_EQ(json["eyes"][0]["eye"], 1);
  EXPECT_EQ(json["eyes"][0]["verdict"], "ok");
  EXPECT_TRUE(json["shell_prior"].contains("estimated_position_sigma_mm"));
}

TEST(InspectionTest, AMovedLensIsNamed) {
  Dataset dataset = Healthy().dataset;
  const std::vector<int> exposures = ExposuresOf(dataset, kMovedLensEye);
  const int moved_from = exposures[exposures.size() / 2];
  for (Observation& o : dataset.observations) {
    if (o.eye == kMovedLensEye && o.exposure >= moved_from) {
      o.pixel.x() += kLensShiftPx;
    }
  }
  const Inspection inspection =
      InspectCalibration(dataset, Calibrate(dataset), FastOptions());
  EXPECT_EQ(EyesNotOk(inspection), std::vector<int>{kMovedLensEye})
      << Describe(inspection);
  const std::string& verdict = inspection.eyes[kMovedLensEye - 1].verdict;
  EXPECT_TRUE(verdict == "high-residual" || verdict == "cross-validation");
  EXPECT_FALSE(inspection.eyes[kMovedLensEye - 1].advice.empty());
}

TEST(InspectionTest, AnEyeWithFourExposuresIsNamed) {
  Dataset dataset = Healthy().dataset;
  const std::vector<int> exposures = ExposuresOf(dataset, kFewExposuresEye);
  ASSERT_GT(exposures.size(), static_cast<size_t>(kExposuresLeft));
  // Keep the eye's four fullest views.
  std::map<int, int> corners;
  for (const Observation& o : dataset.observations) {
    if (o.eye == kFewExposuresEye) ++corners[o.exposure];
  }
  std::vector<std::pair<int, int>> by_size;
  for (const auto& [e, n] : corners) by_size.push_back({n, e});
  std::sort(by_size.rbegin(), by_size.rend());
  std::vector<int> keep;
  for (int i = 0; i < kExposuresLeft; ++i) keep.push_back(by_size[i].second);
  std::vector<Observation> kept;
  for (const Observation& o : dataset.observations) {
    if (o.eye != kFewExposuresEye ||
        std::find(keep.begin(), keep.end(), o.exposure) != keep.end()) {
      kept.push_back(o);
    }
  }
  dataset.observations = kept;
  const Inspection inspection =
      InspectCalibration(dataset, Calibrate(dataset), FastOptions());
  EXPECT_EQ(EyesNotOk(inspection), std::vector<int>{kFewExposuresEye})
      << Describe(inspection);
  EXPECT_EQ(inspection.eyes[kFewExposuresEye - 1].verdict, "few-exposures");
  EXPECT_EQ(inspection.eyes[kFewExposuresEye - 1].exposures_used,
            kExposuresLeft);
}

TEST(InspectionTest, AnEyeSeenInHalfItsDiscIsNamed) {
  Dataset dataset = Healthy().dataset;
  const SubImage& disc = Healthy().truth().eye(kHalfDiscEye).sub_image;
  std::vector<Observation> kept;
  for (const Observation& o : dataset.observations) {
    if (o.eye != kHalfDiscEye || o.pixel.x() > disc.UprightCentre().x()) {
      kept.push_back(o);
    }
  }
  dataset.observations = kept;
  const Inspection inspection =
      InspectCalibration(dataset, Calibrate(dataset), FastOptions());
  EXPECT_EQ(EyesNotOk(inspection), std::vector<int>{kHalfDiscEye})
      << Describe(inspection);
  const EyeInspection& eye = inspection.eyes[kHalfDiscEye - 1];
  EXPECT_EQ(eye.verdict, "poor-coverage");
  EXPECT_LT(eye.coverage, 0.7);
  // The advice names the uncovered side: the left of the upright disc.
  ASSERT_FALSE(eye.advice.empty());
  EXPECT_NE(eye.advice[0].find("left"), std::string::npos) << eye.advice[0];
}

TEST(InspectionTest, OutliersAreListedByExposureAndCorner) {
  Dataset dataset = Healthy().dataset;
  // A gross error on one corner of the centre eye.
  Observation* moved = nullptr;
  for (Observation& o : dataset.observations) {
    if (o.eye == 19) {
      moved = &o;
      break;
    }
  }
  ASSERT_NE(moved, nullptr);
  moved->pixel.y() += 8.0;
  const Observation copy = *moved;
  const Inspection inspection =
      InspectCalibration(dataset, Calibrate(dataset), FastOptions());
  const EyeInspection& eye = inspection.eyes[18];
  ASSERT_EQ(eye.outliers(), 1);
  for (const CornerResidual& c : eye.corners) {
    if (!c.outlier) continue;
    EXPECT_EQ(c.exposure, copy.exposure);
    EXPECT_EQ(c.grid_row, copy.grid_row);
    EXPECT_EQ(c.grid_col, copy.grid_col);
    EXPECT_NEAR(c.residual.y(), -8.0, 0.5);
  }
}

// zhang-pairs keeps gross outliers (2 % of the corners, 3 to 20 px): the
// eyes whose fit they spoil (the calibration's own RMS above 1.25 px) are
// named high-residual.
constexpr double kSpoiltRmsPx = 1.25;

TEST(InspectionTest, ZhangPairsWithOutliersIsNamed) {
  SyntheticConfig config = SmallConfig();
  config.observations.outlier_fraction = 0.02;
  const SimulatedCase c = Simulate(config);
  ZhangPairsOptions options;
  options.threads = 2;
  const Calibration calibration = CalibrateZhangPairs(c.dataset, options);
  const Inspection inspection =
      InspectCalibration(c.dataset, calibration, FastOptions());
  int spoilt = 0;
  for (const EyeInspection& e : inspection.eyes) {
    if (calibration.eye(e.eye).rms_px < kSpoiltRmsPx) continue;
    ++spoilt;
    EXPECT_EQ(e.verdict, "high-residual") << e.eye;
    EXPECT_GT(e.outliers(), 0) << e.eye;
  }
  EXPECT_GT(spoilt, 0) << Describe(inspection);
}

// The truth-free pair metric: zero between a calibration and itself, and a
// 1 px shift of the second eye's principal point is a 1 px disparity
// change along x, i.e. sqrt(1/2) px per coordinate.
TEST(PairDisparityTest, MeasuresTheDifferenceOfTwoCalibrations) {
  const Calibration a = CalibrationFromUnit(Healthy().truth(), "global");
  Calibration b = a;
  const auto same = ComparePairDisparity(a, b, 1, 2, 3000.0);
  ASSERT_TRUE(same.has_value());
  EXPECT_GT(same->points, 10);
  EXPECT_LT(same->rms_px, 1e-9);
  b.unit.mutable_eye(2).intrinsics.mutable_parameters()[kCx] += 1.0;
  const auto shifted = ComparePairDisparity(a, b, 1, 2, 3000.0);
  ASSERT_TRUE(shifted.has_value());
  EXPECT_NEAR(shifted->rms_px, std::sqrt(0.5), 1e-6);
  EXPECT_EQ(shifted->predicted_px, 0.0);  // no covariances
}

// The pair disparity error against the truth beside what the global
// calibration's own covariance predicts for it: over the small unit's 42
// pairs z_rms = RMS(error / predicted) is 1 within its spread (one draw of
// the calibration error, a few modes per pair); zhang-pairs gives no
// prediction.
constexpr double kDisparityZRmsLow = 0.6;
constexpr double kDisparityZRmsHigh = 1.6;
TEST(PairDisparityTest, TheGlobalCovariancePredictsTheDisparityError) {
  const Calibration global = Calibrate(Healthy().dataset);
  const CalibrationErrors errors =
      EvaluateCalibration(Healthy().truth(), global);
  EXPECT_EQ(errors.pair_disparity_predicted_5m_px.count,
            errors.pair_disparity_error_5m_px.count);
  for (int k = 0; k < kDisparityDistanceCount; ++k) {
    SCOPED_TRACE(kDisparityDistancesMm[k]);
    EXPECT_GT(errors.pair_disparity_z_rms[k], kDisparityZRmsLow);
    EXPECT_LT(errors.pair_disparity_z_rms[k], kDisparityZRmsHigh);
  }
  ZhangPairsOptions options;
  const CalibrationErrors zhang = EvaluateCalibration(
      Healthy().truth(), CalibrateZhangPairs(Healthy().dataset, options));
  EXPECT_GT(zhang.pair_disparity_error_5m_px.count, 0);
  EXPECT_EQ(zhang.pair_disparity_predicted_5m_px.count, 0);
  EXPECT_TRUE(std::isnan(zhang.pair_disparity_z_rms[1]));
}

TEST(InspectionTest, DatasetHalvesSplitTheExposures) {
  const Dataset& dataset = Healthy().dataset;
  const Dataset even = DatasetHalf(dataset, 0);
  const Dataset odd = DatasetHalf(dataset, 1);
  EXPECT_EQ(even.observations.size() + odd.observations.size(),
            dataset.observations.size());
  for (const Observation& o : odd.observations) EXPECT_EQ(o.exposure % 2, 1);
}

TEST(InspectionTest, TheReportIsWritten) {
  const Calibration calibration = Calibrate(Healthy().dataset);
  const InspectionOptions options = FastOptions();
  const Inspection inspection =
      InspectCalibration(Healthy().dataset, calibration, options);
  const std::string folder =
      (std::filesystem::temp_directory_path() / "omma_inspection_test")
          .string();
  std::filesystem::remove_all(folder);
  AtomicDirectory out(folder, "inspection", false, {});
  WriteInspectionReport(out, inspection, calibration, options, "calib.json");
  out.Commit();
  EXPECT_TRUE(std::filesystem::exists(folder + "/index.html"));
  EXPECT_TRUE(std::filesystem::exists(folder + "/figures/layout_rms.png"));
  EXPECT_TRUE(std::filesystem::exists(folder + "/figures/eye_19_coverage.png"));
  const nlohmann::json json = ReadJsonFile(folder + "/inspect.json");
  EXPECT_EQ(json["format"], "omma.inspection");
  const std::string html = ReadFileToString(folder + "/index.html");
  for (int id = 1; id <= 19; ++id) {
    EXPECT_NE(html.find("id=\"eye-" + std::to_string(id) + "\""),
              std::string::npos);
  }
  std::filesystem::remove_all(folder);
}

// Names from data (the calibration's file and method, the dataset, the
// advice, the cross-validation's note) reach the page escaped: a label
// that would run a script shows as text, and the page's own script is its
// only one.
TEST(InspectionTest, TheReportEscapesNamesFromData) {
  const std::string hostile = "<script>alert('x')</script> & co";
  const std::string escaped =
      "&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt; &amp; co";
  Calibration calibration = Calibrate(Healthy().dataset);
  const InspectionOptions options = FastOptions();
  Inspection inspection =
      InspectCalibration(Healthy().dataset, calibration, options);
  calibration.method = hostile;
  inspection.dataset = hostile;
  inspection.advice.push_back(hostile);
  inspection.cross_validation.note = hostile;
  const ScopedTestDir dir;
  const std::string folder = dir.File("report");
  AtomicDirectory out(folder, "inspection", false, {});
  WriteInspectionReport(out, inspection, calibration, options, hostile);
  out.Commit();
  const std::string html = ReadFileToString(folder + "/index.html");
  EXPECT_EQ(html.find("<script>alert"), std::string::npos);
  EXPECT_EQ(html.find("& co"), std::string::npos);
  EXPECT_EQ(html.find("<script>"), html.rfind("<script>"));
  size_t count = 0;
  for (size_t at = html.find(escaped); at != std::string::npos;
       at = html.find(escaped, at + 1)) {
    ++count;
  }
  // The file, the method, the dataset, the advice and the note.
  EXPECT_EQ(count, 5u) << html;
}

// Cross-validation solves its halves with the strategy and options that
// made the calibration, whatever its lens model (before the options
// record, a kb4 or opencv12 calibration's halves were solved as opencv5).
TEST(InspectionTest, CrossValidationSolvesTheHalvesWithTheCalibrationsModel) {
  SyntheticConfig config = SmallConfig();
  config.shell.rings = 1;
  const SimulatedCase c = Simulate(config);
  for (const LensModelId& model :
       {LensModelId::Of<Kb4Lens>(), LensModelId::Of<OpenCv12Lens>()}) {
    GlobalConfig global;
    global.lens_model = model;
    GlobalSolverOptions solve;
    solve.threads = 2;
    const Calibration calibration = CalibrateGlobal(c.dataset, global, solve);
    InspectionOptions options = FastOptions();
    options.cross_validation = true;
    const Inspection inspection =
        InspectCalibration(c.dataset, calibration, options);
    const CrossValidation& cv = inspection.cross_validation;
    ASSERT_TRUE(cv.run) << cv.note;
    EXPECT_EQ(cv.strategy, "global");
    EXPECT_EQ(cv.half_options["problem"]["lens_model"], model.name());
    EXPECT_EQ(cv.half_options, calibration.record.options);
  }
}

// A strategy registered at run time: the nominal unit, as it is. It runs
// through the registry like the built-in ones (a record in the file,
// inspect's re-solve of the halves by it).
class NominalStrategy : public Strategy {
 public:
  static int& Runs() {
    static int runs = 0;
    return runs;
  }
  std::string name() const override { return "nominal-test"; }
  std::string summary() const override { return "the nominal unit"; }
  StrategyTraits traits() const override { return {true, false, "nview"}; }
  std::unique_ptr<StrategyOptions> DefaultOptions(
      LensModelId lens_model) const override {
    return std::make_unique<TypedOptions<LensModelId>>(lens_model, &ToJson,
                                                       &LensModel);
  }
  std::unique_ptr<StrategyOptions> OptionsFromJson(
      const JsonNode& node) const override {
    const LensModelId model = LensModelId::Parse(node.String("lens_model"));
    node.CheckNoUnknownKeys();
    return DefaultOptions(model);
  }
  CalibrationCoverage Coverage(const Dataset&,
                               const StrategyOptions&) const override {
    return {};
  }
  Calibration Calibrate(const Dataset& dataset, const StrategyOptions& options,
                        const StrategyRun&) const override {
    ++Runs();
    Calibration c = CalibrationFromUnit(dataset.NominalUnit(), name());
    c.record = {name(), traits().triangulation, options.ToJson(),
                nlohmann::json::object(), ""};
    return c;
  }

 private:
  static nlohmann::json ToJson(const LensModelId& model) {
    return {{"lens_model", model.name()}};
  }
  static LensModelId LensModel(const LensModelId& model) { return model; }
};

TEST(StrategyRegistryTest, ARegisteredStrategyRunsThroughCalibrateAndInspect) {
  RegisterStrategy(std::make_unique<NominalStrategy>());
  EXPECT_NE(StrategyNames().find("nominal-test"), std::string::npos);
  const Strategy& strategy = FindStrategy("nominal-test");
  const Dataset& dataset = Healthy().dataset;
  const Calibration made = strategy.Calibrate(
      dataset, *strategy.DefaultOptions(LensModelId()), StrategyRun{});
  const ScopedTestDir dir;
  WriteCalibration(dir.File("c.json"), made);
  const Calibration calibration = ReadCalibration(dir.File("c.json"));
  EXPECT_EQ(calibration.record.strategy, "nominal-test");
  EXPECT_EQ(RecordedOptions(calibration)->ToJson(), made.record.options);
  InspectionOptions options = FastOptions();
  options.cross_validation = true;
  const int runs = NominalStrategy::Runs();
  const Inspection inspection =
      InspectCalibration(dataset, calibration, options);
  EXPECT_TRUE(inspection.cross_validation.run)
      << inspection.cross_validation.note;
  EXPECT_EQ(inspection.cross_validation.strategy, "nominal-test");
  EXPECT_EQ(NominalStrategy::Runs(), runs + 2);  // the two halves
  EXPECT_THROW(RegisterStrategy(std::make_unique<NominalStrategy>()),
               std::invalid_argument);
}

}  // namespace
}  // namespace omma
