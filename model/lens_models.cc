#include "model/lens_models.h"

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

OpenCvCounterpart LensModelId::opencv() const {
  return VisitLensModel(*this,
                        [](auto model) { return decltype(model)::kOpenCv; });
}

}  // namespace omma
