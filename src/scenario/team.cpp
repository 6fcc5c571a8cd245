// Generated teams (the world key `team`): robots on concentric rings about the formation centre and the
// formation graph over them. See team.hpp and worlds/README.md ("team").
#include "team.hpp"

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

namespace formsim::scenario {
namespace {

namespace fs = std::filesystem;

// The largest team a world may generate: a guard against typos (100 000 robots need ~20 GB in Bullet).
constexpr long long kMaxTeamCount = 100000;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Additive recurrence steps of the R3 low-discrepancy sequence (Roberts 2018: 1/g, 1/g^2, 1/g^3 with g the
// plastic-like root of x^4 = x + 1): deterministic start offsets that look random and need no seed.
constexpr double kOffsetSteps[3] = {0.7548776662466927, 0.5698402909980532, 0.4301597090019468};

struct TeamSpec {
  long long count = 0;
  std::string urdf;
  std::string name_prefix = "r";
  double inner_radius = 2.0;  // [m]
  double ring_spacing = 1.0;  // [m]
  double arc_spacing = 1.0;   // [m]
  std::string graph = "chain";
  double weight = 1.0;
  double start_distance = 0.0, start_arc = 0.0, start_heading = 0.0;  // offset amplitudes [m, m, rad]
  SourceLocation location, urdf_location;
};

// One generated robot's place: its ring and its polar angle on it.
struct Slot {
  int ring;
  double radius;  // [m]
  double angle;   // [rad]
};

// Rings from the inside out, ring k of radius inner + k spacing holding floor(2 pi R_k / arc_spacing)
// robots (at least one); the last ring used holds what is left, spread evenly round it. Polar angles
// -pi + 2 pi (j + 1/2) / n_k increase with the id and stay half a place away from +-pi, where the
// controllers' arc positions (atan2, unwrapped from there) are cut: s^R of the generated edges then
// matches the arcs the robots start with.
std::vector<Slot> RingSlots(const TeamSpec& t) {
  std::vector<Slot> slots;
  for (int k = 0; static_cast<long long>(slots.size()) < t.count; ++k) {
    const double radius = t.inner_radius + k * t.ring_spacing;
    const long long capacity = std::max(1LL, static_cast<long long>(std::floor(kTwoPi * radius / t.arc_spacing)));
    const long long n = std::min(capacity, t.count - static_cast<long long>(slots.size()));
    for (long long j = 0; j < n; ++j)
      slots.push_back({k, radius, std::numbers::pi * (2.0 * (static_cast<double>(j) + 0.5) / static_cast<double>(n) - 1.0)});
  }
  return slots;
}

// The offset of robot i in dimension c, in [-amplitude, amplitude).
double Offset(std::size_t i, int c, double amplitude) {
  const double u = std::fmod(static_cast<double>(i + 1) * kOffsetSteps[c], 1.0);
  return amplitude * (2.0 * u - 1.0);
}

TeamSpec ReadSpec(YamlMap& top, const fs::path& base, Diagnostics& diags) {
  YamlMap m(top.Child("team"), "team", top.file(), diags);
  TeamSpec t;
  t.location = m.MapLocation();
  t.count = m.Integer("count", 0, 1, kMaxTeamCount);
  if (!m.Has("count")) m.Error("count", "missing required key 'count' (the number of robots)");
  t.urdf_location = m.Location("urdf");
  if (auto urdf = m.RequiredString("urdf")) {
    fs::path p(*urdf);
    if (p.is_relative()) p = base / p;
    t.urdf = p.lexically_normal().string();
    std::error_code ec;
    if (!fs::is_regular_file(t.urdf, ec)) m.Error("urdf", "URDF file '" + t.urdf + "' does not exist");
  }
  t.name_prefix = m.String("name_prefix", t.name_prefix);
  if (t.name_prefix.empty()) m.Error("name_prefix", "'name_prefix' must not be empty");
  m.String("layout", "rings", {"rings"});
  t.inner_radius = m.Number("inner_radius", t.inner_radius, Range::Positive(), "m");
  t.ring_spacing = m.Number("ring_spacing", t.ring_spacing, Range::Positive(), "m");
  t.arc_spacing = m.Number("arc_spacing", t.arc_spacing, Range::Positive(), "m");
  t.graph = m.String("graph", t.graph, {"chain", "ring_consistent"});
  t.weight = m.Number("weight", t.weight, Range::NonNegative(), "1/m^2");
  if (m.Has("start_offset")) {
    YamlMap s(m.Child("start_offset"), m.Path("start_offset"), top.file(), diags);
    t.start_distance = s.Number("distance", 0.0, Range::NonNegative(), "m");
    t.start_arc = s.Number("arc", 0.0, Range::NonNegative(), "m");
    t.start_heading = s.Number("heading_error", 0.0, Range::NonNegative(), "rad");
    s.Finish();
    if (t.start_distance >= t.inner_radius)
      m.Error("start_offset", "'start_offset.distance' must be smaller than 'inner_radius' (robots would start beyond the centre)");
    if (t.start_arc >= 0.5 * t.arc_spacing)
      m.Error("start_offset", "'start_offset.arc' must be smaller than half of 'arc_spacing' (a robot would start past "
                              "the midpoint to its neighbour, or across the cut at polar angle +-pi)");
  }
  m.Finish();
  return t;
}

FormationEdge Edge(const std::vector<Slot>& slots, std::size_t a, std::size_t b, const TeamSpec& t, double base_radius) {
  FormationEdge e;
  e.i = static_cast<int>(a);
  e.j = static_cast<int>(b);
  e.separation = base_radius * (slots[a].angle - slots[b].angle);  // s^R_ij = R (phi_i - phi_j)
  e.weight = t.weight;
  e.location = t.location;
  return e;
}

// chain: r1 - r2 - ... - rN in id order. ring_consistent: every ring of three or more robots a cycle
// (its closing edge last), two robots one edge, and the first robot of each ring linked to the next ring's.
std::vector<FormationEdge> Edges(const std::vector<Slot>& slots, const TeamSpec& t, double base_radius) {
  std::vector<FormationEdge> edges;
  if (t.graph == "chain") {
    for (std::size_t i = 0; i + 1 < slots.size(); ++i) edges.push_back(Edge(slots, i, i + 1, t, base_radius));
    return edges;
  }
  std::size_t first = 0, prev_first = 0;
  while (first < slots.size()) {
    std::size_t last = first;
    while (last + 1 < slots.size() && slots[last + 1].ring == slots[first].ring) ++last;
    for (std::size_t i = first; i < last; ++i) edges.push_back(Edge(slots, i, i + 1, t, base_radius));
    if (last - first >= 2) edges.push_back(Edge(slots, last, first, t, base_radius));
    if (first > 0) edges.push_back(Edge(slots, prev_first, first, t, base_radius));
    prev_first = first;
    first = last + 1;
  }
  return edges;
}

}  // namespace

void ReadTeam(YamlMap& top, Scenario& sc, const fs::path& base, Diagnostics& diags) {
  const TeamSpec t = ReadSpec(top, base, diags);
  if (!sc.formation.enabled) {
    diags.Error(t.location, "a generated 'team' is placed on the formation's rings: it needs a 'formation'");
    return;
  }
  if (!sc.formation.paper_circle) {
    diags.Error(t.location, "a generated 'team' is placed on rings about the formation's centre: it needs the paper's "
                            "circle form of the formation (center, base_radius, omega_r), not a 'path'");
    return;
  }
  if (t.count <= 0) return;
  const std::vector<Slot> slots = RingSlots(t);
  const double dir = sc.formation.omega_r >= 0 ? 1.0 : -1.0;
  for (std::size_t i = 0; i < slots.size(); ++i) {
    RobotSpec r;
    r.name = t.name_prefix + std::to_string(i + 1);
    r.urdf = t.urdf;
    r.location = r.wheels_location = r.links_location = t.location;
    r.urdf_location = t.urdf_location;
    r.path_radius = slots[i].radius;
    // As a start given by {angle, distance, heading_error} (scenario.cpp ReadRobot).
    const double angle = slots[i].angle + Offset(i, 0, t.start_arc) / slots[i].radius;
    const double dist = slots[i].radius + Offset(i, 1, t.start_distance);
    const double alpha_e = Offset(i, 2, t.start_heading);
    r.start.x = sc.formation.center[0] + dist * std::cos(angle);
    r.start.y = sc.formation.center[1] + dist * std::sin(angle);
    r.start.yaw = angle + dir * 0.5 * std::numbers::pi - alpha_e;
    sc.robots.push_back(std::move(r));
  }
  for (FormationEdge& e : Edges(slots, t, sc.formation.base_radius)) sc.formation.edges.push_back(std::move(e));
}

}  // namespace formsim::scenario
