#pragma once
#include <filesystem>

namespace hexflesh::prepare {

/// What `hexflesh-prepare-example armadillo` makes: the Stanford Armadillo scaled to millimetres (+y up, as
/// in the source), a stiffer inner core and rigid feet, for the paper's Figure 13 and Table 2.
struct ArmadilloOptions {
  std::filesystem::path source;  ///< armadillo.obj (arbitrary units, +y up)
  std::filesystem::path output;  ///< folder to write into
  double modelVoxel = 2.5;       ///< grid.voxel_size of model.yaml (Table 2)
  int samples = 10;              ///< grid.samples_per_axis (Table 2)
  double elements = 15107;       ///< the scale makes the enclosed volume this many voxels (Table 2)
  double coreDepth = 6.0;        ///< the core is the body shrunk by this many mm
  double voxel = 0.5;            ///< voxel edge of the distance grid the core is extracted from
  double adaptivity = 0.25;      ///< OpenVDB volumeToMesh adaptivity of the core surface
  double dermis = 3.0;           ///< thickness of the dermis layer under the outer surface, mm
  double feet = 4.0;             ///< the nodes this close to the lowest point (in y) are rigid, mm
  void check() const;
};

int prepareArmadillo(const ArmadilloOptions& options);

}  // namespace hexflesh::prepare
