#pragma once
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "hexflesh/model/Materials.h"

namespace hexflesh {

/// A named surface mesh file (path resolved against the model file's folder).
struct SurfaceSpec {
  std::string name;
  std::filesystem::path file;
};

/// Contraction properties of a volume that is a muscle.
struct MuscleSpec {
  /// Where the fibre directions come from (model.yaml `fibres:`).
  enum class FibreField {
    Nurbs,     ///< the muscle's NURBS volume (`nurbs:`, docs/nurbs-format.md)
    Harmonic,  ///< the gradient of a harmonic field between `origin` (0) and `insertion` (1)
  };
  double maxActiveStress = 0;  ///< MPa, the stress along the fibres at full activation
  FibreField fibres = FibreField::Nurbs;
  std::filesystem::path nurbs;  ///< NURBS file of the muscle (docs/nurbs-format.md); may be empty
  /// Attachment regions of a harmonic field, spelt as hexflesh-fit-muscle's --origin and --insertion
  /// (box:…, vertices:…, mesh:PATH[,REACH] with PATH made absolute from model.yaml's folder).
  std::string origin, insertion;
};

/// A volume: the region enclosed by a closed collection of surfaces, on a level of the hierarchy
/// (level 0 is the outermost; a level-k+1 volume lies inside level-k volumes).
/// How a sample's inside of a volume's surfaces is decided (model.yaml `inside:`).
enum class InsideTest {
  Auto,  ///< parity where every surface of the volume is clean (closed, manifold, not self-intersecting), else winding
  Parity,   ///< the parity of the crossings of one ray per sample line (section 4.1): closed surfaces only
  Winding,  ///< the generalised winding number is at least ½: open, overlapping and flipped surfaces too
};
const char* insideTestName(InsideTest test);

struct VolumeSpec {
  std::string name;
  int level = 0;
  std::vector<std::string> surfaces;  ///< names of the surfaces that together bound it
  InsideTest inside = InsideTest::Auto;
  std::string material;
  std::optional<MuscleSpec> muscle;
};

/// The most samples per voxel axis a model may ask for (grid.samples_per_axis).
inline constexpr int kMaxSamplesPerAxis = 64;

/// The voxel grid and its sampling.
struct GridSpec {
  std::array<double, 3> voxelSize{0.5, 0.5, 0.5};  ///< mm per axis (cubes or cuboids)
  int samplesPerAxis = 4;                          ///< n: n³ samples per voxel
  double minInsideFraction = 0.5;                  ///< a voxel becomes an element if more than this share of its
                                                   ///< samples lies inside the union of level-0 volumes
  std::optional<std::array<double, 3>> origin;     ///< lowest grid corner; default the level-0 bounds' minimum
};

/// A constant-thickness layer of the volume that carries the layers (paper section 4.2).
struct LayerSpec {
  std::string name;
  std::string material;
  double startDepth = 0;  ///< mm below the outer surface, ≥ 0
  double thickness = 0;   ///< mm, > 0: the layer holds depths startDepth ≤ d < startDepth + thickness
};

/// The thin outer epidermal layer, given to the elements at the outer surface as the weight
/// thickness / e_avg (paper section 4.2, Figure 6).
struct EpidermisSpec {
  std::string material;
  double thickness = 0;  ///< mm, > 0
};

/// The `layers:` section: which level-0 volume carries the layers, the surface depths are measured
/// from, the epidermis and the layers (docs/model-format.md).
struct LayersSpec {
  std::string volume;        ///< a level-0 volume
  std::string outerSurface;  ///< a surface name; it may be open
  std::optional<EpidermisSpec> epidermis;
  std::vector<LayerSpec> layers;  ///< at most 64
};

/// How a restricting surface holds the nodes it restricts (paper section 4.4).
enum class RestrictionKind { Rigid, Sliding };

/// Where a restricting surface lies: inside a level-0 volume (an attachment area) or on the
/// model's boundary (the skull, the cut edges of a partial face).
enum class RestrictionPlacement { Internal, External };

/// One restricting surface of the `boundary:` section.
struct RestrictionSpec {
  std::string surface;  ///< a surface name
  RestrictionKind kind = RestrictionKind::Sliding;
  RestrictionPlacement placement = RestrictionPlacement::External;
  double maxAngleDegrees = 90;  ///< external only: the node-normal test's threshold, in (0, 180)
};

/// A region whose nodes are rigid: a box (nodes inside it, boundary included), the outside of a box
/// (nodes strictly outside it), or a closed surface (nodes inside it). Its name is the rigid group
/// that a scenario's prescribed-displacement curve drives.
struct RigidRegionSpec {
  enum class Shape { InsideBox, OutsideBox, InsideSurface };
  std::string name;
  Shape shape = Shape::InsideBox;
  std::array<double, 3> boxMin{}, boxMax{};  ///< mm, for the box shapes
  std::string surface;                       ///< for InsideSurface
  InsideTest inside = InsideTest::Auto;      ///< for InsideSurface: how a node's inside is decided
};

/// Where the tissue was cut out of a larger body and goes on beyond the cut: the exposed element faces
/// whose corners all lie in `region` are held by springs to their rest positions, a traction of
/// `stiffness` × displacement, lumped to the faces' corners (docs/model-format.md, "Elastic anchors").
/// Stands in for the tissue that continues beyond the cut to where it is held (the galea over the
/// skull to the occipitalis) without meshing it.
struct ElasticAnchorSpec {
  RigidRegionSpec region;  ///< its name is the anchor's; a box or the outside of one
  double stiffness = 0;    ///< MPa/mm: traction (MPa) per mm of displacement, > 0
};

/// The `boundary:` section: restricting surfaces, rigid regions and elastic anchors (docs/model-format.md).
struct BoundarySpec {
  std::vector<RestrictionSpec> restrictions;      ///< at most 16 sliding surfaces
  std::vector<RigidRegionSpec> rigidRegions;      ///< at most 31
  std::vector<ElasticAnchorSpec> elasticAnchors;  ///< at most 16
};

/// How the bind stage moves a visual surface's vertex with the hex mesh (`binding:`).
enum class BindingMode {
  Element,  ///< with its nearest element alone (paper section 4.5, equation 6)
  Blended,  ///< with the up to 8 elements round it, weighted trilinearly over their centres
};

/// model.yaml, parsed and validated (docs/model-format.md).
struct ModelDescription {
  std::filesystem::path file;
  std::vector<SurfaceSpec> surfaces;
  std::vector<Material> materials;  ///< Table 1 defaults, then the file's overrides and additions
  std::vector<VolumeSpec> volumes;  ///< in file order; a volume's index is its position here
  GridSpec grid;
  std::optional<LayersSpec> layers;      ///< the `layers:` section, if any
  std::optional<BoundarySpec> boundary;  ///< the `boundary:` section, if any
  /// Surfaces bound to the hex mesh for display (`visual_surfaces:`); default: the layers' outer
  /// surface if there is one, else the surfaces of the level-0 volumes. Never empty after loading.
  std::vector<std::string> visualSurfaces;
  BindingMode binding = BindingMode::Element;  ///< `binding:`, element (default) or blended

  const SurfaceSpec& surface(const std::string& name) const;
  const Material& material(const std::string& name) const;
  /// Index of the volume called `name`, or −1.
  int volumeIndex(const std::string& name) const;
  int levelCount() const;
};

/// Reads and validates a model description. Throws Error with "file:line:column: key: problem" for
/// unknown keys, missing or duplicate names, wrong units, a level-k+1 volume without a level-k volume,
/// a missing mesh file, non-positive sizes and out-of-range values.
ModelDescription loadModelDescription(const std::filesystem::path& file);

}  // namespace hexflesh
