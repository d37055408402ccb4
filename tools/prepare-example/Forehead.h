#pragma once
#include <filesystem>

namespace hexflesh::prepare {

/// What `hexflesh-prepare-example forehead` makes, and from what (lengths in mm, in the BodyParts3D frame:
/// +x the subject's left, −y anterior, +z superior).
struct ForeheadOptions {
  std::filesystem::path source;    ///< the BodyParts3D head folder (FMA<id>.stl files)
  std::filesystem::path output;    ///< folder to write into
  double thickness = 6.0;          ///< constant soft-tissue thickness in front of the frontal bone
  double voxel = 0.25;             ///< voxel edge of the distance grids the surfaces are extracted from
  double adaptivity = 0.5;         ///< OpenVDB volumeToMesh adaptivity of the extracted surfaces
  double midline = -0.65;          ///< x of the sagittal midline
  double halfWidth = 45.0;         ///< crop: |x − midline| <= halfWidth
  double bottom = 1542.0;          ///< crop: z >= bottom (just above the brows and the glabella)
  double top = 1612.0;             ///< crop: z <= top (above the frontalis, whose top is at 1607.5)
  double back = -140.0;            ///< crop: y <= back (the anterior part)
  double galeaBottom = 1595.0;     ///< the galea aponeurotica covers the bone above this z
  double galeaInner = 0.5;         ///< ... from this distance in front of the bone
  double galeaOuter = 2.5;         ///< ... to this one
  double rigidInset = 0.1;         ///< the rigid region: nodes within this of the tissue's bounds at a cut face
  double modelVoxel = 0.5;         ///< grid.voxel_size written into model.yaml
  int samples = 4;                 ///< grid.samples_per_axis written into model.yaml
  int skinFairing = 40;            ///< Taubin step pairs that fair the outer skin (0: none)
  double skinFairingOffset = 0.1;  ///< ... moving it at most this far from the offset surface, mm
  void check() const;
};

/// Writes the forehead example's meshes, muscle centre lines and model descriptions (README.md of the
/// example says what each file is).
int prepareForehead(const ForeheadOptions& options);

}  // namespace hexflesh::prepare
