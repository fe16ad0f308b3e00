#include "export/text_numbers.h"

#include <charconv>
#include <cmath>
#include <stdexcept>
#include <system_error>

namespace omma {

std::string FloatText(double value) {
  if (!std::isfinite(value)) {
    throw std::invalid_argument("cannot export a non-finite number");
  }
  char buffer[64];
  const std::to_chars_result result =
      std::to_chars(buffer, buffer + sizeof(buffer), value);
  if (result.ec != std::errc()) {
    throw std::logic_error("FloatText: to_chars failed");
  }
  std::string text(buffer, result.ptr);
  const size_t exponent = text.find('e');
  const std::string mantissa = text.substr(0, exponent);
  if (mantissa.find('.') == std::string::npos) {
    text.insert(exponent == std::string::npos ? text.size() : exponent, ".0");
  }
  return text;
}

std::string FloatListText(const std::vector<double>& values) {
  std::string text = "[";
  for (size_t i = 0; i < values.size(); ++i) {
    if (i > 0) text += ", ";
    text += FloatText(values[i]);
  }
  return text + "]";
}

}  // namespace omma
