#include "hexflesh/fit-muscle/NurbsFitMuscleTube.h"

#include <fmt/core.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>

#include "hexflesh/fit-muscle/BSplineLeastSquares.h"
#include "hexflesh/nurbs/NurbsBasis.h"
#include "hexflesh/util/Error.h"
#include "hexflesh/util/Log.h"

namespace hexflesh {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A polyline parametrised by arc length.
class Polyline {
 public:
  explicit Polyline(std::vector<Eigen::Vector3d> points) : points_(std::move(points)) {
    lengths_.push_back(0.0);
    for (std::size_t i = 1; i < points_.size(); ++i)
      lengths_.push_back(lengths_.back() + (points_[i] - points_[i - 1]).norm());
  }
  double length() const { return lengths_.back(); }
  Eigen::Vector3d at(double s) const {
    s = std::min(std::max(s, 0.0), length());
    std::size_t i = 1;
    while (i + 1 < points_.size() && lengths_[i] < s) ++i;
    const double segment = lengths_[i] - lengths_[i - 1];
    const double t = segment > 0.0 ? (s - lengths_[i - 1]) / segment : 0.0;
    return points_[i - 1] + t * (points_[i] - points_[i - 1]);
  }
  // Direction across [s - h, s + h]: smooths the corners of a polyline of section centres.
  Eigen::Vector3d tangent(double s, double h) const {
    const Eigen::Vector3d chord = at(s + h) - at(s - h);
    return chord.normalized();
  }

 private:
  std::vector<Eigen::Vector3d> points_;
  std::vector<double> lengths_;
};

struct Segment2 {
  Eigen::Vector2d a, b;
};

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// The mesh cut by the plane through `origin` with normal `normal`, in the plane coordinates (axisX,
// axisY). Vertices on the plane count as in front of it (a consistent symbolic perturbation), so that
// a plane through a vertex or an edge neither loses nor doubles a crossing. Segments are oriented by
// the triangle orientation (normal x face normal), so closed loops of one surface turn the same way.
std::vector<Segment2> cutMesh(const SurfaceMesh& mesh, const Eigen::Vector3d& origin, const Eigen::Vector3d& normal,
                              const Eigen::Vector3d& axisX, const Eigen::Vector3d& axisY) {
  std::vector<Segment2> segments;
  for (const auto& triangle : mesh.triangles) {
    Eigen::Vector3d corner[3];
    double distance[3];
    int front = 0;
    for (int c = 0; c < 3; ++c) {
      corner[c] = mesh.vertices[static_cast<std::size_t>(triangle[c])];
      distance[c] = (corner[c] - origin).dot(normal);
      front += distance[c] >= 0.0;
    }
    if (front == 0 || front == 3) continue;
    Eigen::Vector3d crossing[2];
    int found = 0;
    for (int c = 0; c < 3 && found < 2; ++c) {
      int from = c, to = (c + 1) % 3;
      if ((distance[from] >= 0.0) == (distance[to] >= 0.0)) continue;
      // From the lower vertex index, so that the two triangles of an edge compute the bitwise same
      // crossing and the section's loops have no gaps for a ray to slip through.
      if (triangle[from] > triangle[to]) std::swap(from, to);
      const double t = distance[from] / (distance[from] - distance[to]);
      crossing[found++] = corner[from] + t * (corner[to] - corner[from]);
    }
    const Eigen::Vector3d faceNormal = (corner[1] - corner[0]).cross(corner[2] - corner[0]);
    if ((crossing[1] - crossing[0]).dot(normal.cross(faceNormal)) < 0.0) std::swap(crossing[0], crossing[1]);
    auto project = [&](const Eigen::Vector3d& p) {
      return Eigen::Vector2d((p - origin).dot(axisX), (p - origin).dot(axisY));
    };
    segments.push_back({project(crossing[0]), project(crossing[1])});
  }
  return segments;
}

// Crossings of the ray from `centre` along `direction` with the section: their count and the nearest
// distance. A segment crosses the ray's line when its ends lie on different sides, the side of a point
// being a function of the point alone (on the line counts as left), so where the ray passes exactly
// through the end two segments share (bitwise, see cutMesh) exactly one of them counts.
void rayCrossings(const std::vector<Segment2>& segments, const Eigen::Vector2d& centre,
                  const Eigen::Vector2d& direction, double& nearest, int& count) {
  nearest = std::numeric_limits<double>::infinity();
  count = 0;
  for (const auto& segment : segments) {
    const bool aLeft = cross2(direction, segment.a - centre) >= 0.0;
    const bool bLeft = cross2(direction, segment.b - centre) >= 0.0;
    if (aLeft == bLeft) continue;
    const Eigen::Vector2d edge = segment.b - segment.a;
    const double t = cross2(segment.a - centre, edge) / cross2(direction, edge);
    if (t > 0.0) {
      ++count;
      nearest = std::min(nearest, t);
    }
  }
}

// The signed area enclosed by a section's oriented loops, and its first moment (area x centroid).
double sectionAreaAndMoment(const std::vector<Segment2>& segments, Eigen::Vector2d& moment) {
  double area = 0.0;
  moment = Eigen::Vector2d::Zero();
  for (const auto& segment : segments) {
    const double c = cross2(segment.a, segment.b);
    area += 0.5 * c;
    moment += (segment.a + segment.b) * c / 6.0;
  }
  return area;
}

// Step 1: the given centre line, or the principal axis of the surface (area-weighted PCA) across the
// mesh's extent. Records the initial axis in `found`.
std::vector<Eigen::Vector3d> initialCentreLine(const SurfaceMesh& mesh, const std::string& where,
                                               const std::vector<Eigen::Vector3d>& centreLine,
                                               FitMuscleTubeReport& found) {
  double area = 0.0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]], &c = mesh.vertices[t[2]];
    const double triangleArea = 0.5 * (b - a).cross(c - a).norm();
    area += triangleArea;
    centroid += triangleArea * (a + b + c) / 3.0;
  }
  if (!(area > 0.0)) throw Error(where + ": the mesh has zero area");
  centroid /= area;
  found.initialAxisPoint = centroid;
  if (!centreLine.empty()) {
    if (centreLine.size() < 2) throw Error(where + ": the centre line needs at least 2 points");
    found.initialAxisDirection = (centreLine[1] - centreLine[0]).normalized();
    return centreLine;
  }
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]], &c = mesh.vertices[t[2]];
    const double triangleArea = 0.5 * (b - a).cross(c - a).norm();
    // Exact second moment of the triangle (uniform density) about the centroid.
    const Eigen::Vector3d d[3] = {a - centroid, b - centroid, c - centroid};
    const Eigen::Vector3d sum = d[0] + d[1] + d[2];
    Eigen::Matrix3d moment = sum * sum.transpose();
    for (const auto& v : d) moment += v * v.transpose();
    covariance += triangleArea / 12.0 * moment;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  Eigen::Vector3d axis = solver.eigenvectors().col(2);
  // Deterministic sign: the largest component positive.
  Eigen::Index largest = 0;
  axis.cwiseAbs().maxCoeff(&largest);
  if (axis[largest] < 0.0) axis = -axis;
  double low = std::numeric_limits<double>::infinity(), high = -low;
  for (const auto& v : mesh.vertices) {
    const double t = (v - centroid).dot(axis);
    low = std::min(low, t);
    high = std::max(high, t);
  }
  found.initialAxisDirection = axis;
  logInfo("{}: principal axis ({:.4f}, {:.4f}, {:.4f}) through ({:.3f}, {:.3f}, {:.3f}), {:.2f} mm long", mesh.name,
          axis.x(), axis.y(), axis.z(), centroid.x(), centroid.y(), centroid.z(), high - low);
  return {centroid + low * axis, centroid + high * axis};
}

// One pass of step 2: the cross-sections perpendicular to a centre line.
struct CrossSections {
  double length = 0.0;                    ///< of the centre line they were cut along, mm
  std::vector<double> arc;                ///< #stations positions along that line, mm
  std::vector<Eigen::Vector3d> tangents;  ///< #stations section normals
  std::vector<Eigen::Vector3d> centres;   ///< #stations area centroids
  std::vector<double> meanRadii;          ///< #stations mean ray lengths
  std::vector<Eigen::Vector3d> hits;      ///< #stations x #rays nearest crossings, station-major
  std::string failure;                    ///< why a section could not be used; empty when all could
};

CrossSections cutCrossSections(const SurfaceMesh& mesh, const std::string& where, const Polyline& polyline,
                               const FitMuscleTubeOptions& options, int pass, Progress& progress) {
  const int stations = options.stations, rays = options.rays;
  CrossSections sections;
  const double length = sections.length = polyline.length();
  if (!(length > 0.0)) throw Error(where + ": the centre line has zero length");
  const double first = options.endInset * length, last = (1.0 - options.endInset) * length;
  const double spacing = (last - first) / (stations - 1);
  // Rotation-minimising frame (projection of the previous frame axis), so rows do not twist.
  Eigen::Vector3d axisX = Eigen::Vector3d::Zero();
  sections.arc.resize(stations);
  sections.tangents.resize(stations);
  sections.centres.resize(stations);
  sections.meanRadii.resize(stations);
  sections.hits.resize(static_cast<std::size_t>(stations) * rays);
  for (int k = 0; k < stations; ++k) {
    const double s = sections.arc[k] = first + k * spacing;
    const Eigen::Vector3d origin = polyline.at(s);
    const Eigen::Vector3d tangent = polyline.tangent(s, 0.5 * spacing);
    sections.tangents[k] = tangent;
    if (k == 0) {
      Eigen::Index smallest = 0;
      tangent.cwiseAbs().minCoeff(&smallest);
      const Eigen::Vector3d seed = Eigen::Vector3d::Unit(smallest);
      axisX = (seed - seed.dot(tangent) * tangent).normalized();
    } else {
      axisX = (axisX - axisX.dot(tangent) * tangent).normalized();
    }
    const Eigen::Vector3d axisY = tangent.cross(axisX);
    const auto segments = cutMesh(mesh, origin, tangent, axisX, axisY);
    Eigen::Vector2d moment;
    const double sectionArea = sectionAreaAndMoment(segments, moment);
    const std::string station = fmt::format("{}: cross-section {} of {} ({:.2f} mm along the centre line, pass {})",
                                            where, k + 1, stations, s, pass + 1);
    if (segments.empty() || std::abs(sectionArea) <= 1e-12 * length * length) {
      sections.failure = station + " is empty: the plane misses the mesh; give a centre line (--centre-line)";
      return sections;
    }
    const Eigen::Vector2d centre = moment / sectionArea;
    double radiusSum = 0.0;
    for (int m = 0; m < rays; ++m) {
      const double angle = 2.0 * kPi * m / rays;
      const Eigen::Vector2d direction(std::cos(angle), std::sin(angle));
      double distance = 0.0;
      int crossings = 0;
      rayCrossings(segments, centre, direction, distance, crossings);
      if (crossings % 2 == 0) {
        sections.failure = fmt::format(
            "{}: its centre lies outside the section (ray {} crosses it {} times); the plane "
            "cuts the muscle more than once or the mesh is open; give a centre line (--centre-line)",
            station, m, crossings);
        return sections;
      }
      const Eigen::Vector2d hit = centre + distance * direction;
      sections.hits[static_cast<std::size_t>(k) * rays + m] = origin + hit.x() * axisX + hit.y() * axisY;
      radiusSum += distance;
    }
    sections.centres[k] = origin + centre.x() * axisX + centre.y() * axisY;
    sections.meanRadii[k] = radiusSum / rays;
    progress.advance();
  }
  return sections;
}

// Step 3: the next pass's centre line. The section centres, except near the ends, where a plane that
// is not yet perpendicular to the muscle cuts through its tip and drags the centroid off (and the next
// plane with it): there the line continues the quadratic through the nearest interior centres. Then it
// is extended to the extremes of the mesh along its end tangents.
std::vector<Eigen::Vector3d> refinedCentreLine(const SurfaceMesh& mesh, const CrossSections& sections) {
  const int stations = static_cast<int>(sections.centres.size());
  const std::vector<double>& stationArc = sections.arc;
  const double length = sections.length;
  const int endStations = std::min((stations - 3) / 2, static_cast<int>(std::ceil(0.1 * stations)));
  const int fitStations = std::min(8, stations - 2 * endStations);
  std::vector<Eigen::Vector3d> guide = sections.centres;
  Eigen::Vector3d endTangent[2];
  for (int end = 0; end < 2 && endStations > 0 && fitStations >= 3; ++end) {
    Eigen::MatrixXd design(fitStations, 3), data(fitStations, 3);
    const int firstFit = end == 0 ? endStations : stations - endStations - fitStations;
    const double reference = stationArc[end == 0 ? endStations : stations - endStations - 1];
    for (int f = 0; f < fitStations; ++f) {
      const double t = (stationArc[firstFit + f] - reference) / length;
      design.row(f) << 1.0, t, t * t;
      data.row(f) = sections.centres[firstFit + f].transpose();
    }
    const Eigen::MatrixXd coefficients = leastSquares(design, data);  // 3 x 3: rows 1, t, t^2
    auto curve = [&](double t) {
      return Eigen::Vector3d((coefficients.row(0) + t * coefficients.row(1) + t * t * coefficients.row(2)).transpose());
    };
    for (int e = 0; e < endStations; ++e) {
      const int k = end == 0 ? e : stations - 1 - e;
      guide[k] = curve((stationArc[k] - reference) / length);
    }
    const int k = end == 0 ? 0 : stations - 1;
    const double t = (stationArc[k] - reference) / length;
    endTangent[end] = (coefficients.row(1) + 2.0 * t * coefficients.row(2)).transpose().normalized();
  }
  if (!(endStations > 0 && fitStations >= 3)) {
    endTangent[0] = sections.tangents.front();
    endTangent[1] = sections.tangents.back();
  }
  double before = 0.0, after = 0.0;
  for (const auto& v : mesh.vertices) {
    before = std::max(before, (guide.front() - v).dot(endTangent[0]));
    after = std::max(after, (v - guide.back()).dot(endTangent[1]));
  }
  std::vector<Eigen::Vector3d> line;
  line.push_back(guide.front() - before * endTangent[0]);
  line.insert(line.end(), guide.begin(), guide.end());
  line.push_back(guide.back() + after * endTangent[1]);
  return line;
}

// Steps 1 to 3: the cross-sections of the last pass that succeeded.
CrossSections findCrossSections(const SurfaceMesh& mesh, const std::string& where, const FitMuscleTubeOptions& options,
                                const std::vector<Eigen::Vector3d>& centreLine, FitMuscleTubeReport& found) {
  std::vector<Eigen::Vector3d> line = initialCentreLine(mesh, where, centreLine, found);
  Progress progress(fmt::format("{}: cross-sections", mesh.name),
                    static_cast<std::uint64_t>(options.stations) * (options.refinementPasses + 1));
  CrossSections kept;
  for (int pass = 0; pass <= options.refinementPasses; ++pass) {
    CrossSections sections = cutCrossSections(mesh, where, Polyline(line), options, pass, progress);
    if (!sections.failure.empty()) {
      // A refinement pass that fails keeps the sections of the pass before, which all succeeded.
      if (pass == 0) throw Error(sections.failure);
      logWarning("{}; keeping the cross-sections of pass {}", sections.failure, pass);
      break;
    }
    kept = std::move(sections);
    if (pass == options.refinementPasses) break;
    line = refinedCentreLine(mesh, kept);
  }
  progress.finish();
  return kept;
}

// Step 4: least-squares fit, around (periodic, at equal angle parameters) then along (clamped, at the
// chord-length parameters of the section centres).
struct TubeFit {
  NurbsSurface surface;
  std::vector<double> angleParameters;    ///< #rays u of the rays
  std::vector<double> stationParameters;  ///< #stations v of the sections
};

TubeFit fitTubeSurface(const std::string& name, const FitMuscleTubeOptions& options, const CrossSections& sections) {
  const int stations = options.stations, rays = options.rays;
  const int around = options.controlPointsAround, p = options.degreeAround;
  const int rows = options.controlRowsAlong, q = options.degreeAlong;
  TubeFit fit;
  NurbsSurface& surface = fit.surface;
  surface.name = name;
  surface.degrees = {p, q};
  surface.counts = {around + p, rows};
  surface.knots[0] = periodicUniformKnots(around, p);
  surface.knots[1] = clampedUniformKnots(rows, q);
  surface.closedDirection = 0;
  surface.alongDirection = 1;
  std::vector<double>& angles = fit.angleParameters;
  angles.resize(rays);
  for (int m = 0; m < rays; ++m) angles[m] = static_cast<double>(m) / rays;
  const Eigen::MatrixXd aroundDesign = designMatrix(surface.knots[0], p, around + p, angles, around);
  Eigen::MatrixXd rowData(stations, 3 * around);  // station k: the distinct control points of its row
  for (int k = 0; k < stations; ++k) {
    Eigen::MatrixXd points(rays, 3);
    for (int m = 0; m < rays; ++m) points.row(m) = sections.hits[static_cast<std::size_t>(k) * rays + m].transpose();
    const Eigen::MatrixXd control = leastSquares(aroundDesign, points);  // around x 3
    for (int i = 0; i < around; ++i) rowData.block(k, 3 * i, 1, 3) = control.row(i);
  }
  std::vector<double>& stationParameters = fit.stationParameters;
  stationParameters.assign(stations, 0.0);
  for (int k = 1; k < stations; ++k)
    stationParameters[k] = stationParameters[k - 1] + (sections.centres[k] - sections.centres[k - 1]).norm();
  for (int k = 0; k < stations; ++k) stationParameters[k] /= stationParameters.back();
  const Eigen::MatrixXd alongDesign = designMatrix(surface.knots[1], q, rows, stationParameters, rows);
  const Eigen::MatrixXd net = leastSquares(alongDesign, rowData);  // rows x 3*around
  surface.controlPoints.resize(static_cast<std::size_t>(surface.counts[0]) * rows);
  surface.weights.assign(surface.controlPoints.size(), 1.0);
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < around + p; ++i)
      surface.controlPoints[surface.index(i, j)] = net.block(j, 3 * (i % around), 1, 3).transpose();
  return fit;
}

// The fit's deviation from the ray hits it was fitted to, each at its own parameters.
void measureFitDeviation(const TubeFit& fit, const CrossSections& sections, FitMuscleTubeReport& found) {
  const std::size_t rays = fit.angleParameters.size(), stations = fit.stationParameters.size();
  double maxDeviation = 0.0, sumSquares = 0.0;
  for (std::size_t k = 0; k < stations; ++k)
    for (std::size_t m = 0; m < rays; ++m) {
      Eigen::Vector3d point;
      evaluateNurbsSurface(fit.surface, Eigen::Vector2d(fit.angleParameters[m], fit.stationParameters[k]), point);
      const double deviation = (point - sections.hits[k * rays + m]).norm();
      maxDeviation = std::max(maxDeviation, deviation);
      sumSquares += deviation * deviation;
    }
  found.maxFitDeviation = maxDeviation;
  found.rmsFitDeviation = std::sqrt(sumSquares / (static_cast<double>(stations) * rays));
}

}  // namespace

void FitMuscleTubeOptions::check() const {
  auto require = [](bool ok, const std::string& message) {
    if (!ok) throw Error(message);
  };
  require(degreeAround >= 1 && degreeAround <= kMaxNurbsDegree,
          fmt::format("--degree-around {} must be in 1..{}", degreeAround, kMaxNurbsDegree));
  require(degreeAlong >= 1 && degreeAlong <= kMaxNurbsDegree,
          fmt::format("--degree-along {} must be in 1..{}", degreeAlong, kMaxNurbsDegree));
  require(controlPointsAround >= degreeAround + 1,
          fmt::format("--around {} must be at least --degree-around + 1 = {}", controlPointsAround, degreeAround + 1));
  require(rays >= controlPointsAround,
          fmt::format("--rays {} must be at least --around {}", rays, controlPointsAround));
  require(controlRowsAlong >= degreeAlong + 1,
          fmt::format("--rows {} must be at least --degree-along + 1 = {}", controlRowsAlong, degreeAlong + 1));
  require(stations >= controlRowsAlong,
          fmt::format("--stations {} must be at least --rows {}", stations, controlRowsAlong));
  require(endInset >= 0.0 && endInset < 0.5, fmt::format("--end-inset {} must be in [0, 0.5)", endInset));
  require(refinementPasses >= 0 && refinementPasses <= 20,
          fmt::format("--refinement-passes {} must be in 0..20", refinementPasses));
}

NurbsSurface fitNurbsMuscleTube(const SurfaceMesh& mesh, const FitMuscleTubeOptions& options,
                                const std::vector<Eigen::Vector3d>& centreLine, FitMuscleTubeReport* report) {
  options.check();
  const std::string where = fmt::format("muscle '{}' ({})", mesh.name, mesh.file.string());
  if (mesh.triangles.empty()) throw Error(where + ": the mesh has no triangles");
  FitMuscleTubeReport localReport;
  FitMuscleTubeReport& found = report ? *report : localReport;
  const CrossSections sections = findCrossSections(mesh, where, options, centreLine, found);
  TubeFit fit = fitTubeSurface(mesh.name, options, sections);
  checkNurbsSurface(fit.surface, where + ": fitted surface");
  measureFitDeviation(fit, sections, found);
  found.sectionCentres = sections.centres;
  found.sectionMeanRadii = sections.meanRadii;
  return std::move(fit.surface);
}

}  // namespace hexflesh
