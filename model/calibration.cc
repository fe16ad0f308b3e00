#include "model/calibration.h"

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <climits>
#include <cmath>

namespace omma {
namespace {

nlohmann::json UncertaintyToJson(const EyeUncertainty& u) {
  nlohmann::json json = {{"intrinsics", u.intrinsics},
                         {"rotation_rad", u.rotation_rad},
                         {"position_mm", u.position_mm}};
  if (!u.covariance.empty()) {
    const int dimension = u.Layout().dimension();
    json["covariance_shape"] = {dimension, dimension};
    json["covariance"] = u.covariance;
  }
  return json;
}

// A row-major rows x cols covariance: "covariance" with its
// "covariance_shape", or the files before lens models, "covariance_15x15"
// (opencv5 eyes only).
std::vector<double> CovarianceFromJson(const JsonNode& node, int rows,
                                       int cols) {
  const size_t size = static_cast<size_t>(rows) * cols;
  if (node.Has("covariance_15x15")) {
    if (rows != 15 || cols != 15) {
      node["covariance_15x15"].Fail(
          "a 15 x 15 covariance belongs to opencv5 eyes; these eyes have " +
          std::to_string(rows) + " x " + std::to_string(cols) + " parameters");
    }
    return node["covariance_15x15"].Numbers(size);
  }
  const std::vector<double> shape = node["covariance_shape"].Numbers(2);
  if (shape[0] != rows || shape[1] != cols) {
    node["covariance_shape"].Fail("expected [" + std::to_string(rows) + ", " +
                                  std::to_string(cols) +
                                  "] (the eyes' lens models)");
  }
  return node["covariance"].Numbers(size);
}

// A covariance read from a file must be one: symmetric, and positive
// semi-definite. Both are judged on the correlation matrix
// R = D^-1/2 C D^-1/2 (D = diag(C); a zero variance keeps its row as it
// is), so that the tolerances do not depend on the parameters' units:
// |R_ij - R_ji| <= kSymmetryTolerance, and every eigenvalue of R
// >= -kDefinitenessTolerance (a solver's covariance meets both by many
// orders of magnitude; a hand-edited or damaged one does not, and would
// give NaN sigmas downstream).
constexpr double kSymmetryTolerance = 1e-6;
constexpr double kDefinitenessTolerance = 1e-6;

std::string CovarianceProblem(const Eigen::MatrixXd& c) {
  const Eigen::Index n = c.rows();
  Eigen::VectorXd scale(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    if (c(i, i) < 0.0) {
      return "a covariance with variances >= 0, got " + FormatNumber(c(i, i)) +
             " at row and column " + std::to_string(i);
    }
    scale(i) = c(i, i) > 0.0 ? 1.0 / std::sqrt(c(i, i)) : 1.0;
  }
  const Eigen::MatrixXd r = scale.asDiagonal() * c * scale.asDiagonal();
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = i + 1; j < n; ++j) {
      if (!(std::abs(r(i, j) - r(j, i)) <= kSymmetryTolerance)) {
        return "a symmetric covariance, got " + FormatNumber(c(i, j)) +
               " at row " + std::to_string(i) + ", column " +
               std::to_string(j) + " against " + FormatNumber(c(j, i)) +
               " at row " + std::to_string(j) + ", column " + std::to_string(i);
      }
    }
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(
      r, Eigen::EigenvaluesOnly);
  const double smallest = solver.eigenvalues().minCoeff();
  if (solver.info() != Eigen::Success ||
      !(smallest >= -kDefinitenessTolerance)) {
    return "a positive semi-definite covariance, got a correlation matrix "
           "with eigenvalue " +
           FormatNumber(smallest);
  }
  return "";
}

Eigen::MatrixXd MatrixOf(const std::vector<double>& values, int rows,
                         int cols) {
  return Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic,
                                        Eigen::RowMajor>>(values.data(), rows,
                                                          cols);
}

// `size` standard deviations: numbers >= 0.
std::vector<double> Sigmas(const JsonNode& node, int size) {
  const std::vector<double> sigmas = node.Numbers(static_cast<size_t>(size));
  for (size_t k = 0; k < sigmas.size(); ++k) {
    node[k].Number(NumberRange::AtLeast(0.0));
  }
  return sigmas;
}

// The key that holds the matrix, for messages.
JsonNode CovarianceKey(const JsonNode& node) {
  return node.Has("covariance_15x15") ? node["covariance_15x15"]
                                      : node["covariance"];
}

// The sigmas repeat the covariance's diagonal; the two must agree.
void CheckSigmasMatchCovariance(const JsonNode& node, const EyeUncertainty& u) {
  const int n = u.Layout().dimension();
  for (int k = 0; k < n; ++k) {
    const double variance = u.covariance[static_cast<size_t>(k) * n + k];
    const double sigma = u.Sigma(k);
    if (!(std::abs(sigma * sigma - variance) <=
          1e-6 * std::max(variance, sigma * sigma) + 1e-300)) {
      CovarianceKey(node).Fail(
          "expected a diagonal equal to the squared sigmas, got variance " +
          FormatNumber(variance) + " for parameter " + std::to_string(k) +
          " whose sigma is " + FormatNumber(sigma));
    }
  }
}

// A cross-covariance makes, with the two eyes' own, the joint covariance
// of both eyes, which must be one (CovarianceProblem).
void CheckJointCovariance(const JsonNode& node, const EyeCalibration& a,
                          const EyeCalibration& b,
                          const std::vector<double>& cross) {
  if (!a.uncertainty || a.uncertainty->covariance.empty() || !b.uncertainty ||
      b.uncertainty->covariance.empty()) {
    node["eyes"].Fail("expected eyes whose own covariances are given (eyes[" +
                      std::to_string(a.id - 1) + "] and eyes[" +
                      std::to_string(b.id - 1) + "].sigma.covariance)");
  }
  const int n = a.uncertainty->Layout().dimension();
  const int m = b.uncertainty->Layout().dimension();
  Eigen::MatrixXd joint(n + m, n + m);
  joint.topLeftCorner(n, n) = MatrixOf(a.uncertainty->covariance, n, n);
  joint.bottomRightCorner(m, m) = MatrixOf(b.uncertainty->covariance, m, m);
  joint.topRightCorner(n, m) = MatrixOf(cross, n, m);
  joint.bottomLeftCorner(m, n) = joint.topRightCorner(n, m).transpose();
  const std::string problem = CovarianceProblem(joint);
  if (!problem.empty()) {
    node["covariance"].Fail("expected, with the two eyes' own covariances, " +
                            problem);
  }
}

EyeUncertainty UncertaintyFromJson(const JsonNode& node,
                                   const EyeParameterLayout& layout) {
  EyeUncertainty u;
  u.intrinsics = Sigmas(node["intrinsics"], layout.intrinsic_count());
  const std::vector<double> rotation = Sigmas(node["rotation_rad"], 3);
  const std::vector<double> position = Sigmas(node["position_mm"], 3);
  std::copy(rotation.begin(), rotation.end(), u.rotation_rad.begin());
  std::copy(position.begin(), position.end(), u.position_mm.begin());
  if (node.Has("covariance") || node.Has("covariance_15x15")) {
    const int n = layout.dimension();
    u.covariance = CovarianceFromJson(node, n, n);
    const std::string problem = CovarianceProblem(MatrixOf(u.covariance, n, n));
    if (!problem.empty()) CovarianceKey(node).Fail("expected " + problem);
    CheckSigmasMatchCovariance(node, u);
  }
  return u;
}

nlohmann::json EyeToJson(const EyeCalibration& e) {
  nlohmann::json views = nlohmann::json::array();
  for (const ViewResidual& v : e.views) {
    views.push_back({{"exposure", v.exposure},
                     {"corners", v.corners},
                     {"rms_px", v.rms_px}});
  }
  nlohmann::json json = {{"id", e.id},
                         {"calibrated", e.calibrated},
                         {"views_used", e.views_used},
                         {"corners_used", e.corners_used},
                         {"corners_rejected", e.corners_rejected},
                         {"rms_px", e.rms_px},
                         {"views", views}};
  if (!e.failure.empty()) json["failure"] = e.failure;
  if (e.uncertainty) json["sigma"] = UncertaintyToJson(*e.uncertainty);
  return json;
}

EyeCalibration EyeFromJson(const JsonNode& node,
                           const EyeParameterLayout& layout) {
  EyeCalibration e;
  e.id = node["id"].Int(1, INT32_MAX);
  e.calibrated = node["calibrated"].Bool();
  if (node.Has("failure")) e.failure = node.String("failure");
  e.views_used = node.IntAtLeast("views_used", 0);
  e.corners_used = node.IntAtLeast("corners_used", 0);
  e.corners_rejected = node.IntAtLeast("corners_rejected", 0);
  e.rms_px = node.NumberAtLeast("rms_px", 0.0);
  const JsonNode views = node["views"];
  for (size_t i = 0; i < views.Size(); ++i) {
    const JsonNode v = views[i];
    e.views.push_back({v.IntAtLeast("exposure", 0), v.IntAtLeast("corners", 0),
                       v.NumberAtLeast("rms_px", 0.0)});
  }
  if (node.Has("sigma")) {
    e.uncertainty = UncertaintyFromJson(node["sigma"], layout);
  }
  return e;
}

nlohmann::json PairToJson(const PairCalibration& p) {
  nlohmann::json json = {{"first", p.first},
                         {"second", p.second},
                         {"calibrated", p.calibrated},
                         {"views_used", p.views_used},
                         {"common_corners", p.common_corners},
                         {"rms_px", p.rms_px}};
  if (p.calibrated) json["second_from_first"] = PoseToJson(p.second_from_first);
  if (!p.failure.empty()) json["failure"] = p.failure;
  return json;
}

PairCalibration PairFromJson(const JsonNode& node) {
  PairCalibration p;
  p.first = node["first"].Int();
  p.second = node["second"].Int();
  if (p.first >= p.second) node["second"].Fail("expected first < second");
  p.calibrated = node["calibrated"].Bool();
  if (p.calibrated)
    p.second_from_first = PoseFromJson(node["second_from_first"]);
  if (node.Has("failure")) p.failure = node.String("failure");
  p.views_used = node.IntAtLeast("views_used", 0);
  p.common_corners = node.IntAtLeast("common_corners", 0);
  p.rms_px = node.NumberAtLeast("rms_px", 0.0);
  return p;
}

}  // namespace

double EyeUncertainty::Sigma(int k) const {
  const EyeParameterLayout layout = Layout();
  return k < layout.rotation()   ? intrinsics.at(k)
         : k < layout.position() ? rotation_rad.at(k - layout.rotation())
                                 : position_mm.at(k - layout.position());
}

double EyeUncertainty::Covariance(int i, int j) const {
  if (!covariance.empty()) {
    return covariance[static_cast<size_t>(i) * Layout().dimension() + j];
  }
  return i == j ? Sigma(i) * Sigma(i) : 0.0;
}

const PairCalibration* Calibration::FindPair(int a, int b) const {
  const int first = std::min(a, b);
  const int second = std::max(a, b);
  for (const PairCalibration& p : pairs) {
    if (p.first == first && p.second == second) return &p;
  }
  return nullptr;
}

std::optional<Pose> Calibration::PairPose(int a, int b) const {
  const PairCalibration* pair = FindPair(a, b);
  if (pair == nullptr || !pair->calibrated) return std::nullopt;
  return a < b ? pair->second_from_first : pair->second_from_first.Inverse();
}

std::optional<double> Calibration::ParameterCovariance(int a, int i, int b,
                                                       int j) const {
  if (a == b) {
    const std::optional<EyeUncertainty>& u = eye(a).uncertainty;
    if (!u) return std::nullopt;
    return u->Covariance(i, j);
  }
  if (a > b) return ParameterCovariance(b, j, a, i);
  const auto it = std::lower_bound(
      cross_covariances.begin(), cross_covariances.end(), std::pair{a, b},
      [](const EyeCrossCovariance& c, const std::pair<int, int>& key) {
        return std::pair{c.first, c.second} < key;
      });
  if (it == cross_covariances.end() || it->first != a || it->second != b) {
    return std::nullopt;
  }
  const int cols =
      EyeParameterLayout(unit.eye(b).intrinsics.model()).dimension();
  return it->covariance[static_cast<size_t>(i) * cols + j];
}

const BoardPoseEstimate* Calibration::FindBoardPose(int exposure) const {
  const auto it = std::lower_bound(
      board_poses.begin(), board_poses.end(), exposure,
      [](const BoardPoseEstimate& b, int e) { return b.exposure < e; });
  if (it == board_poses.end() || it->exposure != exposure) return nullptr;
  return &*it;
}

int Calibration::CalibratedEyeCount() const {
  int n = 0;
  for (const EyeCalibration& e : eyes) n += e.calibrated;
  return n;
}

bool Calibration::HasRigPose(int id) const {
  if (id < 1 || id > static_cast<int>(eyes.size()) || !eye(id).calibrated) {
    return false;
  }
  const std::vector<int>& without = rig_frame.eyes_without_pose;
  return !std::binary_search(without.begin(), without.end(), id);
}

int Calibration::CalibratedPairCount() const {
  int n = 0;
  for (const PairCalibration& p : pairs) n += p.calibrated;
  return n;
}

double Calibration::ReprojectionRms() const {
  double sum = 0.0;
  long corners = 0;
  for (const EyeCalibration& e : eyes) {
    if (!e.calibrated) continue;
    sum += e.rms_px * e.rms_px * e.corners_used;
    corners += e.corners_used;
  }
  return corners > 0 ? std::sqrt(sum / corners) : 0.0;
}

Calibration CalibrationFromUnit(const CameraUnit& unit,
                                const std::string& method) {
  Calibration c;
  c.method = method;
  c.extrinsics = ExtrinsicsKind::kRig;
  c.rig_frame.description = "the shell frame of the unit itself";
  c.unit = unit;
  for (const Eye& eye : unit.eyes()) {
    EyeCalibration e;
    e.id = eye.id;
    e.calibrated = true;
    c.eyes.push_back(e);
  }
  for (const auto& [a, b] : unit.Layout().AdjacentPairs()) {
    PairCalibration p;
    p.first = a;
    p.second = b;
    p.calibrated = true;
    p.second_from_first = unit.EyeBFromEyeA(a, b);
    c.pairs.push_back(p);
  }
  return c;
}

std::vector<LoopClosure> TriangleLoopClosures(const Calibration& calibration) {
  std::vector<LoopClosure> loops;
  for (const auto& [a, b, c] : calibration.unit.Layout().Triangles()) {
    const std::optional<Pose> b_from_a = calibration.PairPose(a, b);
    const std::optional<Pose> c_from_b = calibration.PairPose(b, c);
    const std::optional<Pose> c_from_a = calibration.PairPose(a, c);
    if (!b_from_a || !c_from_b || !c_from_a) continue;
    const PoseDifference d = ComparePoses(*c_from_a, *c_from_b * *b_from_a);
    loops.push_back({a, b, c, d.rotation_rad, d.translation_mm});
  }
  return loops;
}

nlohmann::json CalibrationToJson(const Calibration& c) {
  nlohmann::json eyes = nlohmann::json::array();
  for (const EyeCalibration& e : c.eyes) eyes.push_back(EyeToJson(e));
  nlohmann::json pairs = nlohmann::json::array();
  for (const PairCalibration& p : c.pairs) pairs.push_back(PairToJson(p));
  nlohmann::json json = {
      {"format", "omma.calibration"},
      {"version", 2},
      {"method", c.method},
      {"extrinsics", ExtrinsicsKindName(c.extrinsics)},
      {"rig_frame",
       {{"description", c.rig_frame.description},
        {"eyes_without_pose", c.rig_frame.eyes_without_pose}}},
      {"dataset", c.dataset},
      {"eyes_calibrated", c.CalibratedEyeCount()},
      {"pairs_calibrated", c.CalibratedPairCount()},
      {"reprojection_rms_px", c.ReprojectionRms()},
      {"unit", CameraUnitToJson(c.unit)},
      {"eyes", eyes},
      {"pairs", pairs},
      {"solver",
       {{"strategy", c.record.strategy},
        {"triangulation", c.record.triangulation},
        {"options", c.record.options},
        {"summary", c.record.summary}}}};
  if (!c.cross_covariances.empty()) {
    nlohmann::json cross = nlohmann::json::array();
    for (const EyeCrossCovariance& x : c.cross_covariances) {
      cross.push_back(
          {{"eyes", {x.first, x.second}},
           {"covariance_shape",
            {EyeParameterLayout(c.unit.eye(x.first).intrinsics.model())
                 .dimension(),
             EyeParameterLayout(c.unit.eye(x.second).intrinsics.model())
                 .dimension()}},
           {"covariance", x.covariance}});
    }
    json["cross_covariances"] = cross;
  }
  if (!c.board_poses.empty()) {
    nlohmann::json boards = nlohmann::json::array();
    for (const BoardPoseEstimate& b : c.board_poses) {
      boards.push_back({{"exposure", b.exposure},
                        {"rig_from_board", PoseToJson(b.rig_from_board)}});
    }
    json["board_poses"] = boards;
    json["board_warp"] = BoardWarpToJson(c.board_warp);
  }
  return json;
}

const char* ExtrinsicsKindName(ExtrinsicsKind kind) {
  return kind == ExtrinsicsKind::kRig ? "rig" : "pairs";
}

namespace {

// "extrinsics" and "rig_frame"; a file written before they existed reads
// as pair extrinsics (valid for every method: a rig's pairs are its own),
// with the eyes without pose from solver.rig_unreached_eyes.
void ReadExtrinsicsKind(const JsonNode& node, Calibration* c) {
  c->extrinsics = ExtrinsicsKind::kPairs;
  if (node.Has("extrinsics")) {
    const std::string kind = node.String("extrinsics");
    if (kind == "rig") {
      c->extrinsics = ExtrinsicsKind::kRig;
    } else if (kind != "pairs") {
      node["extrinsics"].Fail("expected \"rig\" or \"pairs\", got \"" + kind +
                              "\"");
    }
  }
  const int eyes = c->unit.EyeCount();
  const auto read_eyes = [&](const JsonNode& list) {
    for (size_t i = 0; i < list.Size(); ++i) {
      const int id = list[i].Int();
      if (id < 1 || id > eyes) {
        list[i].Fail("expected an eye id in 1.." + std::to_string(eyes));
      }
      c->rig_frame.eyes_without_pose.push_back(id);
    }
  };
  if (node.Has("rig_frame")) {
    const JsonNode frame = node["rig_frame"];
    c->rig_frame.description = frame.String("description");
    read_eyes(frame["eyes_without_pose"]);
  } else if (node.Has("solver") && node["solver"].Has("rig_unreached_eyes")) {
    read_eyes(node["solver"]["rig_unreached_eyes"]);
  }
  std::sort(c->rig_frame.eyes_without_pose.begin(),
            c->rig_frame.eyes_without_pose.end());
}

// "solver": {"strategy", "options", "summary"} (v2; the objects are the
// strategy's to check); a v1 file's free-form solver log leaves the
// record's objects null, its strategy the method's first word.
void ReadSolveRecord(const JsonNode& node, Calibration* c) {
  c->record.source = node.file();
  if (node.Raw().value("version", 1) < 2) {
    c->record.strategy = c->method.substr(0, c->method.find('/'));
    if (node.Has("solver")) node["solver"].Raw();
    return;
  }
  const JsonNode solver = node["solver"];
  c->record.strategy = solver.String("strategy");
  c->record.triangulation = solver.String("triangulation");
  // null: a calibration no strategy made (CalibrationFromUnit's truth).
  for (const char* key : {"options", "summary"}) {
    const nlohmann::json& value = solver[key].Raw();
    if (!value.is_object() && !value.is_null()) {
      solver[key].Fail("expected an object or null");
    }
  }
  c->record.options = solver["options"].Raw();
  c->record.summary = solver["summary"].Raw();
}

}  // namespace

namespace {

void ReadEyes(const JsonNode& eyes, Calibration* c) {
  if (static_cast<int>(eyes.Size()) != c->unit.EyeCount()) {
    eyes.Fail("expected one entry per eye of the unit (" +
              std::to_string(c->unit.EyeCount()) + ")");
  }
  for (size_t i = 0; i < eyes.Size(); ++i) {
    const int id = static_cast<int>(i) + 1;
    c->eyes.push_back(EyeFromJson(
        eyes[i], EyeParameterLayout(c->unit.eye(id).intrinsics.model())));
    if (c->eyes.back().id != id) {
      eyes[i]["id"].Fail("expected eye id " + std::to_string(id));
    }
  }
  if (c->CalibratedEyeCount() == 0) {
    eyes.Fail(
        "expected at least one calibrated eye (a calibration without "
        "any describes nothing)");
  }
}

// Adjacent pairs only; a calibrated pair needs both its eyes calibrated.
void ReadPairs(const JsonNode& pairs, Calibration* c) {
  const ShellLayout& layout = c->unit.Layout();
  for (size_t i = 0; i < pairs.Size(); ++i) {
    PairCalibration p = PairFromJson(pairs[i]);
    if (p.first < 1 || p.second > layout.EyeCount() ||
        !layout.AreAdjacent(p.first, p.second)) {
      pairs[i].Fail("eyes " + std::to_string(p.first) + " and " +
                    std::to_string(p.second) + " are not an adjacent pair");
    }
    if (p.calibrated &&
        (!c->eye(p.first).calibrated || !c->eye(p.second).calibrated)) {
      pairs[i]["calibrated"].Fail(
          "expected false: eye " +
          std::to_string(c->eye(p.first).calibrated ? p.second : p.first) +
          " of the pair is not calibrated");
    }
    c->pairs.push_back(p);
  }
}

// Ascending (first < second) pairs of eyes, each a covariance with the two
// eyes' own (CheckJointCovariance).
void ReadCrossCovariances(const JsonNode& cross, Calibration* c) {
  const int eye_count = c->unit.EyeCount();
  for (size_t i = 0; i < cross.Size(); ++i) {
    EyeCrossCovariance x;
    const JsonNode eyes_pair = cross[i]["eyes"];
    if (eyes_pair.Size() != 2) eyes_pair.Fail("expected [first, second]");
    x.first = eyes_pair[0].Int(1, eye_count);
    x.second = eyes_pair[1].Int(1, eye_count);
    const bool sorted = c->cross_covariances.empty() ||
                        std::pair{c->cross_covariances.back().first,
                                  c->cross_covariances.back().second} <
                            std::pair{x.first, x.second};
    if (x.first >= x.second || !sorted) {
      cross[i]["eyes"].Fail(
          "expected two eye ids first < second, pairs in ascending order");
    }
    const auto dimension = [&](int id) {
      return EyeParameterLayout(c->unit.eye(id).intrinsics.model()).dimension();
    };
    x.covariance =
        CovarianceFromJson(cross[i], dimension(x.first), dimension(x.second));
    CheckJointCovariance(cross[i], c->eye(x.first), c->eye(x.second),
                         x.covariance);
    c->cross_covariances.push_back(std::move(x));
  }
}

void ReadBoardPoses(const JsonNode& node, Calibration* c) {
  const JsonNode boards = node["board_poses"];
  for (size_t i = 0; i < boards.Size(); ++i) {
    BoardPoseEstimate b;
    b.exposure = boards[i].IntAtLeast("exposure", 0);
    if (!c->board_poses.empty() &&
        c->board_poses.back().exposure >= b.exposure) {
      boards[i]["exposure"].Fail("expected exposures in ascending order");
    }
    b.rig_from_board = PoseFromJson(boards[i]["rig_from_board"]);
    c->board_poses.push_back(b);
  }
  if (node.Has("board_warp")) {
    c->board_warp = BoardWarpFromJson(node["board_warp"]);
  }
}

}  // namespace

Calibration CalibrationFromJson(const JsonNode& node) {
  node.CheckFormat("omma.calibration", 2);
  Calibration c;
  c.method = node.String("method");
  c.dataset = node.String("dataset");
  c.unit = CameraUnitFromJson(node["unit"]);
  ReadExtrinsicsKind(node, &c);
  ReadEyes(node["eyes"], &c);
  ReadPairs(node["pairs"], &c);
  if (node.Has("cross_covariances")) {
    ReadCrossCovariances(node["cross_covariances"], &c);
  }
  if (node.Has("board_poses")) ReadBoardPoses(node, &c);
  ReadSolveRecord(node, &c);
  return c;
}

void WriteCalibration(const std::string& path, const Calibration& calibration) {
  nlohmann::json json = CalibrationToJson(calibration);
  // Every number finite (JSON would hold null), the record's too: it is
  // read back whole.
  CheckAllFinite(json, path);
  WriteJsonFile(path, json);
}

Calibration ReadCalibration(const std::string& path) {
  const nlohmann::json json = ReadJsonFile(path);
  return CalibrationFromJson(JsonNode::Root(json, path));
}

}  // namespace omma
