#include "Forehead.h"

#include <fmt/core.h>
#include <openvdb/tools/Interpolation.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <fstream>

#include "FairSurface.h"
#include "ScalpAnchor.h"
#include "VolumeMesh.h"
#include "hexflesh/mesh/WriteBinaryPly.h"
#include "hexflesh/util/AtomicOutput.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/Log.h"

namespace hexflesh::prepare {
namespace {

/// A muscle of the example, its BodyParts3D mesh and where its fibres come from: its NURBS volume,
/// which prepare.sh fits with hexflesh-fit-muscle (the shape and attachment regions are prepare.sh's),
/// or a harmonic field between two regions.
struct MuscleSource {
  const char* name;
  const char* fma;
  const char* fibres;  ///< the model.yaml entries after max_active_stress; {0} is the muscle's name
};

/// The frontalis wraps round the forehead onto the dome of the skull: a NURBS sheet's fibres keep to
/// planes through its fibre axis and tilt by 17 degrees from the bone's vertical there (README.md); the
/// harmonic field between its brows and its top follows the sheet.
constexpr const char* kFrontalisFibres =
    "fibres: harmonic, origin: 'box:-100,-300,1598,100,0,1700', insertion: 'box:-100,-300,1400,100,0,1548'";
constexpr const char* kNurbsFibres = "nurbs: {0}.nurbs";

const MuscleSource kMuscles[] = {
    {"frontalis_left", "FMA46760", kFrontalisFibres},     {"frontalis_right", "FMA46759", kFrontalisFibres},
    {"procerus_left", "FMA55611", kNurbsFibres},          {"procerus_right", "FMA55610", kNurbsFibres},
    {"corrugator_left", "FMA46797", kNurbsFibres},        {"corrugator_right", "FMA46796", kNurbsFibres},
    {"orbicularis_oculi_left", "FMA46786", kNurbsFibres}, {"orbicularis_oculi_right", "FMA46785", kNurbsFibres},
};

/// A tissue point is in front of the forehead when the bone's outward normal nearest to it has n_y < −kFacing.
constexpr double kFacing = 0.25;

/// Signed distance to the box [low, high] for points inside it (negative) and a bound outside.
double boxDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& low, const Eigen::Vector3d& high) {
  return std::max((low - p).maxCoeff(), (p - high).maxCoeff());
}

/// The distance grid's value at a world point, trilinear.
double sampleDistance(const openvdb::FloatGrid& grid, const Eigen::Vector3d& p) {
  const auto accessor = grid.getConstAccessor();
  const openvdb::Vec3d index = grid.worldToIndex(openvdb::Vec3d(p.x(), p.y(), p.z()));
  return openvdb::tools::BoxSampler::sample(accessor, index);
}

/// Fairs the outer skin's part of `tissue` (triangles `outer`) along the bone distance's gradient, so that
/// the skin keeps its distance from the bone to within skinFairingOffset while its terraces smooth out:
/// the offset of the bone, a BodyParts3D mesh segmented from CT slices, keeps the slices' ridges, and
/// marching cubes adds voxel-scale relief. The vertices of the skin's rim and the ring inside it stay,
/// so the skin still meets the cut faces where it did.
void fairOuterSkin(SurfaceMesh& tissue, const std::vector<std::int32_t>& outer, const openvdb::FloatGrid& bone,
                   const ForeheadOptions& o) {
  if (o.skinFairing == 0) return;
  const std::size_t n = tissue.vertices.size();
  std::vector<bool> isOuter(tissue.triangles.size(), false), rim(n, false);
  for (std::int32_t f : outer) isOuter[f] = true;
  std::vector<bool> onSkin(n, false);
  for (std::size_t f = 0; f < tissue.triangles.size(); ++f)
    for (std::int32_t v : tissue.triangles[f]) (isOuter[f] ? onSkin : rim)[v] = true;
  // The ring inside the rim stays too.
  std::vector<bool> fixed = rim;
  for (const auto& t : tissue.triangles)
    if (rim[t[0]] || rim[t[1]] || rim[t[2]])
      for (std::int32_t v : t) fixed[v] = true;
  std::vector<bool> movable(n, false);
  std::vector<Eigen::Vector3d> directions(n, Eigen::Vector3d::Zero());
  const double h = o.voxel;
  double before = 0.0;
  for (std::size_t v = 0; v < n; ++v) {
    if (!onSkin[v] || fixed[v]) continue;
    const Eigen::Vector3d& p = tissue.vertices[v];
    Eigen::Vector3d gradient;
    for (int a = 0; a < 3; ++a) {
      Eigen::Vector3d step = Eigen::Vector3d::Zero();
      step[a] = h;
      gradient[a] = sampleDistance(bone, p + step) - sampleDistance(bone, p - step);
    }
    if (!(gradient.norm() > 0.0)) continue;
    movable[v] = true;
    directions[v] = gradient.normalized();
    before = std::max(before, std::abs(sampleDistance(bone, p) - o.thickness));
  }
  // Far below any real edge (about h), far above the pairs marching cubes leaves a few 1e-6 mm apart.
  const double weldDistance = 0.01 * h;
  const FairingResult result =
      fairAlongDirections(tissue, movable, directions, o.skinFairing, o.skinFairingOffset, weldDistance);
  double after = 0.0;
  for (std::size_t v = 0; v < n; ++v)
    if (movable[v]) after = std::max(after, std::abs(sampleDistance(bone, tissue.vertices[v]) - o.thickness));
  logInfo(
      "outer skin faired ({} pairs of Taubin steps along the bone distance's gradient): {} vertices moved ({} with a vertex "
      "closer than {} mm), by {:.3f} mm at most ({} held at {} mm, {} vertex step pairs taken back that would have "
      "turned a triangle over); their distance from the bone is within {:.3f} mm "
      "of {} mm ({:.3f} before)",
      o.skinFairing, result.moved, result.welded, weldDistance, result.largestOffset, result.clamped,
      o.skinFairingOffset, result.heldBack, after, o.thickness, before);
}

/// The largest connected piece of a BodyParts3D muscle mesh (the others are fragments of a few triangles).
SurfaceMesh cleanMuscle(const std::filesystem::path& file, const std::string& name) {
  const SurfaceMesh mesh = loadSurfaceMesh(file, name);
  requireClosed(mesh);
  const auto components = triangleComponents(mesh);
  SurfaceMesh main = subMesh(mesh, components.front(), name);
  main.file = file;
  requireClosed(main);
  canonicalise(main);
  std::size_t dropped = 0;
  for (std::size_t c = 1; c < components.size(); ++c) dropped += components[c].size();
  logInfo("{}: {} triangles, kept the largest of {} pieces ({} triangles; {} dropped), volume {:.0f} mm³", name,
          mesh.triangles.size(), components.size(), main.triangles.size(), dropped, enclosedVolume(main));
  return main;
}

std::string vector3(const Eigen::Vector3d& v) { return fmt::format("[{:.2f}, {:.2f}, {:.2f}]", v.x(), v.y(), v.z()); }

/// model.yaml (layered) or model-single-layer.yaml: the same but for the layers section and the skin
/// volume's material. The side cut faces below the galea are rigid (nodes outside [rigidLow, rigidHigh]
/// in x), the rest of them and the top and back ones held by the scalp's elastic anchor.
std::string modelDescription(const ForeheadOptions& o, const Eigen::Vector3d& rigidLow,
                             const Eigen::Vector3d& rigidHigh, const ScalpAnchor& scalp, bool layered) {
  std::string text = fmt::format(
      "# The forehead of issue 9 from BodyParts3D meshes (README.md), written by\n"
      "# hexflesh-prepare-example forehead (prepare.sh). Soft tissue {0} mm thick in front of the frontal bone,\n"
      "# the frontalis, procerus, corrugator supercilii and orbicularis oculi on each side (their NURBS fitted\n"
      "# by prepare.sh), and the galea aponeurotica that the top of the frontalis inserts into; the tissue slides\n"
      "# over the bone, is held at the side cut faces and elastically, by the scalp, at the top one.\n"
      "{1}"
      "units: {{length: mm, time: ms, mass: g}}\n\n"
      "surfaces:\n"
      "  tissue: tissue.ply\n"
      "  skin_outer: skin_outer.ply\n"
      "  bone: frontal_bone.ply\n"
      "  galea: galea.ply\n",
      o.thickness, layered ? "" : "# Single-layer variant: no layers, the whole skin volume one material (dermis).\n");
  for (const auto& m : kMuscles) text += fmt::format("  {0}: {0}.ply\n", m.name);
  text += fmt::format("\nvolumes:\n  - {{name: skin, level: 0, surfaces: [tissue], material: {}}}\n",
                      layered ? "hypodermis" : "dermis");
  for (const auto& m : kMuscles)
    text += fmt::format(
        "  - name: {0}\n    level: 1\n    surfaces: [{0}]\n    material: muscle\n"
        "    muscle: {{max_active_stress: 0.3, {1}}}\n",
        m.name, fmt::format(fmt::runtime(m.fibres), m.name));
  text += "  - {name: galea, level: 1, surfaces: [galea], material: tendon}\n\n";
  text += fmt::format("grid:\n  voxel_size: {}\n  samples_per_axis: {}\n  min_inside_fraction: 0.5\n\n", o.modelVoxel,
                      o.samples);
  if (layered)
    text +=
        "# The skin layers of the paper (section 4.2, Table 1), measured from the outer skin surface: the\n"
        "# stratum corneum as the epidermis of the surface elements, the dermis 1.8 mm below it, the\n"
        "# hypodermis (the skin volume's own material) the rest down to the bone.\n"
        "layers:\n  volume: skin\n  outer_surface: skin_outer\n"
        "  epidermis: {material: stratum_corneum, thickness: 0.02}\n"
        "  layers:\n    - {name: dermis, material: dermis, start_depth: 0.02, thickness: 1.8}\n\n";
  // The temples: nodes beyond the tissue's x bounds below the galea. The scalp: the rest of the side faces
  // and the nodes within a millimetre (the coarsest grid the example runs at) of the top (z) and back (y)
  // crop planes, which cut the tissue where it goes on over the vault: node planes lie up to a voxel
  // inside the crop, so a tighter bound misses them.
  const Eigen::Vector3d rightLow(rigidLow.x() - 100.0, rigidLow.y(), rigidLow.z());
  const Eigen::Vector3d rightHigh(rigidLow.x(), o.back + 100.0, o.galeaBottom);
  const Eigen::Vector3d leftLow(rigidHigh.x(), rigidLow.y(), rigidLow.z());
  const Eigen::Vector3d leftHigh(rigidHigh.x() + 100.0, o.back + 100.0, o.galeaBottom);
  const Eigen::Vector3d scalpLow(rigidLow.x(), rigidLow.y(), rigidLow.z());
  const Eigen::Vector3d scalpHigh(rigidHigh.x(), o.back - 1.0, o.top - 1.0);
  text += fmt::format(
      "# The tissue slides over the frontal bone (section 4.4). Below the galea the nodes of the side faces, where\n"
      "# the forehead was cut out of the head, are rigid, standing in for the temples. Above it, and on the top\n"
      "# and back faces, the scalp goes on: the galea aponeurotica runs over the vault to the occipitalis, which\n"
      "# holds it. An elastic anchor stands in for that path (README.md, \"The\n"
      "# frontalis's anchor\"; hexflesh-prepare-example derives it from the BodyParts3D meshes): the galea, tendon\n"
      "# (E {:.3g} MPa) {:.1f} mm thick over {:.1f} mm of the vault in the midline, in series with the relaxed\n"
      "# occipitalis bellies (muscle, E {:.3g} MPa) {:.2f} mm thick, {:.1f} mm long and {:.1f} mm wide together,\n"
      "# which take the force of the cut's {:.1f} mm; spread over the cut face's {:.1f} mm: {:.4g} MPa/mm.\n"
      "# The brows (the bottom face) are free: the frontalis inserts into their skin, and the lax eyelid skin\n"
      "# below does not hold them, so they rise when it contracts.\n"
      "boundary:\n  surfaces:\n    - {{surface: bone, kind: sliding, placement: external, max_angle: 90}}\n"
      "  rigid_regions:\n    - {{name: right_temple, box: {{min: {}, max: {}}}}}\n"
      "    - {{name: left_temple, box: {{min: {}, max: {}}}}}\n"
      "  elastic_anchors:\n    - {{name: scalp, outside_box: {{min: {}, max: {}}}, stiffness: {:.4g}}}\n\n"
      "visual_surfaces: [skin_outer]\n",
      scalp.tendonModulus, scalp.galeaThickness, scalp.galeaLength, scalp.muscleModulus, scalp.occipitalisThickness,
      scalp.occipitalisLength, scalp.occipitalisWidth, scalp.cutWidth, scalp.tissueThickness, scalp.stiffness,
      vector3(rightLow), vector3(rightHigh), vector3(leftLow), vector3(leftHigh), vector3(scalpLow), vector3(scalpHigh),
      scalp.stiffness);
  return text;
}

}  // namespace

void ForeheadOptions::check() const {
  if (!(thickness > 0.0)) throw Error("--thickness must be positive");
  if (!(voxel > 0.0 && voxel <= 0.1 * thickness))
    throw Error("--voxel must be positive and at most a tenth of --thickness");
  if (!(adaptivity >= 0.0 && adaptivity <= 1.0)) throw Error("--adaptivity must lie in [0, 1]");
  if (!(halfWidth > 0.0 && top > bottom)) throw Error("the crop box is empty (--half-width, --bottom, --top)");
  if (!(galeaOuter > galeaInner && galeaInner >= 0.0 && galeaOuter < thickness))
    throw Error("the galea needs 0 <= --galea-inner < --galea-outer < --thickness");
  if (!(galeaBottom > bottom && galeaBottom < top)) throw Error("--galea-bottom must lie between --bottom and --top");
  if (!(rigidInset >= 0.0 && rigidInset < halfWidth)) throw Error("--rigid-inset must lie in [0, --half-width)");
  if (!(modelVoxel > 0.0)) throw Error("--model-voxel must be positive");
  if (samples < 1 || samples > 64) throw Error("--samples must lie in [1, 64]");
  if (skinFairing < 0 || skinFairing > 10000) throw Error("--skin-fairing must lie in [0, 10000]");
  if (!(skinFairingOffset >= 0.0 && skinFairingOffset <= thickness / 10))
    throw Error("--skin-fairing-offset must lie in [0, --thickness / 10]");
}

int prepareForehead(const ForeheadOptions& o) {
  o.check();
  Stopwatch clock;
  std::filesystem::create_directories(o.output);
  AtomicOutput output;
  auto writeMesh = [&](const SurfaceMesh& mesh, const std::string& file) {
    writeBinaryPly(mesh, output.add(o.output / file));
    logInfo("wrote {}: {} vertices, {} triangles", file, mesh.vertices.size(), mesh.triangles.size());
  };

  SurfaceMesh bone = loadSurfaceMesh(o.source / "FMA52734.stl", "frontal_bone");
  requireClosed(bone);
  const double T = o.thickness, h = o.voxel;
  const auto boneGrid = meshDistanceGrid(bone, h, T + 4.0 * h, 4.0 * h);
  const Eigen::Vector3d boneLow = vertexBounds(bone).min();
  // The crop box; its front lies beyond any tissue, so that the outer skin is never cut.
  const Eigen::Vector3d low(o.midline - o.halfWidth, boneLow.y() - T - 4.0, o.bottom);
  const Eigen::Vector3d high(o.midline + o.halfWidth, o.back, o.top);
  logInfo("frontal bone: {} triangles; crop box x [{:.2f}, {:.2f}], y <= {:.2f}, z [{:.2f}, {:.2f}]",
          bone.triangles.size(), low.x(), high.x(), high.y(), low.z(), high.z());

  // Tissue: within T in front of the bone and inside the crop box. The bone is a plate, not a closed
  // skull, so this also holds a layer on its endocranial side; only the piece connected to a point in
  // front of the midline forehead is kept.
  DenseField tissue = DenseField::covering(low, high, h, 4);
  const auto& boneTree = boneGrid->tree();
  // In front: the bone surface nearest to the point faces forward (its normal, the distance's gradient, is
  // at least ~15 degrees off the vertical towards -y), which leaves out the orbits under the brow ridge.
  // Scaled to about a distance (mm) so that marching cubes places that cut between voxels sensibly.
  auto facing = [&](const openvdb::Coord& c) {
    const auto g = [&](int axis) {
      openvdb::Coord a = c, b = c;
      a[axis] += 1;
      b[axis] -= 1;
      return double(boneTree.getValue(a) - boneTree.getValue(b));
    };
    const Eigen::Vector3d gradient(g(0), g(1), g(2));
    const double norm = gradient.norm();
    return norm > 0.0 ? 4.0 * (gradient.y() / norm + kFacing) : 0.0;
  };
  tissue.fill([&](const openvdb::Coord& c, const Eigen::Vector3d& p) {
    const double d = boneTree.getValue(c);
    return float(std::max({-d, d - T, boxDistance(p, low, high), facing(c)}));
  });
  openvdb::Coord seed(int(std::lround(o.midline / h)), tissue.lo.y(), int(std::lround(0.5 * (o.bottom + o.top) / h)));
  while (seed.y() < tissue.hi.y() && !(tissue.values[tissue.index(seed)] < 0.0f)) seed.y() += 1;
  const std::vector<bool> front = connectedInside(tissue, seed);
  std::int64_t inside = 0, kept = 0;
  for (std::int64_t k = 0; k < tissue.size(); ++k) {
    inside += tissue.values[k] < 0.0f;
    kept += front[k];
  }
  if (kept == 0) throw Error("no tissue in front of the frontal bone at the midline: check --midline and the crop box");
  logInfo("tissue voxels: {} within {} mm of the bone in the crop box, {} of them in front ({:.1f} cm³ dropped behind)",
          inside, T, kept, double(inside - kept) * h * h * h * 1e-3);
  SurfaceMesh tissueMesh = levelSetMesh(tissue, front, o.adaptivity, "tissue");
  logInfo("tissue mesh: volume {:.0f} mm³ (voxels {:.0f} mm³)", enclosedVolume(tissueMesh), double(kept) * h * h * h);

  // The outer skin: the tissue surface's triangles where the offset (d = T) bounds it, rather than the
  // bone (d = 0) or a cut face.
  SurfaceMesh skin;
  {
    std::vector<std::int32_t> outer;
    double worst = 0.0;
    for (std::int32_t f = 0; f < std::int32_t(tissueMesh.triangles.size()); ++f) {
      const auto& t = tissueMesh.triangles[f];
      const Eigen::Vector3d c =
          (tissueMesh.vertices[t[0]] + tissueMesh.vertices[t[1]] + tissueMesh.vertices[t[2]]) / 3.0;
      const double d = sampleDistance(*boneGrid, c);
      const openvdb::Coord nearest(int(std::lround(c.x() / h)), int(std::lround(c.y() / h)),
                                   int(std::lround(c.z() / h)));
      if (d - T >= -d && d - T >= boxDistance(c, low, high) && d - T >= facing(nearest)) {
        outer.push_back(f);
        worst = std::max(worst, std::abs(d - T));
      }
    }
    logInfo("outer skin: {} triangles, their centres {:.3f} mm from the offset at most", outer.size(), worst);
    fairOuterSkin(tissueMesh, outer, *boneGrid, o);
    skin = subMesh(tissueMesh, outer, "skin_outer");
    canonicalise(skin);
    canonicalise(tissueMesh);
  }

  // The galea aponeurotica: a sheet from galeaInner to galeaOuter in front of the bone above galeaBottom,
  // overlapping the top of the frontalis and reaching the top cut face, where the tissue is held.
  DenseField galea(tissue.lo, tissue.hi, h);
  galea.fill([&](const openvdb::Coord& c, const Eigen::Vector3d& p) {
    const double d = boneTree.getValue(c);
    return float(
        std::max({o.galeaInner - d, d - o.galeaOuter, o.galeaBottom - p.z(), boxDistance(p, low, high), facing(c)}));
  });
  const SurfaceMesh galeaMesh = levelSetMesh(galea, front, o.adaptivity, "galea");
  logInfo("galea: volume {:.0f} mm³", enclosedVolume(galeaMesh));

  // The bone surface the tissue slides over: the bone's triangles within 1.5 mm of the kept tissue.
  SurfaceMesh boneNear;
  {
    const int reach = int(std::ceil(1.5 / h));
    std::vector<std::int32_t> near;
    for (std::int32_t f = 0; f < std::int32_t(bone.triangles.size()); ++f) {
      const auto& t = bone.triangles[f];
      const Eigen::Vector3d c = (bone.vertices[t[0]] + bone.vertices[t[1]] + bone.vertices[t[2]]) / (3.0 * h);
      const openvdb::Coord centre(int(std::lround(c.x())), int(std::lround(c.y())), int(std::lround(c.z())));
      bool close = false;
      for (int dz = -reach; dz <= reach && !close; ++dz)
        for (int dy = -reach; dy <= reach && !close; ++dy)
          for (int dx = -reach; dx <= reach && !close; ++dx) {
            const openvdb::Coord n = centre.offsetBy(dx, dy, dz);
            close = tissue.contains(n) && front[tissue.index(n)];
          }
      if (close) near.push_back(f);
    }
    boneNear = subMesh(bone, near, "frontal_bone");
    canonicalise(boneNear);
  }

  writeMesh(tissueMesh, "tissue.ply");
  writeMesh(skin, "skin_outer.ply");
  writeMesh(galeaMesh, "galea.ply");
  writeMesh(boneNear, "frontal_bone.ply");
  for (const auto& source : kMuscles)
    writeMesh(cleanMuscle(o.source / (std::string(source.fma) + ".stl"), source.name),
              std::string(source.name) + ".ply");

  // The rigid box: the tissue's bounds (the grid's origin lies on their lowest corner) shrunk by the inset,
  // except in front and below (the skin and the brows are free), so that the first layer of nodes of each
  // side cut face lies outside it (modelDescription takes its x bounds). Adaptive meshing moves the cut faces' vertices
  // by a fraction of a voxel, so the crop box itself would miss some.
  const Eigen::AlignedBox3d tissueBounds = vertexBounds(tissueMesh);
  const Eigen::Vector3d inset = Eigen::Vector3d::Constant(o.rigidInset);
  Eigen::Vector3d rigidLow = tissueBounds.min() + inset;
  rigidLow.y() = low.y() - 10.0;
  rigidLow.z() = low.z() - 10.0;
  const Eigen::Vector3d rigidHigh = tissueBounds.max() - inset;
  const ScalpAnchor scalp =
      deriveScalpAnchor(o.source, o.midline, o.top, 2.0 * o.halfWidth, o.thickness, o.galeaOuter - o.galeaInner);
  for (const bool layered : {true, false}) {
    std::ofstream(output.add(o.output / (layered ? "model.yaml" : "model-single-layer.yaml")))
        << modelDescription(o, rigidLow, rigidHigh, scalp, layered);
  }
  output.commit();
  logInfo("wrote {} in {:.1f} s", o.output.string(), clock.seconds());
  return 0;
}

}  // namespace hexflesh::prepare
