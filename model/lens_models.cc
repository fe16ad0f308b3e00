#include "model/lens_models.h"

#include <algorithm>
#include <stdexcept>

namespace omma {

std::vector<LensModelId> LensModelId::All() {
  std::vector<LensModelId> all;
  for (int i = 0; i < RegisteredLensModels::kCount; ++i) {
    all.push_back(LensModelId(i));
  }
  return all;
}

std::optional<LensModelId> LensModelId::FromName(const std::string& name) {
  for (const LensModelId& id : All()) {
    if (name == id.name()) return id;
  }
  return std::nullopt;
}

LensModelId LensModelId::Parse(const std::string& name) {
  const std::optional<LensModelId> id = FromName(name);
  if (!id) {
    throw std::invalid_argument("unknown lens model \"" + name +
                                "\"; expected one of " + NameList());
  }
  return *id;
}

std::string LensModelId::NameList() {
  std::string list;
  for (const LensModelId& id : All()) {
    if (!list.empty()) list += ", ";
    list += id.name();
  }
  return list;
}

const char* LensModelId::name() const {
  return VisitLensModel(
      *this, [](auto model) -> const char* { return decltype(model)::kName; });
}

const char* LensModelId::description() const {
  return VisitLensModel(*this, [](auto model) -> const char* {
    return decltype(model)::kDescription;
  });
}

int LensModelId::parameter_count() const {
  return VisitLensModel(
      *this, [](auto model) { return decltype(model)::kParameterCount; });
}

const char* LensModelId::parameter_name(int k) const {
  return VisitLensModel(*this, [k](auto model) -> const char* {
    return decltype(model)::kParameterNames.at(k);
  });
}

std::string LensModelId::DistortionNames() const {
  std::string names;
  for (int k = kCoreParameterCount; k < parameter_count(); ++k) {
    if (!names.empty()) names += ' ';
    names += parameter_name(k);
  }
  return names;
}

std::vector<int> LensModelId::DistortionIndices(
    const std::vector<std::string>& names) const {
  std::vector<int> indices;
  for (const std::string& name : names) {
    int found = -1;
    for (int k = kCoreParameterCount; k < parameter_count(); ++k) {
      if (name == parameter_name(k)) found = k;
    }
    if (found < 0) {
      throw std::invalid_argument(
          "\"" + name + "\" is not a distortion term of " + this->name() +
          " (" + DistortionNames() + ")");
    }
    indices.push_back(found);
  }
  std::sort(indices.begin(), indices.end());
  indices.erase(std::unique(indices.begin(), indices.end()), indices.end());
  return indices;
}

std::vector<int> LensModelId::RationalIndices() const {
  constexpr int kRationalCoefficients = 8;  // OpenCV's k1..k6 with p1, p2
  const OpenCvCounterpart counterpart = opencv();
  if (counterpart.family != OpenCvCounterpart::kPinhole ||
      counterpart.coefficients < kRationalCoefficients) {
    return {};
  }
  return DistortionIndices({"k4", "k5", "k6"});
}

OpenCvCounterpart LensModelId::opencv() const {
  return VisitLensModel(*this,
                        [](auto model) { return decltype(model)::kOpenCv; });
}

}  // namespace omma
