// Paths: the curves a formation follows, as one small value type (docs/paths.md).
//
// A Path is a directed planar curve parametrized by its arc length sigma [m], built as a chain of pieces of
// constant curvature (lines, arcs) or linearly varying curvature (clothoids) - the plan view of OpenDRIVE
// road geometry. The team's *base path* Gamma is one Path; each robot follows a *parallel* of it at a
// lateral offset d (ParallelPath), so that one shared progress coordinate, the base path's sigma, measures
// the whole formation. Kinds: a circle (the paper's), a line, an arc, and waypoints smoothed into a curve
// by rounding each corner with clothoid-arc-clothoid blends of a given smallest radius (curvature
// continuous; tangent continuous only when the blend has no clothoid, `transition: 0`).
//
// Conventions: SI units, angles in radians, REP-103 (x forward, y left); curvature is signed, positive
// turning left; an offset is positive to the left of the direction of travel. Headings are *continuous*
// along the path (not wrapped): on a closed path the heading at sigma + length is the heading at sigma plus
// the path's total turning. On a closed path sigma may run past one lap (it is unwrapped, like a polar
// angle); an open path is extended beyond its ends along its end tangents, so every point of the plane has
// a projection.
//
// Inputs: definitions (points, radii, lengths). Outputs: frames (point, tangent, curvature) at sigma,
// projections of points with a hint, parallel curves, polylines for drawing. Immutable once built; pure
// functions of their arguments (deterministic).
#pragma once
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace formsim::path {

struct Point {
  double x = 0.0;
  double y = 0.0;
};

// The path at one arc coordinate: position [m], tangent direction [rad] (continuous, not wrapped) and
// signed curvature [1/m].
struct Frame {
  double x = 0.0;
  double y = 0.0;
  double heading = 0.0;
  double curvature = 0.0;
};

// One piece: a line (curvature 0), an arc (constant curvature k0 = k1 != 0) or a clothoid (curvature
// linear in arc length from k0 to k1).
struct Piece {
  enum class Type { kLine, kArc, kClothoid };
  Type type = Type::kLine;
  double s0 = 0.0;      // arc coordinate of its start on the path [m]
  double length = 0.0;  // [m], > 0
  double x0 = 0.0, y0 = 0.0, heading0 = 0.0;  // its start point [m] and tangent [rad]
  double k0 = 0.0, k1 = 0.0;                  // curvature at its start and end [1/m]
  double CurvatureAt(double u) const { return k0 + (k1 - k0) * (u / length); }  // u in [0, length] from its start
  double HeadingAt(double u) const { return heading0 + k0 * u + 0.5 * (k1 - k0) / length * u * u; }
};

enum class Kind { kCircle, kLine, kArc, kWaypoints };
const char* ToString(Kind k);

// A polyline smoothed into a path: every interior corner (every corner of a closed polygon) rounded with
// a blend whose smallest radius of curvature is its corner radius [m]. `transition` in [0, 1] is the share
// of the corner's turning taken by two clothoids (curvature ramping from 0 to 1/radius and back): 0 is a
// circular arc (tangent continuous, the curvature jumps), 1 two clothoids meeting at the apex, in between a
// clothoid-arc-clothoid blend (curvature continuous for any transition > 0).
struct WaypointsSpec {
  std::vector<Point> points;          // at least 2 (3 when closed); no two consecutive equal
  bool closed = false;                // the last point joins the first
  std::vector<double> corner_radius;  // one for every corner, or one for all [m], > 0
  double transition = 0.5;
};

// A problem with a WaypointsSpec: the waypoint it concerns (-1: the whole spec) and what is wrong.
struct WaypointsProblem {
  int point = -1;
  std::string message;
};
// Every problem with `spec` (empty when Path::Waypoints can build it).
std::vector<WaypointsProblem> CheckWaypoints(const WaypointsSpec& spec);

// A value at a place of the path: the value and where, sigma [m].
struct ValueAt {
  double value = 0.0;
  double sigma = 0.0;
};

class Path {
 public:
  Path() = default;
  // A circle of `radius` [m] > 0 about `center`, counter-clockwise unless `clockwise`; sigma = 0 at the
  // point on the +x side of the centre (sigma = R x polar angle counter-clockwise).
  static Path Circle(Point center, double radius, bool clockwise = false);
  // A segment from `start` in direction `heading` [rad] of `length` [m] > 0.
  static Path Line(Point start, double heading, double length);
  // An arc of `radius` [m] > 0 about `center`, from polar angle `start_angle` [rad] through `sweep` [rad]
  // (positive counter-clockwise, |sweep| in (0, 2 pi)).
  static Path Arc(Point center, double radius, double start_angle, double sweep);
  // Waypoints (CheckWaypoints(spec) must be empty; an invalid spec aborts). sigma = 0 at the first point
  // (open) or where the path leaves the corner at the first point (closed).
  static Path Waypoints(const WaypointsSpec& spec);
  // A chain of pieces as given (each one's start point and heading; s0 is recomputed), of kind kWaypoints.
  // For C++ programs that build their own tracks; the pieces should join (tangent-continuous).
  static Path FromPieces(std::vector<Piece> pieces, bool closed);

  Kind kind() const { return kind_; }
  bool closed() const { return closed_; }
  double length() const { return length_; }               // [m] (one lap when closed)
  double turning() const { return turning_; }             // heading(length) - heading(0) [rad]
  std::span<const Piece> pieces() const { return pieces_; }
  bool empty() const { return pieces_.empty(); }

  // The frame at arc coordinate `sigma` [m] (any value: laps on a closed path, the end tangents beyond the
  // ends of an open one).
  Frame At(double sigma) const;
  // Heading [rad] and curvature [1/m] at sigma (as At).
  double HeadingAt(double sigma) const;
  double CurvatureAt(double sigma) const;
  // The mean curvature over [a, b] [1/m]: (heading(b) - heading(a)) / (b - a); CurvatureAt(a) when a == b.
  double MeanCurvature(double a, double b) const;
  // Constant curvature along the whole path (a circle, an arc, a line): its curvature. Beyond the ends of an
  // open path the extension is straight, which this does not count.
  bool ConstantCurvature() const;
  // Whether the curvature is one constant over [a, b] (a <= b, any sigma: laps, extensions) and, if so, that
  // constant [1/m] in `k`: a stretch of lines, of one arc, of a circle.
  bool ConstantCurvatureOver(double a, double b, double* k) const;
  // The largest and the smallest signed curvature on the path (beyond its ends it is 0 and not counted).
  ValueAt MaxCurvature() const;
  ValueAt MinCurvature() const;

  // The arc coordinate of the point of the path nearest to `q` within kProjectionWindowM of `hint` [m] (NaN:
  // over the whole path). On a closed path the result is on the hint's lap (continuous from one call to the
  // next as the point moves); at exactly equal distances the one nearer the hint wins.
  double Project(Point q, double hint) const;

  // A polyline through the parallel at `offset` [m], points at most `max_chord_error` [m] off the curve
  // (and at least one per `max_step` [m]); one lap for a closed path (the first point not repeated).
  std::vector<Point> Polyline(double offset, double max_chord_error = 0.002, double max_step = 0.5) const;
  // Axis-aligned bounds of the parallel at `offset` [m]: {min, max}.
  std::pair<Point, Point> Bounds(double offset) const;

  // The circle a kCircle path is: centre [m], radius [m], direction.
  Point center() const { return center_; }
  double radius() const { return radius_; }
  bool clockwise() const { return clockwise_; }

  // A one-line description for logs and reports ("circle r=2 m about (0, 0), ccw", "waypoints: 5 points,
  // closed, 24.3 m").
  std::string Describe() const;

  // The search window of Project around its hint [m]: more than a robot moves between two projections, far
  // less than the length of any loop a formation drives.
  static constexpr double kProjectionWindowM = 3.0;

 private:
  void Finish();  // lengths, turning, clothoid knots
  const Piece& PieceAt(double s_in_lap, std::size_t* index = nullptr) const;
  Frame PieceFrame(std::size_t i, double u) const;
  double ProjectInRange(Point q, double lo, double hi, double hint) const;

  Kind kind_ = Kind::kLine;
  bool closed_ = false;
  double length_ = 0.0, turning_ = 0.0;
  std::vector<Piece> pieces_;
  // Clothoid pieces: positions at knots u = j h from their start, for evaluation by one short quadrature.
  struct Knots {
    double h = 0.0;
    std::vector<Point> p;
  };
  std::vector<Knots> knots_;  // one per piece (empty for lines and arcs)
  Point center_;
  double radius_ = 0.0;
  bool clockwise_ = false;
};

// Where a point projects onto a robot's path (ParallelPath::Project).
struct Foot {
  double sigma = 0.0;      // progress: the base path's arc coordinate of the foot [m] (unwrapped on closed paths)
  double arc = 0.0;        // the arc coordinate along this path of the foot [m]
  double x = 0.0, y = 0.0; // the foot on this path [m]
  double heading = 0.0;    // its tangent in the direction of travel [rad], continuous (not wrapped)
  double curvature = 0.0;  // of this path at the foot [1/m]
  double radius = std::numeric_limits<double>::infinity();  // this path's radius of curvature there, 1/|curvature| [m]
  double lateral = 0.0;    // signed distance of the point from this path, left positive [m]
  // Signed radius of curvature of the parallel through the point itself (positive turning left; +inf on
  // straights; on a circle its distance from the centre, negative clockwise) [m].
  double turn_radius = std::numeric_limits<double>::infinity();
  // Pass back as the next projection's hint: the path's own parameter at the foot (on a circle the unwrapped
  // polar angle about its centre [rad], otherwise sigma [m]).
  double param = 0.0;
};

// A robot's path: the parallel of a base path at lateral offset d [m], left of the direction of travel
// positive (1 - curvature x d > 0 everywhere: no cusp; the scenario checks it). On a circle of radius R it
// is the concentric circle of radius R - d (counter-clockwise; R + d clockwise). Cheap to copy: the base is
// shared.
class ParallelPath {
 public:
  ParallelPath() = default;
  ParallelPath(std::shared_ptr<const Path> base, double offset);
  // The circle of `radius` [m] concentric with the circle `base` (the paper's form, R_i given): its offset is
  // R - radius (counter-clockwise) or radius - R (clockwise), and its radius is kept exactly as given.
  static ParallelPath Concentric(std::shared_ptr<const Path> base, double radius);

  const Path& base() const { return *base_; }
  const std::shared_ptr<const Path>& base_ptr() const { return base_; }
  double offset() const { return offset_; }
  // On a circle: its radius [m] (0 otherwise).
  double circle_radius() const { return circle_radius_; }

  // The frame of this path abeam base coordinate sigma: point, tangent (as the base's), curvature k/(1 - k d).
  Frame At(double sigma) const;
  // Arc length along this path from base coordinate 0 to sigma [m]: sigma - d (heading(sigma) - heading(0)).
  double Arc(double sigma) const;
  // Metres of this path per metre of base path at sigma: 1 - k(sigma) d [-].
  double SpeedRatio(double sigma) const;
  // The smallest SpeedRatio over the path and where (<= 0: the parallel has a cusp there).
  ValueAt MinSpeedRatio() const;

  // The projection of `q` [m]: the foot of the perpendicular through q to the base (near the hint: the
  // `param` of the previous Foot; NaN: over the whole path), carried to this path along the normal.
  Foot Project(Point q, double hint_param) const;

 private:
  std::shared_ptr<const Path> base_;
  double offset_ = 0.0;
  double circle_radius_ = 0.0;  // circles: R_i [m]
  double circle_scale_ = 1.0;   // circles: R / R_i
};

// sigma_a - sigma_b for two points on parallels `a`, `b` of one base path, given their projections' arcs and
// progress (Foot::arc, Foot::sigma) [m]: the formation's separation measured along the base path. On concentric
// circles it is computed as the paper's eq. 10 reads, R (s_a / R_a - s_b / R_b), which is sigma_a - sigma_b to
// rounding (and how formsim has always measured the paper's worlds, so their results do not move by a bit).
double ProgressDifference(const ParallelPath& a, double arc_a, double sigma_a, const ParallelPath& b, double arc_b,
                          double sigma_b);

}  // namespace formsim::path
