// Fuzz target: a .nurbs file of either form (docs/nurbs-format.md) through readNurbsMuscleVolume, and
// what the fibres stage then does with any volume it read: its inversion lattice and one inversion at
// its centre. Any input must read or give a hexflesh::Error; anything else is a bug.
#include <cstdint>
#include <sstream>
#include <string>

#include "hexflesh/nurbs/NurbsFile.h"
#include "hexflesh/nurbs/NurbsInverse.h"
#include "hexflesh/util/Error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream input(std::string(reinterpret_cast<const char*>(data), size));
  try {
    const hexflesh::NurbsVolume volume = hexflesh::readNurbsMuscleVolume(input, "fuzz.nurbs");
    // Sizes the fibres stage would never meet would only make the run slow, not find bugs.
    if (volume.homogeneousControlPoints.size() > 4096) return 0;
    for (const auto& knots : volume.knots)
      if (knots.size() > 256) return 0;
    const hexflesh::NurbsInverseLattice lattice = hexflesh::buildNurbsInverseLattice(volume, {4, 4, 2});
    hexflesh::NurbsInverseOptions options;
    options.maxIterations = 8;
    options.coldStarts = 1;
    (void)hexflesh::invertNurbsVolume(lattice, lattice.bounds.center(), options);
  } catch (const hexflesh::Error&) {
  }
  return 0;
}
