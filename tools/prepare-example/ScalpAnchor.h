#pragma once
#include <filesystem>

namespace hexflesh::prepare {

/// The elastic anchor that stands in for the scalp beyond the forehead's top cut face (model.yaml's
/// boundary.elastic_anchors, docs/model-format.md): the galea aponeurotica continues from the cut over
/// the vault of the skull to the occipitalis, which the frontalis pulls against. Lengths in mm.
struct ScalpAnchor {
  double galeaLength = 0;           ///< over the outer table of the vault in the midline, cut to occipitalis
  double galeaThickness = 0;        ///< the example's galea sheet
  double occipitalisThickness = 0;  ///< mean of the two bellies, 2V/A each
  double occipitalisLength = 0;     ///< mean of the two bellies, A/(2 w) each (w its width)
  double occipitalisWidth = 0;      ///< both bellies' widths (x extents) together
  double cutWidth = 0;              ///< the forehead's top cut face, across
  double tissueThickness = 0;       ///< the cut face's depth: all of the tissue moves with the galea
  double tendonModulus = 0, muscleModulus = 0;  ///< E of tendon and (passive) muscle, MPa (Table 1)
  double stiffness = 0;                         ///< MPa/mm: the traction per displacement of the cut face (below)
};

/// Measures the scalp's path from the BodyParts3D meshes and derives the anchor's stiffness: the galea
/// (tendon, E_t) as a strip of its thickness t_g over length L_g, in series with the relaxed occipitalis
/// bellies (muscle, E_m) of thickness t_o and length L_o, which take the force of the whole cut width W_c
/// over their width W_o. Per unit width of the cut, the displacement per force is
///   c = L_g / (E_t t_g) + (W_c / W_o) · L_o / (E_m t_o),
/// and spread over the cut face's depth T the anchor's stiffness is 1 / (c T). The skin and fat over the
/// galea, which go on to the neck rather than to the occipitalis, are left out (parallel, and over a
/// hundred times softer than the galea).
/// @param[in] source     the BodyParts3D head folder: FMA52734 (frontal), FMA52788 and FMA52789
///                       (parietal), FMA52735 (occipital bone), FMA46761 and FMA46762 (occipitalis)
/// @param[in] midline    x of the mid-sagittal plane
/// @param[in] cutTop     z of the top cut face (the galea's path starts on the vault's front at this height)
/// @param[in] cutWidth, tissueThickness, galeaThickness  the forehead's, as above
/// Throws Error naming the mesh if the midline misses the vault or a belly is not closed.
ScalpAnchor deriveScalpAnchor(const std::filesystem::path& source, double midline, double cutTop, double cutWidth,
                              double tissueThickness, double galeaThickness);

}  // namespace hexflesh::prepare
