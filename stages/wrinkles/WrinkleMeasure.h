#pragma once
#include <Eigen/Core>

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "hexflesh/mesh/SurfaceMesh.h"

namespace hexflesh {

/// An axis-aligned box in rest coordinates, mm.
struct WrinkleRegion {
  Eigen::Vector3d low, high;
};

/// How the wrinkle measure samples and filters a surface (docs/wrinkles.md). Every length is in mm.
struct WrinkleOptions {
  Eigen::Vector3d outward{0, -1, 0};  ///< direction the skin faces (need not be unit); rays are cast against it
  Eigen::Vector3d up{0, 0, 1};        ///< "up" on the surface; its part along `outward` is dropped
  int profiles = 9;                   ///< profiles in each of the two directions
  double spacing = 0.25;              ///< mm between samples along a profile, measured across the rays
  double window = 10;        ///< mm: the wavelength the low-pass keeps half of (shorter: kept, longer: removed)
  double minWavelength = 0;  ///< mm: the wavelength a second low-pass keeps half of (shorter relief, such as
                             ///< the voxel mesh's, is removed); 0: no such low-pass
  double minDepth = 0.05;    ///< mm: a furrow is a dip at least this deep below its lower neighbouring crest
  double margin = 5;         ///< mm left out on each side of the surface's extent (default region only)
  std::optional<WrinkleRegion> region;  ///< rest-coordinate box the samples must lie in; default: extent − margin

  /// Throws Error naming the option (--outward, --up, --profiles, ...) that is out of range.
  void check() const;
  /// Standard deviation of the low-pass's Gaussian, mm: the one whose transfer function halves wavelength `window`.
  double lowPassSigma() const;
  /// The same for `minWavelength` (0 when it is 0).
  double shortPassSigma() const;
};

/// The orthonormal frame the profiles are laid out in: `outward` as given, `up` with its outward part
/// removed, across = up × outward (for outward −Y, up +Z: across = +X).
struct WrinkleFrame {
  Eigen::Vector3d outward, up, across;
};

/// @param[in] options  its outward and up directions
/// Throws Error naming --outward or --up if either is zero or they are parallel.
WrinkleFrame makeWrinkleFrame(const WrinkleOptions& options);

/// Removes the gross motion from a signal sampled along a profile: the signal minus a Gaussian-weighted
/// local linear fit (weights exp(−d²/2σ²) out to 5σ). Away from the ends the fit is the Gaussian filter,
/// whose transfer function is H(λ) = exp(−2π²σ²/λ²); at the ends the linear term keeps a linear trend
/// (a rigid tilt) from leaving a residual, which a plain weighted mean would.
/// @param[in] arc     #N increasing positions along the profile, mm
/// @param[in] values  #N values at them
/// @param[in] sigma   the Gaussian's standard deviation, mm (WrinkleOptions::lowPassSigma())
/// @return #N residuals values − low-pass(values)
std::vector<double> highPassProfile(const std::vector<double>& arc, const std::vector<double>& values, double sigma);

/// One dip of a residual profile.
struct ProfileDip {
  int sample;    ///< index of the minimum (the middle of a flat minimum)
  double depth;  ///< prominence: how far it lies below the lower of its two neighbouring crests
};

/// The local minima of a profile and their prominence, as scipy.signal.find_peaks defines it for the
/// negated signal: from a minimum, walk each way until a sample strictly lower than it or the profile's
/// end; the highest sample passed on each side is that side's crest; depth = lower crest − minimum. The
/// profile's end samples are never minima. Dips shallower than `minDepth` are left out.
/// @param[in] values    #N residuals
/// @param[in] minDepth  mm
/// @return dips in profile order
std::vector<ProfileDip> findProfileDips(const std::vector<double>& values, double minDepth);

/// A furrow found on a profile.
struct Furrow {
  double at;              ///< the profile's coordinate along its direction (up or across), mm
  double arc;             ///< rest distance along its stretch from the stretch's first sample (which may lie
                          ///< up to 5σ before the region), mm
  Eigen::Vector3d point;  ///< rest position of the furrow's deepest sample
  double depth;           ///< mm
};

/// The gross motion along `up` of one vertical profile (docs/wrinkles.md, "Vertical motion"): at each
/// sample the displacement's part along the frame's up, (deformed − rest) · up, less what the window's
/// high-pass keeps (values − highPassProfile(arc, values, lowPassSigma())), so that furrow-scale relief
/// cannot make it change sign. Only samples inside the region count.
struct VerticalMotion {
  std::optional<double> convergence;  ///< the lowest up coordinate (frame coordinate, as Furrow::at) where the
                                      ///< gross up-motion turns from positive below to zero or negative above,
                                      ///< interpolated linearly between the two samples that bracket it, mm;
                                      ///< none if it never does
  int crossings = 0;                  ///< how many such turns the profile has
  double bottom = 0, top = 0;         ///< the gross up-motion at the lowest and highest sample inside the region, mm
  double max = 0, min = 0;            ///< its largest and smallest value inside the region, mm
};

/// The relief shorter than WrinkleOptions::minWavelength, the steps a surface bound to a voxel mesh
/// shows (docs/wrinkles.md, "Terraces"): what the measure's short low-pass removes, the high-pass of σ =
/// shortPassSigma(), over the samples inside the region. Sums, so that profiles and directions add up.
struct TerraceRelief {
  double max = 0;           ///< largest |relief|, mm
  double sumOfSquares = 0;  ///< of the relief, mm²
  int samples = 0;
  /// Root mean square over the samples, mm (0 if none).
  double rms() const;
  void add(const TerraceRelief& other);
};

/// One profile line and what was found on it.
struct WrinkleProfile {
  double position = 0;               ///< the line's coordinate across its direction (across for vertical profiles), mm
  int samples = 0;                   ///< samples that hit the rest surface inside the region
  int stretches = 0;                 ///< runs of consecutive hits analysed separately (a gap splits the profile)
  double sampledLength = 0;          ///< rest arc length of the stretches inside the region, mm
  double maxNormalDisplacement = 0;  ///< largest |normal displacement| inside the region, before the high-pass, mm
  std::vector<Furrow> furrows;
  std::optional<VerticalMotion> verticalMotion;  ///< on vertical profiles with at least one stretch only
  // With minWavelength > 0 only: the rest surface's own terraces (its height along outward), and those
  // of the normal displacement (the steps the motion adds).
  TerraceRelief restTerraces, motionTerraces;
};

/// The profiles of one direction and their summary.
struct WrinkleDirection {
  std::vector<WrinkleProfile> profiles;
  int sampledProfiles = 0;  ///< profiles with at least one stretch (the summary is over these)
  int furrows = 0;
  double meanFurrows = 0;                      ///< furrows per sampled profile
  double shareWithFurrow = 0;                  ///< fraction of sampled profiles with at least one furrow
  double meanDepth = 0, maxDepth = 0;          ///< over all furrows, mm (0 if none)
  std::optional<double> meanSpacing;           ///< mean arc distance between successive furrows of a stretch, mm
  TerraceRelief restTerraces, motionTerraces;  ///< over the sampled profiles (with minWavelength > 0)
};

/// Where the vertical profiles' gross up-motion changes sign, over the sampled vertical profiles: the
/// "line of convergence" of the forehead, below which the frontalis pulls the skin up and above which down.
struct VerticalMotionSummary {
  int profiles = 0;                         ///< sampled vertical profiles with a convergence
  std::optional<double> medianConvergence;  ///< the median of their convergence coordinates, mm (none if none)
  std::optional<double> medianFraction;     ///< its height in the region: (median − upLow)/(upHigh − upLow)
};

/// What the measure found: vertical profiles run along `up` (they cross horizontal furrows), horizontal
/// ones along `across`.
struct WrinkleMeasurement {
  WrinkleFrame frame;
  double acrossLow = 0, acrossHigh = 0, upLow = 0, upHigh = 0;  ///< the region in frame coordinates, mm
  WrinkleDirection vertical, horizontal;
  VerticalMotionSummary verticalMotion;
  std::string verdict;      ///< "horizontal_furrows", "vertical_furrows", "mixed_furrows" or "no_furrows"
  std::string verdictLine;  ///< one sentence saying so, with the numbers
};

/// Measures the furrows a deformation made on a surface (docs/wrinkles.md): casts profiles against
/// `outward` onto the rest surface (over the region and 5σ beyond it where the surface goes on, so that
/// the low-pass sees past the region's edge), carries each hit's barycentric coordinates to the deformed
/// surface, high-passes the displacement along the rest normal and counts the dips inside the region; on
/// vertical profiles it also low-passes the displacement along up and finds where it changes sign.
/// @param[in] rest      rest surface; consistently oriented (either way)
/// @param[in] deformed  the same surface deformed: same vertices, in the same order, and the same triangles
/// @param[in] options   checked first
/// Throws Error naming the files if the two surfaces differ in topology, the rest one is not consistently
/// oriented, or no profile hits it inside the region.
WrinkleMeasurement measureWrinkles(const SurfaceMesh& rest, const SurfaceMesh& deformed, const WrinkleOptions& options);

/// The measurement and the options it used as JSON (the layout is in docs/wrinkles.md).
nlohmann::json wrinkleMeasurementJson(const WrinkleMeasurement& measurement, const WrinkleOptions& options);

}  // namespace hexflesh
