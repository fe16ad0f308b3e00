// The one list of omma's lens models, and how code that holds a model only
// at run time (read from a file, chosen by a flag) reaches its static,
// templated maths.
//
// Adding a model: its header under model/lens/ (model/lens/lens_model.h
// says what it provides), its test under tests/model/, and one line in
// RegisteredLensModels below. Everything else (files, flags, the bundle
// adjustment's cost functions, covariances, triangulation, evaluation,
// exports) takes the model from here.
#ifndef OMMA_MODEL_LENS_MODELS_H_
#define OMMA_MODEL_LENS_MODELS_H_

#include <array>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "model/lens/kb4.h"
#include "model/lens/lens_model.h"
#include "model/lens/opencv12.h"
#include "model/lens/opencv5.h"
#include "model/lens/opencv8.h"

namespace omma {

template <typename... Models>
struct LensModelList {
  static constexpr int kCount = sizeof...(Models);
};

// The registration list; the order is the order of --help and the docs
// (files name models, so it may change freely).
using RegisteredLensModels = LensModelList<  //
    OpenCv5Lens, OpenCv8Lens, OpenCv12Lens, Kb4Lens>;

namespace lens_internal {

template <typename Model, typename List>
struct IndexOf;
template <typename Model, typename First, typename... Rest>
struct IndexOf<Model, LensModelList<First, Rest...>> {
  static constexpr int kValue =
      std::is_same_v<Model, First>
          ? 0
          : 1 + IndexOf<Model, LensModelList<Rest...>>::kValue;
};
template <typename Model>
struct IndexOf<Model, LensModelList<>> {
  static constexpr int kValue = 0;
};

template <typename F, typename First, typename... Rest>
decltype(auto) Visit(int index, F&& f, LensModelList<First, Rest...>*) {
  if constexpr (sizeof...(Rest) == 0) {
    return f(First{});
  } else {
    if (index == 0) return f(First{});
    return Visit(index - 1, std::forward<F>(f),
                 static_cast<LensModelList<Rest...>*>(nullptr));
  }
}

}  // namespace lens_internal

// A registered model, as a value: what EyeIntrinsics, files and flags hold.
// Default-constructed it is opencv5.
class LensModelId {
 public:
  constexpr LensModelId()
      : index_(
            lens_internal::IndexOf<OpenCv5Lens, RegisteredLensModels>::kValue) {
  }
  template <typename Model>
  static constexpr LensModelId Of() {
    constexpr int index =
        lens_internal::IndexOf<Model, RegisteredLensModels>::kValue;
    static_assert(index < RegisteredLensModels::kCount,
                  "the model is not in RegisteredLensModels");
    return LensModelId(index);
  }
  // Every registered model, in the list's order.
  static std::vector<LensModelId> All();
  // The model called `name`, or nullopt.
  static std::optional<LensModelId> FromName(const std::string& name);
  // The model called `name`; throws std::invalid_argument listing the
  // registered names.
  static LensModelId Parse(const std::string& name);
  // "opencv5, opencv8, ..." for messages and --help.
  static std::string NameList();

  const char* name() const;
  const char* description() const;
  int parameter_count() const;
  const char* parameter_name(int k) const;
  // The names after the core, space separated ("k1 k2 p1 p2 k3").
  std::string DistortionNames() const;
  // The parameter indices of the distortion terms `names`, sorted, each
  // once; throws std::invalid_argument naming a term the model lacks.
  std::vector<int> DistortionIndices(
      const std::vector<std::string>& names) const;
  OpenCvCounterpart opencv() const;
  // The denominator terms k4, k5, k6 of OpenCV's rational model, where the
  // model has them (opencv8, opencv12), sorted; empty otherwise. At zero
  // they duplicate the numerator's k1, k2, k3 to first order, so only a
  // wide field determines them (docs/calibration.md, "Staged solves").
  std::vector<int> RationalIndices() const;

  int index() const { return index_; }
  bool operator==(const LensModelId& other) const {
    return index_ == other.index_;
  }
  bool operator!=(const LensModelId& other) const { return !(*this == other); }

 private:
  constexpr explicit LensModelId(int index) : index_(index) {}
  int index_;
};

// Calls f(Model{}) with the model class of `id` and returns its result (the
// same type for every model); the run-time to compile-time dispatch of
// every generic caller, e.g.
//   VisitLensModel(id, [&](auto model) {
//     using Model = decltype(model);
//     return Model::Project(parameters, point, pixel);
//   });
template <typename F>
decltype(auto) VisitLensModel(LensModelId id, F&& f) {
  return lens_internal::Visit(id.index(), std::forward<F>(f),
                              static_cast<RegisteredLensModels*>(nullptr));
}

}  // namespace omma

#endif  // OMMA_MODEL_LENS_MODELS_H_
