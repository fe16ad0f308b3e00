// Numbers written as text by the exporters that write their files
// themselves (Kalibr YAML, mrcal's Python literals): the shortest text that
// reads back to the same double, spelled so that every reader takes it as
// a float.
#ifndef OMMA_EXPORT_TEXT_NUMBERS_H_
#define OMMA_EXPORT_TEXT_NUMBERS_H_

#include <string>
#include <vector>

namespace omma {

// Shortest round-trip decimal, always with a '.' in the mantissa and a
// signed exponent when there is one ("1.0", "-2.5e-05", "1.0e+20"): YAML
// 1.1 readers such as PyYAML read "1e-05" as a string and "1" as an int.
// Throws std::invalid_argument for non-finite values.
std::string FloatText(double value);

// "[a, b, c]" of FloatText values.
std::string FloatListText(const std::vector<double>& values);

}  // namespace omma

#endif  // OMMA_EXPORT_TEXT_NUMBERS_H_
