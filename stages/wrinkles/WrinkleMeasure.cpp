#include "hexflesh/wrinkles/WrinkleMeasure.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "hexflesh/util/Error.h"

namespace hexflesh {
namespace {

/// The low-pass's weights reach this many σ (beyond, exp(−12.5) < 4e-6).
constexpr double kLowPassReach = 5;

std::string formatVector(const Eigen::Vector3d& v) { return fmt::format("{},{},{}", v.x(), v.y(), v.z()); }

/// Where the line through a point of the (across, up) plane, running along `outward`, meets the surface
/// last on its way in (the outermost hit).
struct SurfaceHit {
  std::int32_t triangle;
  Eigen::Vector3d barycentric;
};

/// The rest surface projected onto the (across, up) plane and binned into a uniform grid of cells, so
/// that a profile sample tests only the triangles whose projected bounding box covers its cell.
class ProjectedSurface {
 public:
  ProjectedSurface(const SurfaceMesh& mesh, const WrinkleFrame& frame) : mesh_(mesh) {
    projected_.reserve(mesh.vertices.size());
    for (const auto& p : mesh.vertices)
      projected_.push_back({p.dot(frame.across), p.dot(frame.up), p.dot(frame.outward)});
    low_ = {std::numeric_limits<double>::max(), std::numeric_limits<double>::max()};
    Eigen::Vector2d high = -low_;
    for (const auto& q : projected_) {
      low_ = low_.cwiseMin(q.head<2>());
      high = high.cwiseMax(q.head<2>());
    }
    // About two triangles per cell on a surface that covers its box.
    const Eigen::Vector2d size = (high - low_).cwiseMax(1e-9);
    const double cell = std::sqrt(size.x() * size.y() / std::max<double>(1.0, mesh.triangles.size() / 2.0));
    for (int a = 0; a < 2; ++a) cells_[a] = std::clamp(int(std::ceil(size[a] / cell)), 1, 2048);
    cellSize_ = size.cwiseQuotient(Eigen::Vector2d(cells_[0], cells_[1]));

    // Two passes (count, then fill) keep each cell's triangles in index order.
    const auto forEachCell = [&](std::size_t t, const auto& visit) {
      const auto [c0, c1] = cellRange(mesh.triangles[t]);
      for (int j = c0[1]; j <= c1[1]; ++j)
        for (int i = c0[0]; i <= c1[0]; ++i) visit(std::size_t(j) * cells_[0] + i);
    };
    start_.assign(std::size_t(cells_[0]) * cells_[1] + 1, 0);
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) forEachCell(t, [&](std::size_t c) { ++start_[c + 1]; });
    for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    entries_.resize(std::size_t(start_.back()));
    std::vector<std::int64_t> next(start_.begin(), start_.end() - 1);
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
      forEachCell(t, [&](std::size_t c) { entries_[std::size_t(next[c]++)] = std::int32_t(t); });
  }

  /// The outermost hit of the line at (a, u); among equally high hits (a line through a shared edge) the
  /// triangle of lowest index, so the answer does not depend on anything but the mesh.
  std::optional<SurfaceHit> outermost(double a, double u) const {
    const Eigen::Vector2d p(a, u);
    const Eigen::Vector2d cellPosition = (p - low_).cwiseQuotient(cellSize_);
    const int i = int(std::floor(cellPosition.x())), j = int(std::floor(cellPosition.y()));
    // A point on the box's high edge belongs to the last cell.
    const int ci = std::min(i, cells_[0] - 1), cj = std::min(j, cells_[1] - 1);
    if (i < 0 || j < 0 || i > cells_[0] || j > cells_[1]) return std::nullopt;
    const std::size_t c = std::size_t(cj) * cells_[0] + ci;
    std::optional<SurfaceHit> best;
    double bestHeight = -std::numeric_limits<double>::infinity();
    for (std::int64_t e = start_[c]; e < start_[c + 1]; ++e) {
      const std::int32_t t = entries_[std::size_t(e)];
      const auto& tri = mesh_.triangles[std::size_t(t)];
      const Eigen::Vector3d &qa = projected_[tri[0]], &qb = projected_[tri[1]], &qc = projected_[tri[2]];
      const Eigen::Vector2d ab = (qb - qa).head<2>(), ac = (qc - qa).head<2>(), ap = p - qa.head<2>();
      const double area = ab.x() * ac.y() - ab.y() * ac.x();
      const double scale = ab.squaredNorm() + ac.squaredNorm();
      if (std::abs(area) <= 1e-12 * scale) continue;  // seen edge-on: the line runs along it
      const double l1 = (ap.x() * ac.y() - ap.y() * ac.x()) / area;
      const double l2 = (ab.x() * ap.y() - ab.y() * ap.x()) / area;
      const double l0 = 1.0 - l1 - l2;
      // A small tolerance so that a line through a shared edge is never missed by both triangles.
      constexpr double kInside = -1e-9;
      if (l0 < kInside || l1 < kInside || l2 < kInside) continue;
      const double height = l0 * qa.z() + l1 * qb.z() + l2 * qc.z();
      if (height > bestHeight) {
        bestHeight = height;
        best = SurfaceHit{t, Eigen::Vector3d(l0, l1, l2)};
      }
    }
    return best;
  }

  const Eigen::Vector2d& low() const { return low_; }
  Eigen::Vector2d high() const { return low_ + cellSize_.cwiseProduct(Eigen::Vector2d(cells_[0], cells_[1])); }

 private:
  std::pair<std::array<int, 2>, std::array<int, 2>> cellRange(const std::array<std::int32_t, 3>& tri) const {
    Eigen::Vector2d lo = projected_[tri[0]].head<2>(), hi = lo;
    for (int k = 1; k < 3; ++k) {
      lo = lo.cwiseMin(projected_[tri[k]].head<2>());
      hi = hi.cwiseMax(projected_[tri[k]].head<2>());
    }
    // Widened by the inside tolerance's worth, so that a point on a cell edge finds the triangle.
    const Eigen::Vector2d pad = 1e-9 * cellSize_;
    std::array<int, 2> c0, c1;
    for (int a = 0; a < 2; ++a) {
      c0[a] = std::clamp(int(std::floor((lo[a] - pad[a] - low_[a]) / cellSize_[a])), 0, cells_[a] - 1);
      c1[a] = std::clamp(int(std::floor((hi[a] + pad[a] - low_[a]) / cellSize_[a])), 0, cells_[a] - 1);
    }
    return {c0, c1};
  }

  const SurfaceMesh& mesh_;
  std::vector<Eigen::Vector3d> projected_;  ///< (across, up, outward) coordinates of each vertex
  Eigen::Vector2d low_, cellSize_;
  std::array<int, 2> cells_{};
  std::vector<std::int64_t> start_;    ///< cell c's triangles are entries start_[c] … start_[c + 1] − 1
  std::vector<std::int32_t> entries_;  ///< triangles per cell
};

/// Area-weighted vertex normals, in the mesh's own orientation.
std::vector<Eigen::Vector3d> vertexNormals(const SurfaceMesh& mesh) {
  std::vector<Eigen::Vector3d> normals(mesh.vertices.size(), Eigen::Vector3d::Zero());
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d n =
        (mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]);
    for (int k = 0; k < 3; ++k) normals[t[k]] += n;
  }
  return normals;
}

void requireSameTopology(const SurfaceMesh& rest, const SurfaceMesh& deformed) {
  const auto mismatch = [&](const std::string& what) {
    return Error(
        fmt::format("{} and {}: {}; the deformed surface must be a frame of the rest surface (same vertices "
                    "in the same order, same triangles)",
                    rest.file.string(), deformed.file.string(), what));
  };
  if (rest.vertices.size() != deformed.vertices.size())
    throw mismatch(fmt::format("{} vertices against {}", rest.vertices.size(), deformed.vertices.size()));
  if (rest.triangles.size() != deformed.triangles.size())
    throw mismatch(fmt::format("{} triangles against {}", rest.triangles.size(), deformed.triangles.size()));
  for (std::size_t t = 0; t < rest.triangles.size(); ++t)
    if (rest.triangles[t] != deformed.triangles[t]) throw mismatch(fmt::format("triangle {} differs", t));
}

void addTerrace(TerraceRelief& terraces, double relief);

/// One sample of a profile that hit the rest surface.
struct ProfileSample {
  double at;                  ///< coordinate along the profile's direction
  Eigen::Vector3d rest;       ///< rest position
  double normalDisplacement;  ///< (deformed − rest) · rest normal
  double upDisplacement;      ///< (deformed − rest) · up (read on vertical profiles only)
  bool inRegion;              ///< whether a furrow here counts (the samples beyond only steady the low-pass)
};

struct ProfileSpacing {
  double sum = 0;
  int count = 0;
};

class ProfileSampler {
 public:
  ProfileSampler(const SurfaceMesh& rest, const SurfaceMesh& deformed, const WrinkleFrame& frame,
                 const WrinkleOptions& options)
      : rest_(rest),
        deformed_(deformed),
        frame_(frame),
        options_(options),
        surface_(rest, frame),
        normals_(vertexNormals(rest)) {}

  const ProjectedSurface& surface() const { return surface_; }

  /// The sample at (a, u) of the (across, up) plane, if the line there hits the rest surface.
  std::optional<ProfileSample> sample(double a, double u, double at, bool inRectangle) const {
    const std::optional<SurfaceHit> hit = surface_.outermost(a, u);
    if (!hit) return std::nullopt;
    const auto& tri = rest_.triangles[std::size_t(hit->triangle)];
    Eigen::Vector3d restPoint = Eigen::Vector3d::Zero(), deformedPoint = Eigen::Vector3d::Zero(),
                    normal = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {
      restPoint += hit->barycentric[k] * rest_.vertices[tri[k]];
      deformedPoint += hit->barycentric[k] * deformed_.vertices[tri[k]];
      normal += hit->barycentric[k] * normals_[tri[k]];
    }
    const bool inRegion =
        inRectangle && (!options_.region || ((restPoint.array() >= options_.region->low.array()).all() &&
                                             (restPoint.array() <= options_.region->high.array()).all()));
    if (normal.squaredNorm() == 0.0)  // vertex normals that cancel: the facet's own normal
      normal = (rest_.vertices[tri[1]] - rest_.vertices[tri[0]]).cross(rest_.vertices[tri[2]] - rest_.vertices[tri[0]]);
    normal.normalize();
    // The outermost hit of a consistently oriented surface faces the ray's origin, so turning the normal
    // to face `outward` makes either orientation of the mesh read a bulge as positive.
    if (normal.dot(frame_.outward) < 0) normal = -normal;
    const Eigen::Vector3d displacement = deformedPoint - restPoint;
    return ProfileSample{at, restPoint, displacement.dot(normal), displacement.dot(frame_.up), inRegion};
  }

  /// Samples the line at `position` across, from `low` to `high` along the direction (vertical: along up),
  /// and on beyond both ends by the low-pass's reach where the surface goes on, so that a furrow next to the
  /// region's edge is filtered as one in its middle is.
  WrinkleProfile measure(bool vertical, double position, double low, double high, ProfileSpacing& spacing) const {
    WrinkleProfile profile;
    profile.position = position;
    const int count = int(std::floor((high - low) / options_.spacing + 1e-9)) + 1;
    const int beyond = int(std::ceil(kLowPassReach * options_.lowPassSigma() / options_.spacing));
    std::vector<ProfileSample> stretch;
    const auto analyse = [&] {
      if (stretch.size() >= 3) analyseStretch(vertical, stretch, profile, spacing);
      stretch.clear();
    };
    for (int j = -beyond; j < count + beyond; ++j) {
      const double at = low + j * options_.spacing;
      const bool inRectangle = j >= 0 && j < count;
      const std::optional<ProfileSample> s =
          vertical ? sample(position, at, at, inRectangle) : sample(at, position, at, inRectangle);
      if (!s) {
        analyse();
        continue;
      }
      stretch.push_back(*s);
    }
    analyse();
    return profile;
  }

 private:
  void analyseStretch(bool vertical, const std::vector<ProfileSample>& stretch, WrinkleProfile& profile,
                      ProfileSpacing& spacing) const {
    std::vector<double> arc(stretch.size(), 0.0), displacement(stretch.size());
    int inRegion = 0;
    for (std::size_t j = 0; j < stretch.size(); ++j) {
      if (j > 0) {
        arc[j] = arc[j - 1] + (stretch[j].rest - stretch[j - 1].rest).norm();
        if (stretch[j].inRegion && stretch[j - 1].inRegion) profile.sampledLength += arc[j] - arc[j - 1];
      }
      displacement[j] = stretch[j].normalDisplacement;
      if (stretch[j].inRegion) {
        ++inRegion;
        profile.maxNormalDisplacement = std::max(profile.maxNormalDisplacement, std::abs(displacement[j]));
      }
    }
    if (inRegion == 0) return;
    ++profile.stretches;
    profile.samples += inRegion;
    std::vector<double> residual = highPassProfile(arc, displacement, options_.lowPassSigma());
    if (options_.minWavelength > 0) {
      // Band-pass: low-pass(short) − low-pass(window) = high-pass(window) − high-pass(short).
      const std::vector<double> shortRelief = highPassProfile(arc, displacement, options_.shortPassSigma());
      for (std::size_t j = 0; j < residual.size(); ++j) residual[j] -= shortRelief[j];
      std::vector<double> height(stretch.size());
      for (std::size_t j = 0; j < stretch.size(); ++j) height[j] = stretch[j].rest.dot(frame_.outward);
      const std::vector<double> restRelief = highPassProfile(arc, height, options_.shortPassSigma());
      for (std::size_t j = 0; j < stretch.size(); ++j)
        if (stretch[j].inRegion) {
          addTerrace(profile.restTerraces, restRelief[j]);
          addTerrace(profile.motionTerraces, shortRelief[j]);
        }
    }
    std::optional<double> previousArc;
    for (const ProfileDip& dip : findProfileDips(residual, options_.minDepth)) {
      const ProfileSample& s = stretch[std::size_t(dip.sample)];
      if (!s.inRegion) continue;
      const double at = arc[std::size_t(dip.sample)];
      profile.furrows.push_back(Furrow{s.at, at, s.rest, dip.depth});
      if (previousArc) {
        spacing.sum += at - *previousArc;
        ++spacing.count;
      }
      previousArc = at;
    }
    if (vertical) addVerticalMotion(stretch, arc, profile);
  }

  /// Adds a stretch of a vertical profile (one with samples in the region) to its VerticalMotion. The
  /// stretches come bottom to top and the samples of each too, so the first crossing found is the lowest.
  void addVerticalMotion(const std::vector<ProfileSample>& stretch, const std::vector<double>& arc,
                         WrinkleProfile& profile) const {
    std::vector<double> up(stretch.size());
    for (std::size_t j = 0; j < stretch.size(); ++j) up[j] = stretch[j].upDisplacement;
    // The gross part is the window's low-pass (the signal less the window's high-pass), which leaves out
    // what the furrow finder keeps: a furrow's own up-and-down relief then cannot make the motion change
    // sign, and a linear trend stays exactly as it is.
    const std::vector<double> relief = highPassProfile(arc, up, options_.lowPassSigma());
    bool first = !profile.verticalMotion;
    VerticalMotion& motion = first ? profile.verticalMotion.emplace() : *profile.verticalMotion;
    std::optional<double> below;  // the gross motion at the previous sample, if that lies in the region too
    for (std::size_t j = 0; j < stretch.size(); ++j) {
      if (!stretch[j].inRegion) {
        below.reset();
        continue;
      }
      const double gross = up[j] - relief[j];
      if (first) {
        motion.bottom = motion.max = motion.min = gross;
        first = false;
      }
      motion.top = gross;
      motion.max = std::max(motion.max, gross);
      motion.min = std::min(motion.min, gross);
      if (below && *below > 0 && gross <= 0) {
        ++motion.crossings;
        if (!motion.convergence)
          motion.convergence = stretch[j - 1].at + (stretch[j].at - stretch[j - 1].at) * *below / (*below - gross);
      }
      below = gross;
    }
  }

  const SurfaceMesh& rest_;
  const SurfaceMesh& deformed_;
  const WrinkleFrame& frame_;
  const WrinkleOptions& options_;
  ProjectedSurface surface_;
  std::vector<Eigen::Vector3d> normals_;
};

void addTerrace(TerraceRelief& terraces, double relief) {
  terraces.max = std::max(terraces.max, std::abs(relief));
  terraces.sumOfSquares += relief * relief;
  ++terraces.samples;
}

void summarise(WrinkleDirection& direction, const ProfileSpacing& spacing) {
  int withFurrow = 0;
  double depthSum = 0;
  for (const WrinkleProfile& profile : direction.profiles) {
    if (profile.stretches == 0) continue;
    ++direction.sampledProfiles;
    direction.restTerraces.add(profile.restTerraces);
    direction.motionTerraces.add(profile.motionTerraces);
    if (!profile.furrows.empty()) ++withFurrow;
    for (const Furrow& furrow : profile.furrows) {
      ++direction.furrows;
      depthSum += furrow.depth;
      direction.maxDepth = std::max(direction.maxDepth, furrow.depth);
    }
  }
  if (direction.sampledProfiles > 0) {
    direction.meanFurrows = double(direction.furrows) / direction.sampledProfiles;
    direction.shareWithFurrow = double(withFurrow) / direction.sampledProfiles;
  }
  if (direction.furrows > 0) direction.meanDepth = depthSum / direction.furrows;
  if (spacing.count > 0) direction.meanSpacing = spacing.sum / spacing.count;
}

/// The median convergence of the vertical profiles that have one, and its height in the region.
void summariseVerticalMotion(WrinkleMeasurement& m) {
  std::vector<double> convergences;
  for (const WrinkleProfile& profile : m.vertical.profiles)
    if (profile.verticalMotion && profile.verticalMotion->convergence)
      convergences.push_back(*profile.verticalMotion->convergence);
  VerticalMotionSummary& summary = m.verticalMotion;
  summary.profiles = int(convergences.size());
  if (convergences.empty()) return;
  std::sort(convergences.begin(), convergences.end());
  const std::size_t half = convergences.size() / 2;
  summary.medianConvergence =
      convergences.size() % 2 == 1 ? convergences[half] : (convergences[half - 1] + convergences[half]) / 2;
  summary.medianFraction = (*summary.medianConvergence - m.upLow) / (m.upHigh - m.upLow);
}

/// The verdict of docs/wrinkles.md: furrows run horizontally when at least half of the vertical profiles
/// cross one and vertical profiles cross at least twice as many as horizontal ones.
void judge(WrinkleMeasurement& m) {
  const WrinkleDirection &v = m.vertical, &h = m.horizontal;
  const auto numbers = fmt::format(
      "vertical profiles: {:.2f} furrows each, {:.0f}% with one or more; horizontal profiles: {:.2f} furrows each, "
      "{:.0f}% with one or more",
      v.meanFurrows, 100 * v.shareWithFurrow, h.meanFurrows, 100 * h.shareWithFurrow);
  if (v.shareWithFurrow < 0.5 && h.shareWithFurrow < 0.5) {
    m.verdict = "no_furrows";
    m.verdictLine = "no furrows: fewer than half of the profiles of either direction cross one (" + numbers + ")";
  } else if (v.shareWithFurrow >= 0.5 && v.meanFurrows >= 2 * h.meanFurrows) {
    m.verdict = "horizontal_furrows";
    m.verdictLine = fmt::format("horizontal furrows, {:.3f} mm deep on average ({})", v.meanDepth, numbers);
  } else if (h.shareWithFurrow >= 0.5 && h.meanFurrows >= 2 * v.meanFurrows) {
    m.verdict = "vertical_furrows";
    m.verdictLine = fmt::format("vertical furrows, {:.3f} mm deep on average ({})", h.meanDepth, numbers);
  } else {
    m.verdict = "mixed_furrows";
    m.verdictLine = "furrows without a dominant direction (" + numbers + ")";
  }
}

nlohmann::json optionalJson(const std::optional<double>& value) {
  return value ? nlohmann::json(*value) : nlohmann::json();
}

nlohmann::json terraceJson(const TerraceRelief& terraces, const WrinkleOptions& options) {
  if (!(options.minWavelength > 0)) return nlohmann::json();
  return {{"max", terraces.max}, {"rms", terraces.rms()}};
}

nlohmann::json directionJson(const WrinkleDirection& direction, bool vertical, const WrinkleOptions& options) {
  const char *along = vertical ? "up" : "across", *across = vertical ? "across" : "up";
  nlohmann::json profiles = nlohmann::json::array();
  for (const WrinkleProfile& p : direction.profiles) {
    nlohmann::json furrows = nlohmann::json::array();
    for (const Furrow& f : p.furrows)
      furrows.push_back(
          {{along, f.at}, {"arc", f.arc}, {"point", {f.point.x(), f.point.y(), f.point.z()}}, {"depth", f.depth}});
    nlohmann::json profile = {{across, p.position},
                              {"samples", p.samples},
                              {"stretches", p.stretches},
                              {"sampled_length", p.sampledLength},
                              {"max_normal_displacement", p.maxNormalDisplacement},
                              {"furrow_count", p.furrows.size()},
                              {"furrows", furrows}};
    if (vertical) {
      const std::optional<VerticalMotion>& v = p.verticalMotion;
      profile["vertical_motion"] = v ? nlohmann::json{{"convergence", optionalJson(v->convergence)},
                                                      {"crossings", v->crossings},
                                                      {"bottom", v->bottom},
                                                      {"top", v->top},
                                                      {"max", v->max},
                                                      {"min", v->min}}
                                     : nlohmann::json();
    }
    profiles.push_back(profile);
  }
  return {{"sampled_profiles", direction.sampledProfiles},
          {"furrows", direction.furrows},
          {"mean_furrows_per_profile", direction.meanFurrows},
          {"share_with_furrow", direction.shareWithFurrow},
          {"mean_depth", direction.meanDepth},
          {"max_depth", direction.maxDepth},
          {"mean_spacing", optionalJson(direction.meanSpacing)},
          {"terraces",
           {{"rest", terraceJson(direction.restTerraces, options)},
            {"motion", terraceJson(direction.motionTerraces, options)}}},
          {"profiles", profiles}};
}

nlohmann::json vectorJson(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

void WrinkleOptions::check() const {
  const auto direction = [](const char* name, const Eigen::Vector3d& v) {
    if (!v.allFinite() || v.norm() < 1e-12)
      throw Error(fmt::format("{} {}: must be a non-zero direction 'x,y,z'", name, formatVector(v)));
  };
  direction("--outward", outward);
  direction("--up", up);
  if (profiles < 1 || profiles > 100000)
    throw Error(fmt::format("--profiles {}: must be between 1 and 100000", profiles));
  if (!(spacing > 0) || !std::isfinite(spacing))
    throw Error(fmt::format("--spacing {}: must be a positive length (mm)", spacing));
  if (!(window >= 4 * spacing) || !std::isfinite(window))
    throw Error(
        fmt::format("--window {}: must be at least 4 × --spacing ({} mm), so that the low-pass spans "
                    "several samples",
                    window, 4 * spacing));
  if (!(minWavelength >= 0) || !(minWavelength < window) || !std::isfinite(minWavelength))
    throw Error(
        fmt::format("--min-wavelength {}: must be 0 (off) or a length below --window ({} mm)", minWavelength, window));
  if (!(minDepth > 0) || !std::isfinite(minDepth))
    throw Error(fmt::format("--min-depth {}: must be a positive depth (mm)", minDepth));
  if (!(margin >= 0) || !std::isfinite(margin))
    throw Error(fmt::format("--margin {}: must be a length of 0 or more (mm)", margin));
  if (region &&
      (!region->low.allFinite() || !region->high.allFinite() || (region->low.array() >= region->high.array()).any()))
    throw Error(fmt::format("--region {},{}: each minimum must be below its maximum", formatVector(region->low),
                            formatVector(region->high)));
}

namespace {
/// The σ of the Gaussian low-pass that keeps half of a wave of this length: exp(−2π²σ²/λ²) = 1/2.
double sigmaHalving(double wavelength) { return wavelength * std::sqrt(2.0 * std::log(2.0)) / (2.0 * M_PI); }
}  // namespace

double TerraceRelief::rms() const { return samples > 0 ? std::sqrt(sumOfSquares / samples) : 0.0; }

void TerraceRelief::add(const TerraceRelief& other) {
  max = std::max(max, other.max);
  sumOfSquares += other.sumOfSquares;
  samples += other.samples;
}

double WrinkleOptions::lowPassSigma() const { return sigmaHalving(window); }

double WrinkleOptions::shortPassSigma() const { return sigmaHalving(minWavelength); }

WrinkleFrame makeWrinkleFrame(const WrinkleOptions& options) {
  options.check();
  WrinkleFrame frame;
  frame.outward = options.outward.normalized();
  const Eigen::Vector3d up = options.up.normalized();
  const Eigen::Vector3d upOnSurface = up - up.dot(frame.outward) * frame.outward;
  if (upOnSurface.norm() < 1e-6)
    throw Error(fmt::format("--up {} is parallel to --outward {}: up must run along the surface",
                            formatVector(options.up), formatVector(options.outward)));
  frame.up = upOnSurface.normalized();
  frame.across = frame.up.cross(frame.outward);
  return frame;
}

std::vector<double> highPassProfile(const std::vector<double>& arc, const std::vector<double>& values, double sigma) {
  if (arc.size() != values.size())
    throw Error(fmt::format("highPassProfile: {} positions but {} values", arc.size(), values.size()));
  const std::size_t n = arc.size();
  const double reach = kLowPassReach * sigma, inverseTwoVariance = 1.0 / (2 * sigma * sigma);
  std::vector<double> residual(n);
  std::size_t first = 0, end = 0;
  for (std::size_t i = 0; i < n; ++i) {
    while (arc[i] - arc[first] > reach) ++first;
    while (end < n && arc[end] - arc[i] <= reach) ++end;
    double s0 = 0, s1 = 0, s2 = 0, t0 = 0, t1 = 0;
    for (std::size_t j = first; j < end; ++j) {
      const double d = arc[j] - arc[i], w = std::exp(-d * d * inverseTwoVariance);
      s0 += w;
      s1 += w * d;
      s2 += w * d * d;
      t0 += w * values[j];
      t1 += w * d * values[j];
    }
    const double determinant = s0 * s2 - s1 * s1;
    const double fit = determinant > 1e-12 * s0 * s2 ? (s2 * t0 - s1 * t1) / determinant : t0 / s0;
    residual[i] = values[i] - fit;
  }
  return residual;
}

std::vector<ProfileDip> findProfileDips(const std::vector<double>& values, double minDepth) {
  std::vector<ProfileDip> dips;
  const std::size_t n = values.size();
  std::size_t i = 1;
  while (i + 1 < n) {
    if (!(values[i] < values[i - 1])) {
      ++i;
      continue;
    }
    std::size_t last = i;  // a flat minimum: equal samples i … last
    while (last + 1 < n && values[last + 1] == values[i]) ++last;
    if (last + 1 < n && values[last + 1] > values[i]) {
      const double v = values[i];
      double leftCrest = v, rightCrest = v;
      for (std::size_t j = i; j-- > 0 && values[j] >= v;) leftCrest = std::max(leftCrest, values[j]);
      for (std::size_t j = last + 1; j < n && values[j] >= v; ++j) rightCrest = std::max(rightCrest, values[j]);
      const double depth = std::min(leftCrest, rightCrest) - v;
      if (depth >= minDepth) dips.push_back(ProfileDip{int((i + last) / 2), depth});
    }
    i = last + 1;
  }
  return dips;
}

WrinkleMeasurement measureWrinkles(const SurfaceMesh& rest, const SurfaceMesh& deformed,
                                   const WrinkleOptions& options) {
  WrinkleMeasurement m;
  m.frame = makeWrinkleFrame(options);
  requireSameTopology(rest, deformed);
  const MeshTopology topology = analyseTopology(rest);
  if (topology.inconsistentEdges > 0)
    throw Error(
        fmt::format("{}: the rest surface is not consistently oriented ({} edge(s) traversed the same way by "
                    "both of their triangles), so its normals are not defined",
                    rest.file.string(), topology.inconsistentEdges));

  const ProfileSampler sampler(rest, deformed, m.frame, options);
  if (options.region) {
    m.acrossLow = m.upLow = std::numeric_limits<double>::max();
    m.acrossHigh = m.upHigh = -std::numeric_limits<double>::max();
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d corner(c & 1 ? options.region->high.x() : options.region->low.x(),
                                   c & 2 ? options.region->high.y() : options.region->low.y(),
                                   c & 4 ? options.region->high.z() : options.region->low.z());
      m.acrossLow = std::min(m.acrossLow, corner.dot(m.frame.across));
      m.acrossHigh = std::max(m.acrossHigh, corner.dot(m.frame.across));
      m.upLow = std::min(m.upLow, corner.dot(m.frame.up));
      m.upHigh = std::max(m.upHigh, corner.dot(m.frame.up));
    }
  } else {
    const Eigen::Vector2d low = sampler.surface().low(), high = sampler.surface().high();
    m.acrossLow = low.x() + options.margin;
    m.acrossHigh = high.x() - options.margin;
    m.upLow = low.y() + options.margin;
    m.upHigh = high.y() - options.margin;
    if (m.acrossHigh - m.acrossLow < 2 * options.spacing || m.upHigh - m.upLow < 2 * options.spacing)
      throw Error(fmt::format("--margin {}: leaves nothing of {}, whose extent is {:.3g} mm across and {:.3g} mm up",
                              options.margin, rest.file.string(), high.x() - low.x(), high.y() - low.y()));
  }

  ProfileSpacing verticalSpacing, horizontalSpacing;
  for (int i = 0; i < options.profiles; ++i) {
    const double fraction = (i + 0.5) / options.profiles;
    m.vertical.profiles.push_back(sampler.measure(true, m.acrossLow + fraction * (m.acrossHigh - m.acrossLow), m.upLow,
                                                  m.upHigh, verticalSpacing));
    m.horizontal.profiles.push_back(sampler.measure(false, m.upLow + fraction * (m.upHigh - m.upLow), m.acrossLow,
                                                    m.acrossHigh, horizontalSpacing));
  }
  summarise(m.vertical, verticalSpacing);
  summarise(m.horizontal, horizontalSpacing);
  summariseVerticalMotion(m);
  if (m.vertical.sampledProfiles == 0 && m.horizontal.sampledProfiles == 0)
    throw Error(
        fmt::format("{}: no profile hits the rest surface inside the region (across {:.6g} to {:.6g} mm, up "
                    "{:.6g} to {:.6g} mm, looking against outward {})",
                    rest.file.string(), m.acrossLow, m.acrossHigh, m.upLow, m.upHigh, formatVector(options.outward)));
  judge(m);
  return m;
}

nlohmann::json wrinkleMeasurementJson(const WrinkleMeasurement& m, const WrinkleOptions& options) {
  nlohmann::json optionsJson = {{"outward", vectorJson(options.outward)},
                                {"up", vectorJson(options.up)},
                                {"profiles", options.profiles},
                                {"spacing", options.spacing},
                                {"window", options.window},
                                {"low_pass_sigma", options.lowPassSigma()},
                                {"min_wavelength", options.minWavelength},
                                {"short_pass_sigma", options.shortPassSigma()},
                                {"min_depth", options.minDepth},
                                {"margin", options.margin},
                                {"region", options.region ? nlohmann::json{{"min", vectorJson(options.region->low)},
                                                                           {"max", vectorJson(options.region->high)}}
                                                          : nlohmann::json()}};
  return {{"options", optionsJson},
          {"frame",
           {{"outward", vectorJson(m.frame.outward)},
            {"up", vectorJson(m.frame.up)},
            {"across", vectorJson(m.frame.across)}}},
          {"extent", {{"across", {m.acrossLow, m.acrossHigh}}, {"up", {m.upLow, m.upHigh}}}},
          {"vertical", directionJson(m.vertical, true, options)},
          {"horizontal", directionJson(m.horizontal, false, options)},
          {"vertical_motion",
           {{"sampled_profiles", m.vertical.sampledProfiles},
            {"profiles_with_convergence", m.verticalMotion.profiles},
            {"median_convergence", optionalJson(m.verticalMotion.medianConvergence)},
            {"median_convergence_fraction", optionalJson(m.verticalMotion.medianFraction)}}},
          {"verdict", m.verdict},
          {"verdict_line", m.verdictLine}};
}

}  // namespace hexflesh
