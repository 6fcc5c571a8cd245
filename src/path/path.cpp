// Paths as chains of lines, arcs and clothoids (path.hpp).
#include "formsim/path/path.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "formsim/core/diagnostics.hpp"
#include "formsim/core/types.hpp"

namespace formsim::path {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();

// 10-point Gauss-Legendre on [-1, 1]: exact for polynomials of degree 19, so over a clothoid sub-interval
// whose heading changes by at most kMaxKnotTurn the integral of (cos, sin) is exact to rounding.
constexpr double kGlNodes[5] = {0.1488743389816312, 0.4333953941292472, 0.6794095682990244, 0.8650633666889845,
                                0.9739065285171717};
constexpr double kGlWeights[5] = {0.2955242247147529, 0.2692667193099963, 0.2190863625159820, 0.1494513491505806,
                                  0.0666713443086881};
// Clothoid knots: at most this much turning [rad] and this much length [m] between two.
constexpr double kMaxKnotTurn = 0.1;
constexpr double kMaxKnotStep = 0.25;

// Integral of (cos, sin)(heading(w)) over w in [a, b] of piece p (a clothoid or anything else).
Point IntegrateDirection(const Piece& p, double a, double b) {
  const double mid = 0.5 * (a + b), half = 0.5 * (b - a);
  double cx = 0.0, cy = 0.0;
  for (int k = 0; k < 5; ++k) {
    for (const double sgn : {-1.0, 1.0}) {
      const double h = p.HeadingAt(mid + sgn * half * kGlNodes[k]);
      cx += kGlWeights[k] * std::cos(h);
      cy += kGlWeights[k] * std::sin(h);
    }
  }
  return {half * cx, half * cy};
}

double Dot(Point a, Point b) { return a.x * b.x + a.y * b.y; }
Point Sub(Point a, Point b) { return {a.x - b.x, a.y - b.y}; }

}  // namespace

const char* ToString(Kind k) {
  switch (k) {
    case Kind::kCircle: return "circle";
    case Kind::kLine: return "line";
    case Kind::kArc: return "arc";
    case Kind::kWaypoints: return "waypoints";
  }
  return "?";
}

Path Path::Circle(Point center, double radius, bool clockwise) {
  FORMSIM_ASSERT(radius > 0.0 && std::isfinite(radius), "Path::Circle: the radius must be positive and finite");
  Path p;
  p.kind_ = Kind::kCircle;
  p.closed_ = true;
  p.center_ = center;
  p.radius_ = radius;
  p.clockwise_ = clockwise;
  const double k = clockwise ? -1.0 / radius : 1.0 / radius;
  p.pieces_.push_back({Piece::Type::kArc, 0.0, 2.0 * kPi * radius, center.x + radius, center.y,
                       clockwise ? -0.5 * kPi : 0.5 * kPi, k, k});
  p.Finish();
  return p;
}

Path Path::Line(Point start, double heading, double length) {
  FORMSIM_ASSERT(length > 0.0 && std::isfinite(length), "Path::Line: the length must be positive and finite");
  Path p;
  p.kind_ = Kind::kLine;
  p.pieces_.push_back({Piece::Type::kLine, 0.0, length, start.x, start.y, heading, 0.0, 0.0});
  p.Finish();
  return p;
}

Path Path::Arc(Point center, double radius, double start_angle, double sweep) {
  FORMSIM_ASSERT(radius > 0.0 && std::isfinite(radius) && sweep != 0.0 && std::abs(sweep) < 2.0 * kPi,
                 "Path::Arc: needs radius > 0 and 0 < |sweep| < 2 pi");
  Path p;
  p.kind_ = Kind::kArc;
  const double dir = sweep > 0.0 ? 1.0 : -1.0;
  p.pieces_.push_back({Piece::Type::kArc, 0.0, radius * std::abs(sweep), center.x + radius * std::cos(start_angle),
                       center.y + radius * std::sin(start_angle), start_angle + dir * 0.5 * kPi, dir / radius,
                       dir / radius});
  p.Finish();
  return p;
}

void Path::Finish() {
  length_ = 0.0;
  for (Piece& pc : pieces_) {
    pc.s0 = length_;
    length_ += pc.length;
  }
  const Piece& last = pieces_.back();
  turning_ = last.HeadingAt(last.length) - pieces_.front().heading0;
  knots_.assign(pieces_.size(), {});
  for (std::size_t i = 0; i < pieces_.size(); ++i) {
    const Piece& pc = pieces_[i];
    if (pc.type != Piece::Type::kClothoid) continue;
    const double kmax = std::max(std::abs(pc.k0), std::abs(pc.k1));
    const double step = std::min(kMaxKnotStep, kmax > 0.0 ? kMaxKnotTurn / kmax : kMaxKnotStep);
    const auto n = static_cast<std::size_t>(std::max(1.0, std::ceil(pc.length / step)));
    Knots& kn = knots_[i];
    kn.h = pc.length / static_cast<double>(n);
    kn.p.resize(n + 1);
    kn.p[0] = {pc.x0, pc.y0};
    for (std::size_t j = 1; j <= n; ++j) {
      const Point d = IntegrateDirection(pc, static_cast<double>(j - 1) * kn.h, static_cast<double>(j) * kn.h);
      kn.p[j] = {kn.p[j - 1].x + d.x, kn.p[j - 1].y + d.y};
    }
  }
}

Frame Path::PieceFrame(std::size_t i, double u) const {
  const Piece& p = pieces_[i];
  const double h = p.HeadingAt(u);
  switch (p.type) {
    case Piece::Type::kLine:
      return {p.x0 + u * std::cos(p.heading0), p.y0 + u * std::sin(p.heading0), p.heading0, 0.0};
    case Piece::Type::kArc: {
      // The chord: length 2 sin(k u / 2) / k along the mean heading (stable for small k u).
      const double half = 0.5 * p.k0 * u;
      const double chord = std::abs(half) < 1e-8 ? u : 2.0 * std::sin(half) / p.k0;
      const double mid = p.heading0 + half;
      return {p.x0 + chord * std::cos(mid), p.y0 + chord * std::sin(mid), h, p.k0};
    }
    case Piece::Type::kClothoid: {
      const Knots& kn = knots_[i];
      const std::size_t last = kn.p.size() - 1;
      const std::size_t j = std::min(last - 1, static_cast<std::size_t>(std::max(0.0, std::floor(u / kn.h))));
      const double uj = static_cast<double>(j) * kn.h;
      const Point d = IntegrateDirection(p, uj, u);
      return {kn.p[j].x + d.x, kn.p[j].y + d.y, h, p.CurvatureAt(u)};
    }
  }
  return {};
}

const Piece& Path::PieceAt(double s, std::size_t* index) const {
  // The last piece whose start is <= s.
  auto it = std::upper_bound(pieces_.begin(), pieces_.end(), s, [](double v, const Piece& p) { return v < p.s0; });
  const std::size_t i = it == pieces_.begin() ? 0 : static_cast<std::size_t>(it - pieces_.begin()) - 1;
  if (index) *index = i;
  return pieces_[i];
}

Frame Path::At(double sigma) const {
  FORMSIM_ASSERT(!pieces_.empty(), "Path::At on an empty path");
  if (kind_ == Kind::kCircle) {
    const double phi = clockwise_ ? -sigma / radius_ : sigma / radius_;
    return {center_.x + radius_ * std::cos(phi), center_.y + radius_ * std::sin(phi),
            clockwise_ ? phi - 0.5 * kPi : phi + 0.5 * kPi, clockwise_ ? -1.0 / radius_ : 1.0 / radius_};
  }
  if (closed_) {
    const double lap = std::floor(sigma / length_);
    double s = sigma - lap * length_;
    if (s >= length_) s = 0.0;  // rounding at the seam
    std::size_t i;
    const Piece& p = PieceAt(s, &i);
    Frame f = PieceFrame(i, std::clamp(s - p.s0, 0.0, p.length));
    f.heading += lap * turning_;
    return f;
  }
  if (sigma < 0.0) {
    const Piece& p = pieces_.front();
    return {p.x0 + sigma * std::cos(p.heading0), p.y0 + sigma * std::sin(p.heading0), p.heading0, 0.0};
  }
  if (sigma > length_) {
    const Frame e = PieceFrame(pieces_.size() - 1, pieces_.back().length);
    const double u = sigma - length_;
    return {e.x + u * std::cos(e.heading), e.y + u * std::sin(e.heading), e.heading, 0.0};
  }
  std::size_t i;
  const Piece& p = PieceAt(sigma, &i);
  return PieceFrame(i, std::clamp(sigma - p.s0, 0.0, p.length));
}

double Path::HeadingAt(double sigma) const { return At(sigma).heading; }
double Path::CurvatureAt(double sigma) const { return At(sigma).curvature; }

double Path::MeanCurvature(double a, double b) const {
  if (a == b) return CurvatureAt(a);
  return (HeadingAt(b) - HeadingAt(a)) / (b - a);
}

bool Path::ConstantCurvature() const {
  for (const Piece& p : pieces_)
    if (p.k0 != pieces_.front().k0 || p.k1 != pieces_.front().k0) return false;
  return true;
}

bool Path::ConstantCurvatureOver(double a, double b, double* k) const {
  if (kind_ == Kind::kCircle) {
    *k = pieces_[0].k0;
    return true;
  }
  if (ConstantCurvature() && (closed_ || (a >= 0.0 && b <= length_))) {
    *k = pieces_[0].k0;
    return true;
  }
  // Walk the stretch piece by piece (and the straight extensions of an open path).
  bool first = true;
  double kk = 0.0;
  auto take = [&](double k0, double k1) {
    if (k0 != k1) return false;
    if (first) kk = k0, first = false;
    return k0 == kk;
  };
  double lo = a;
  if (closed_) {
    if (b - a >= length_) return false;
    const double lap = std::floor(a / length_);
    lo = a - lap * length_;
  }
  double hi = lo + (b - a);
  for (int guard = 0; guard < 3 && lo <= hi; ++guard) {  // at most two laps' worth of pieces for a closed path
    if (!closed_ && lo < 0.0) {
      if (!take(0.0, 0.0)) return false;
      lo = 0.0;
      if (lo > hi) break;
    }
    for (const Piece& p : pieces_) {
      const double ps = p.s0, pe = p.s0 + p.length;
      if (pe < lo || ps > hi) continue;
      if (!take(p.k0, p.k1)) return false;
    }
    if (!closed_) {
      if (hi > length_ && !take(0.0, 0.0)) return false;
      break;
    }
    if (hi < length_) break;
    lo = 0.0;
    hi -= length_;
  }
  *k = first ? 0.0 : kk;
  return true;
}

ValueAt Path::MaxCurvature() const {
  ValueAt best{-kInf, 0.0};
  for (const Piece& p : pieces_) {
    if (p.k0 > best.value) best = {p.k0, p.s0};
    if (p.k1 > best.value) best = {p.k1, p.s0 + p.length};
  }
  return best;
}

ValueAt Path::MinCurvature() const {
  ValueAt best{kInf, 0.0};
  for (const Piece& p : pieces_) {
    if (p.k0 < best.value) best = {p.k0, p.s0};
    if (p.k1 < best.value) best = {p.k1, p.s0 + p.length};
  }
  return best;
}

namespace {

// The local minimizer of |q - p(u)| over u in [ua, ub] on one piece, by Newton's method on
// g(u) = (p(u) - q) . t(u) (g' = 1 + k(u) (p(u) - q) . n(u)) from the best of a few samples.
template <typename FrameFn>
double MinimizeOnPiece(const Piece& pc, Point q, double ua, double ub, FrameFn frame) {
  auto dist2 = [&](double u) {
    const Frame f = frame(u);
    const double dx = f.x - q.x, dy = f.y - q.y;
    return dx * dx + dy * dy;
  };
  if (pc.type == Piece::Type::kLine) {
    const double u = Dot(Sub(q, {pc.x0, pc.y0}), {std::cos(pc.heading0), std::sin(pc.heading0)});
    return std::clamp(u, ua, ub);
  }
  constexpr int kSamples = 8;
  double best = ua, best_d = dist2(ua);
  for (int k = 1; k <= kSamples; ++k) {
    const double u = ua + (ub - ua) * k / kSamples;
    const double d = dist2(u);
    if (d < best_d) best = u, best_d = d;
  }
  double u = best;
  for (int it = 0; it < 30; ++it) {
    const Frame f = frame(u);
    const double dx = f.x - q.x, dy = f.y - q.y;
    const double c = std::cos(f.heading), s = std::sin(f.heading);
    const double g = dx * c + dy * s;
    const double gp = 1.0 + f.curvature * (-dx * s + dy * c);
    if (!(gp > 1e-6)) break;  // beyond the centre of curvature: keep the sampled minimum
    const double next = std::clamp(u - g / gp, ua, ub);
    const bool done = std::abs(next - u) < 1e-13 * (1.0 + std::abs(u));
    u = next;
    if (done) break;
  }
  return dist2(u) <= best_d ? u : best;
}

}  // namespace

double Path::ProjectInRange(Point q, double lo, double hi, double hint) const {
  double best = std::clamp(hint, lo, hi), best_d = kInf;
  auto consider = [&](double s) {
    const Frame f = At(s);
    const double d = (f.x - q.x) * (f.x - q.x) + (f.y - q.y) * (f.y - q.y);
    if (d < best_d || (d == best_d && std::abs(s - hint) < std::abs(best - hint))) {
      best = s;
      best_d = d;
    }
  };
  // Each piece's part inside [lo, hi], on every lap the range touches (closed) or once (open), plus the
  // straight extensions beyond the ends of an open path.
  const double lap0 = closed_ ? std::floor(lo / length_) : 0.0, lap1 = closed_ ? std::floor(hi / length_) : 0.0;
  for (double lap = lap0; lap <= lap1; lap += 1.0) {
    const double base = lap * length_;
    for (std::size_t i = 0; i < pieces_.size(); ++i) {
      const Piece& pc = pieces_[i];
      const double a = std::max(lo, base + pc.s0), b = std::min(hi, base + pc.s0 + pc.length);
      if (a > b) continue;
      const double u = MinimizeOnPiece(pc, q, a - base - pc.s0, b - base - pc.s0, [&](double v) {
        Frame f = PieceFrame(i, v);
        return f;
      });
      consider(base + pc.s0 + u);
    }
  }
  if (!closed_) {
    const Frame s0 = At(0.0), e = At(length_);
    if (lo < 0.0) {
      const double u = Dot(Sub(q, {s0.x, s0.y}), {std::cos(s0.heading), std::sin(s0.heading)});
      consider(std::clamp(u, lo, std::min(0.0, hi)));
    }
    if (hi > length_) {
      const double u = Dot(Sub(q, {e.x, e.y}), {std::cos(e.heading), std::sin(e.heading)});
      consider(std::clamp(length_ + u, std::max(length_, lo), hi));
    }
  }
  return best;
}

double Path::Project(Point q, double hint) const {
  FORMSIM_ASSERT(!pieces_.empty(), "Path::Project on an empty path");
  if (kind_ == Kind::kCircle) {
    const double dx = q.x - center_.x, dy = q.y - center_.y;
    const double ref = std::isnan(hint) ? 0.0 : (clockwise_ ? -hint : hint) / radius_;
    double phi = dx == 0.0 && dy == 0.0 ? ref : std::atan2(dy, dx);
    if (!std::isnan(hint)) phi = UnwrapNear(phi, ref);
    return clockwise_ ? -radius_ * phi : radius_ * phi;
  }
  if (std::isnan(hint)) {
    if (closed_) return ProjectInRange(q, 0.0, length_, 0.0);
    // The whole path and enough of its extensions to reach q.
    const double reach = std::hypot(q.x - pieces_.front().x0, q.y - pieces_.front().y0) + length_;
    return ProjectInRange(q, -reach, length_ + reach, 0.0);
  }
  double w = kProjectionWindowM;
  if (closed_) w = std::min(w, 0.5 * length_);
  return ProjectInRange(q, hint - w, hint + w, hint);
}

std::vector<Point> Path::Polyline(double offset, double max_chord_error, double max_step) const {
  std::vector<Point> out;
  auto add = [&](double s) {
    const Frame f = At(s);
    out.push_back({f.x - offset * std::sin(f.heading), f.y + offset * std::cos(f.heading)});
  };
  for (const Piece& pc : pieces_) {
    int n = 1;
    if (pc.type != Piece::Type::kLine) {
      // The parallel's curvature k / (1 - k d) (signed: d to the left, k > 0 turning left) grows with k, so its
      // largest size on the piece is at an end. On the outside of a turn it is smaller than k: taking |d| there
      // made the parallel at d = -1/k (the paper's 2 m circle about a 1 m base path) look like a cusp and
      // cost millions of points. The step is the parallel's, taken along the base path: on the outside the
      // parallel is longer by 1 - k d (the inside keeps the base path's step, as before).
      auto parallel = [&](double k) { return std::abs(k) / std::max(1e-9, 1.0 - k * offset); };
      const double k_off = std::max(parallel(pc.k0), parallel(pc.k1));
      const double stretch = std::max({1.0, 1.0 - pc.k0 * offset, 1.0 - pc.k1 * offset});
      const double step =
          std::min(max_step, 2.0 * std::sqrt(2.0 * max_chord_error / std::max(k_off, 1e-12))) / stretch;
      n = std::max(2, static_cast<int>(std::ceil(pc.length / step)));
    }
    for (int j = 0; j < n; ++j) add(pc.s0 + pc.length * j / n);
  }
  if (!closed_) add(length_);
  return out;
}

std::pair<Point, Point> Path::Bounds(double offset) const {
  Point lo{kInf, kInf}, hi{-kInf, -kInf};
  for (const Point& p : Polyline(offset, 0.01, 1.0)) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
  }
  return {lo, hi};
}

std::string Path::Describe() const {
  char buf[200];
  switch (kind_) {
    case Kind::kCircle:
      std::snprintf(buf, sizeof buf, "circle of radius %g m about (%g, %g), %s", radius_, center_.x, center_.y,
                    clockwise_ ? "clockwise" : "counter-clockwise");
      break;
    case Kind::kLine:
      std::snprintf(buf, sizeof buf, "line of %g m from (%g, %g) at heading %g rad", length_, pieces_[0].x0,
                    pieces_[0].y0, pieces_[0].heading0);
      break;
    case Kind::kArc:
      std::snprintf(buf, sizeof buf, "arc of %g m, radius %g m", length_, 1.0 / std::abs(pieces_[0].k0));
      break;
    case Kind::kWaypoints:
      std::snprintf(buf, sizeof buf, "waypoints: %zu pieces, %s, %g m", pieces_.size(), closed_ ? "closed" : "open", length_);
      break;
  }
  return buf;
}

// --- ParallelPath ---------------------------------------------------------------------------------------

ParallelPath::ParallelPath(std::shared_ptr<const Path> base, double offset) : base_(std::move(base)), offset_(offset) {
  FORMSIM_ASSERT(base_ != nullptr, "ParallelPath: no base path");
  if (base_->kind() == Kind::kCircle) {
    circle_radius_ = base_->clockwise() ? base_->radius() + offset : base_->radius() - offset;
    circle_scale_ = base_->radius() / circle_radius_;
  }
}

ParallelPath ParallelPath::Concentric(std::shared_ptr<const Path> base, double radius) {
  FORMSIM_ASSERT(base != nullptr && base->kind() == Kind::kCircle, "ParallelPath::Concentric: the base must be a circle");
  ParallelPath p;
  p.offset_ = base->clockwise() ? radius - base->radius() : base->radius() - radius;
  p.circle_radius_ = radius;
  p.circle_scale_ = base->radius() / radius;
  p.base_ = std::move(base);
  return p;
}

Frame ParallelPath::At(double sigma) const {
  const Path& b = *base_;
  if (b.kind() == Kind::kCircle) {
    const bool cw = b.clockwise();
    const double phi = cw ? -sigma / b.radius() : sigma / b.radius();
    return {b.center().x + circle_radius_ * std::cos(phi), b.center().y + circle_radius_ * std::sin(phi),
            cw ? phi - 0.5 * std::numbers::pi : phi + 0.5 * std::numbers::pi, cw ? -1.0 / circle_radius_ : 1.0 / circle_radius_};
  }
  const Frame f = b.At(sigma);
  return {f.x - offset_ * std::sin(f.heading), f.y + offset_ * std::cos(f.heading), f.heading,
          f.curvature / (1.0 - f.curvature * offset_)};
}

double ParallelPath::Arc(double sigma) const {
  if (base_->kind() == Kind::kCircle) return sigma / circle_scale_;
  return sigma - offset_ * (base_->HeadingAt(sigma) - base_->HeadingAt(0.0));
}

double ParallelPath::SpeedRatio(double sigma) const {
  if (base_->kind() == Kind::kCircle) return 1.0 / circle_scale_;
  return 1.0 - base_->CurvatureAt(sigma) * offset_;
}

ValueAt ParallelPath::MinSpeedRatio() const {
  ValueAt worst{kInf, 0.0};
  for (const Piece& p : base_->pieces()) {
    for (const auto& [k, s] : {std::pair{p.k0, p.s0}, std::pair{p.k1, p.s0 + p.length}}) {
      const double r = 1.0 - k * offset_;
      if (r < worst.value) worst = {r, s};
    }
  }
  return worst;
}

Foot ParallelPath::Project(Point q, double hint) const {
  const Path& b = *base_;
  Foot f;
  if (b.kind() == Kind::kCircle) {
    // The paper's circles, operation for operation as formsim computed them before paths were general:
    // the unwrapped polar angle phi, the arc R_i phi and the progress (R / R_i)(R_i phi).
    const double dx = q.x - b.center().x, dy = q.y - b.center().y;
    double phi;
    if (std::isnan(hint)) phi = std::atan2(dy, dx);
    else phi = dx == 0.0 && dy == 0.0 ? hint : UnwrapNear(std::atan2(dy, dx), hint);
    const bool cw = b.clockwise();
    const double r = std::hypot(dx, dy);
    f.param = phi;
    f.arc = cw ? circle_radius_ * -phi : circle_radius_ * phi;
    f.sigma = circle_scale_ * f.arc;
    f.x = b.center().x + circle_radius_ * std::cos(phi);
    f.y = b.center().y + circle_radius_ * std::sin(phi);
    f.heading = cw ? phi - 0.5 * std::numbers::pi : phi + 0.5 * std::numbers::pi;
    f.curvature = cw ? -1.0 / circle_radius_ : 1.0 / circle_radius_;
    f.radius = circle_radius_;
    f.lateral = cw ? r - circle_radius_ : circle_radius_ - r;
    f.turn_radius = cw ? -r : r;
    return f;
  }
  const double s = b.Project(q, hint);
  const Frame fr = b.At(s);
  const double nx = -std::sin(fr.heading), ny = std::cos(fr.heading);
  const double lat_base = (q.x - fr.x) * nx + (q.y - fr.y) * ny;  // offset of q from the base, left +
  const double k = fr.curvature;
  f.param = s;
  f.sigma = s;
  f.arc = Arc(s);
  f.x = fr.x + offset_ * nx;
  f.y = fr.y + offset_ * ny;
  f.heading = fr.heading;
  f.curvature = k / (1.0 - k * offset_);
  f.radius = f.curvature == 0.0 ? kInf : 1.0 / std::abs(f.curvature);
  f.lateral = lat_base - offset_;
  f.turn_radius = k == 0.0 ? kInf : (1.0 - k * lat_base) / k;
  return f;
}

double ProgressDifference(const ParallelPath& a, double arc_a, double sigma_a, const ParallelPath& b, double arc_b,
                          double sigma_b) {
  if (a.base().kind() == Kind::kCircle && a.base_ptr() == b.base_ptr())
    return a.base().radius() * (arc_a / a.circle_radius() - arc_b / b.circle_radius());
  return sigma_a - sigma_b;
}

}  // namespace formsim::path
