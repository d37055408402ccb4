#pragma once
// Numbers for readers that parse only plain decimals, such as the function expressions of XDMF.
#include <string>

namespace hexflesh {

/// `value` (finite) in decimal digits without an exponent: the fewest digits that parse back to the same
/// double, as fmt's shortest form, with the point moved: 1e-05 is written 0.00001, 2.5e+20 is
/// 250000000000000000000.
std::string plainDecimal(double value);

}  // namespace hexflesh
