// Properties every registered lens model must have, run for each model of
// RegisteredLensModels (a model added to the list is tested here without
// any change): names, unit rays, pixel -> ray -> pixel and ray -> pixel ->
// ray round trips over an eye's field, autodiff Jacobians against central
// differences, the run-time dispatch and the file round trip.
#include "model/lens_models.h"

#include <ceres/autodiff_cost_function.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "model/camera_unit.h"
#include "model/eye_camera.h"

namespace omma {
namespace {

// Unproject iterates to about 1e-12 in normalised units, ~1.6e-9 px at
// f = 1550 px; a user needs pixel -> ray -> pixel far below corner noise.
constexpr double kRoundTripTolerancePx = 1e-6;
// Ray -> pixel -> ray, as an angle (rad; 1e-9 is ~1.6e-6 px).
constexpr double kRayRoundTripTolerance = 1e-9;
// |ray| = 1 up to rounding.
constexpr double kUnitRayTolerance = 1e-12;
// Autodiff against central differences, relative to max(1, |entry|).
constexpr double kJacobianTolerance = 1e-6;

constexpr double kSubImageRadiusPx = 190.0;
constexpr double kGridStepPx = 4.0;

// An eye of the paper-default unit (f ~ 1550 px, principal point near the
// window centre) with every distortion parameter of the model non-zero:
// small values of alternating sign, 0.01 to 0.03, so that each term
// matters at the rim (r ~ 0.12) without folding the image.
template <typename Model>
EyeIntrinsics ExampleEye() {
  EyeIntrinsics::Parameters p(Model::kParameterCount, 0.0);
  p[kFx] = 1552.0;
  p[kFy] = 1547.5;
  p[kCx] = 193.2;
  p[kCy] = 189.4;
  for (int k = kCoreParameterCount; k < Model::kParameterCount; ++k) {
    p[k] = (k % 2 == 0 ? 1.0 : -1.0) * 0.01 * (1 + k % 3);
  }
  return EyeIntrinsics(LensModelId::Of<Model>(), p);
}

// A square grid over the sub-image disc around (cx, cy) plus its rim.
std::vector<Eigen::Vector2d> DiscPixels(const EyeIntrinsics& eye) {
  const Eigen::Vector2d centre(eye.cx(), eye.cy());
  std::vector<Eigen::Vector2d> pixels;
  for (double dy = -kSubImageRadiusPx; dy <= kSubImageRadiusPx;
       dy += kGridStepPx) {
    for (double dx = -kSubImageRadiusPx; dx <= kSubImageRadiusPx;
         dx += kGridStepPx) {
      if (dx * dx + dy * dy <= kSubImageRadiusPx * kSubImageRadiusPx) {
        pixels.push_back(centre + Eigen::Vector2d(dx, dy));
      }
    }
  }
  constexpr int kRimPoints = 360;
  for (int i = 0; i < kRimPoints; ++i) {
    const double a = 2.0 * M_PI * i / kRimPoints;
    pixels.push_back(centre + kSubImageRadiusPx *
                                  Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  return pixels;
}

// Random points in front of the eye whose rays cover the sub-image disc
// (normalised radius up to ~0.13) and a little more, 0.3 m to 5 m away.
std::vector<Eigen::Vector3d> RandomPointsInView(int count, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> slope(-0.14, 0.14);
  std::uniform_real_distribution<double> depth(300.0, 5000.0);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < count; ++i) {
    const double z = depth(rng);
    points.emplace_back(slope(rng) * z, slope(rng) * z, z);
  }
  return points;
}

template <typename List>
struct GTestTypesOf;
template <typename... Models>
struct GTestTypesOf<LensModelList<Models...>> {
  using Types = ::testing::Types<Models...>;
};

struct ModelName {
  template <typename Model>
  static std::string GetName(int) {
    return Model::kName;
  }
};

template <typename Model>
class LensModelTest : public ::testing::Test {};
TYPED_TEST_SUITE(LensModelTest, GTestTypesOf<RegisteredLensModels>::Types,
                 ModelName);

TYPED_TEST(LensModelTest, NamesTheCoreFirstAndIsFoundByName) {
  using Model = TypeParam;
  ASSERT_GE(Model::kParameterCount, kCoreParameterCount);
  EXPECT_STREQ(Model::kParameterNames[kFx], "fx");
  EXPECT_STREQ(Model::kParameterNames[kFy], "fy");
  EXPECT_STREQ(Model::kParameterNames[kCx], "cx");
  EXPECT_STREQ(Model::kParameterNames[kCy], "cy");
  const std::set<std::string> unique(Model::kParameterNames.begin(),
                                     Model::kParameterNames.end());
  EXPECT_EQ(unique.size(), static_cast<size_t>(Model::kParameterCount));
  const LensModelId id = LensModelId::Of<Model>();
  EXPECT_STREQ(id.name(), Model::kName);
  EXPECT_EQ(id.parameter_count(), Model::kParameterCount);
  ASSERT_TRUE(LensModelId::FromName(Model::kName).has_value());
  EXPECT_EQ(*LensModelId::FromName(Model::kName), id);
  EXPECT_NE(LensModelId::NameList().find(Model::kName), std::string::npos);
}

TYPED_TEST(LensModelTest, PixelToUnitRayToPixelRoundTripsOverTheDisc) {
  const EyeIntrinsics eye = ExampleEye<TypeParam>();
  const std::vector<Eigen::Vector2d> pixels = DiscPixels(eye);
  ASSERT_GT(pixels.size(), 7000u);
  double worst = 0.0;
  int failures = 0;
  for (const Eigen::Vector2d& pixel : pixels) {
    const std::optional<Eigen::Vector3d> ray = eye.Unproject(pixel);
    if (!ray) {
      ++failures;
      continue;
    }
    EXPECT_NEAR(ray->norm(), 1.0, kUnitRayTolerance);
    const std::optional<Eigen::Vector2d> back = eye.Project(*ray);
    ASSERT_TRUE(back.has_value());
    worst = std::max(worst, (*back - pixel).norm());
    // Any point along the ray images to the same pixel.
    const std::optional<Eigen::Vector2d> far = eye.Project(3000.0 * *ray);
    ASSERT_TRUE(far.has_value());
    worst = std::max(worst, (*far - pixel).norm());
  }
  EXPECT_EQ(failures, 0) << "pixels that did not unproject";
  EXPECT_LT(worst, kRoundTripTolerancePx);
}

TYPED_TEST(LensModelTest, RayToPixelToRayRoundTrips) {
  const EyeIntrinsics eye = ExampleEye<TypeParam>();
  double worst = 0.0;
  for (const Eigen::Vector3d& point : RandomPointsInView(2000, 7)) {
    const std::optional<Eigen::Vector2d> pixel = eye.Project(point);
    ASSERT_TRUE(pixel.has_value());
    const std::optional<Eigen::Vector3d> ray = eye.Unproject(*pixel);
    ASSERT_TRUE(ray.has_value());
    worst = std::max(worst, (*ray - point.normalized()).norm());
  }
  EXPECT_LT(worst, kRayRoundTripTolerance);
}

// Residual = pixel; parameter blocks: the model's parameters, the point.
template <typename Model>
struct ProjectionFunctor {
  template <typename T>
  bool operator()(const T* parameters, const T* point, T* pixel) const {
    return Model::Project(parameters, point, pixel);
  }
};

TYPED_TEST(LensModelTest, AutodiffJacobianMatchesCentralDifferences) {
  using Model = TypeParam;
  constexpr int n = Model::kParameterCount;
  const ceres::AutoDiffCostFunction<ProjectionFunctor<Model>, 2, n, 3> cost(
      new ProjectionFunctor<Model>);
  for (const Eigen::Vector3d& point : RandomPointsInView(20, 17)) {
    EyeIntrinsics::Parameters parameters = ExampleEye<Model>().parameters();
    Eigen::Vector3d p = point;
    const double* blocks[2] = {parameters.data(), p.data()};
    double pixel[2];
    double jacobian_parameters[2 * n];
    double jacobian_point[2 * 3];
    double* jacobians[2] = {jacobian_parameters, jacobian_point};
    ASSERT_TRUE(cost.Evaluate(blocks, pixel, jacobians));
    const auto project = [&] {
      double out[2] = {0.0, 0.0};
      EXPECT_TRUE(Model::Project(parameters.data(), p.data(), out));
      return Eigen::Vector2d(out[0], out[1]);
    };
    // Central difference of the pixel w.r.t. one value, with a step scaled
    // to its magnitude.
    const auto numeric = [&](double* value) {
      const double step = 1e-4 * std::max(1.0, std::abs(*value));
      const double saved = *value;
      *value = saved + step;
      const Eigen::Vector2d plus = project();
      *value = saved - step;
      const Eigen::Vector2d minus = project();
      *value = saved;
      return Eigen::Vector2d((plus - minus) / (2.0 * step));
    };
    for (int j = 0; j < n; ++j) {
      const Eigen::Vector2d expected = numeric(&parameters[j]);
      for (int r = 0; r < 2; ++r) {
        EXPECT_NEAR(jacobian_parameters[r * n + j], expected[r],
                    kJacobianTolerance * std::max(1.0, std::abs(expected[r])))
            << "d pixel[" << r << "] / d " << Model::kParameterNames[j];
      }
    }
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector2d expected = numeric(&p[j]);
      for (int r = 0; r < 2; ++r) {
        EXPECT_NEAR(jacobian_point[r * 3 + j], expected[r],
                    kJacobianTolerance * std::max(1.0, std::abs(expected[r])))
            << "d pixel[" << r << "] / d point[" << j << "]";
      }
    }
    // The core's exact structure: u = fx xd + cx, v = fy yd + cy.
    EXPECT_EQ(jacobian_parameters[kCx], 1.0);
    EXPECT_EQ(jacobian_parameters[n + kCy], 1.0);
    EXPECT_EQ(jacobian_parameters[kCy], 0.0);
    EXPECT_EQ(jacobian_parameters[kFy], 0.0);
    EXPECT_EQ(jacobian_parameters[n + kFx], 0.0);
  }
}

TYPED_TEST(LensModelTest, EyeIntrinsicsDispatchesToTheModel) {
  using Model = TypeParam;
  const EyeIntrinsics eye = ExampleEye<Model>();
  EXPECT_EQ(eye.model(), LensModelId::Of<Model>());
  for (const Eigen::Vector3d& point : RandomPointsInView(50, 19)) {
    double pixel[2];
    ASSERT_TRUE(Model::Project(eye.parameters().data(), point.data(), pixel));
    const std::optional<Eigen::Vector2d> dispatched = eye.Project(point);
    ASSERT_TRUE(dispatched.has_value());
    EXPECT_EQ(dispatched->x(), pixel[0]);
    EXPECT_EQ(dispatched->y(), pixel[1]);
  }
  EXPECT_THROW(
      EyeIntrinsics(LensModelId::Of<Model>(),
                    EyeIntrinsics::Parameters(Model::kParameterCount + 1)),
      std::invalid_argument);
  // No distortion: the core's pinhole on the axis.
  const EyeIntrinsics plain =
      EyeIntrinsics::Pinhole(1550.0, 191.5, 190.5, LensModelId::Of<Model>());
  const std::optional<Eigen::Vector2d> centre = plain.Project({0, 0, 1000.0});
  ASSERT_TRUE(centre.has_value());
  EXPECT_EQ(*centre, Eigen::Vector2d(191.5, 190.5));
}

TYPED_TEST(LensModelTest, IntrinsicsRoundTripThroughJson) {
  const EyeIntrinsics eye = ExampleEye<TypeParam>();
  const nlohmann::json json = IntrinsicsToJson(eye);
  EXPECT_EQ(json["lens_model"], TypeParam::kName);
  for (const char* name : TypeParam::kParameterNames) {
    EXPECT_TRUE(json.contains(name)) << name;
  }
  const EyeIntrinsics back =
      IntrinsicsFromJson(JsonNode::Root(json, "intrinsics.json"));
  EXPECT_EQ(back.model(), eye.model());
  EXPECT_EQ(back.parameters(), eye.parameters());
}

TEST(LensModelsTest, UnknownNamesAreRefusedWithTheList) {
  EXPECT_FALSE(LensModelId::FromName("opencv7").has_value());
  try {
    LensModelId::Parse("opencv7");
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("opencv5"), std::string::npos)
        << e.what();
  }
  EXPECT_STREQ(LensModelId().name(), "opencv5");
  EXPECT_EQ(static_cast<int>(LensModelId::All().size()),
            RegisteredLensModels::kCount);
}

TEST(LensModelsTest, IntrinsicsWithoutTheKeyReadAsOpenCv5) {
  const nlohmann::json json = {{"fx", 1550.0}, {"fy", 1551.0}, {"cx", 190.0},
                               {"cy", 191.0},  {"k1", -0.05},  {"k2", 0.1},
                               {"p1", 5e-4},   {"p2", -3e-4},  {"k3", 0.2}};
  const EyeIntrinsics eye =
      IntrinsicsFromJson(JsonNode::Root(json, "old.json"));
  EXPECT_STREQ(eye.model().name(), "opencv5");
  EXPECT_EQ(eye.parameters(),
            (EyeIntrinsics::Parameters{1550.0, 1551.0, 190.0, 191.0, -0.05, 0.1,
                                       5e-4, -3e-4, 0.2}));
}

TEST(LensModelsTest, AnUnknownModelInAFileNamesTheKey) {
  const nlohmann::json json = {{"lens_model", "fisheye9"}, {"fx", 1550.0}};
  try {
    IntrinsicsFromJson(JsonNode::Root(json, "unit.json"));
    FAIL() << "expected FormatError";
  } catch (const FormatError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("unit.json"), std::string::npos) << what;
    EXPECT_NE(what.find("lens_model"), std::string::npos) << what;
    EXPECT_NE(what.find("opencv5"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace omma
