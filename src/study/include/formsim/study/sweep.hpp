// Sweep files (sweeps/README.md): a base world, axes over dotted world keys, product with zip groups.
// ParseSweep validates the file itself (types, key syntax, zip lengths, duplicates) with file:line:col;
// Expand turns it into runs in a deterministic order, each with a stable id computed from its overrides.
#pragma once
#include <cstddef>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "formsim/core/diagnostics.hpp"

namespace formsim::study {

// The axis key that picks the base world itself (a path relative to the sweep file) instead of a key in it.
inline constexpr const char* kWorldAxis = "world";
// The axis key of the seed: runs that differ only in it form one cell of the report.
inline constexpr const char* kSeedAxis = "seed";

// One value of an axis: its YAML text (what `--set KEY=VALUE` would get) and where the sweep file gives it.
struct AxisValue {
  std::string text;
  SourceLocation where;
};

struct Axis {
  std::string key;  // dotted world key (`comms.loss`, `robots[1].start.yaw`) or kWorldAxis
  std::vector<AxisValue> values;
  SourceLocation where;  // the key in the sweep file
};

// One factor of the product: a single axis, or a zip group whose axes (of equal length) vary together.
struct Dimension {
  std::vector<Axis> axes;
  bool zip = false;
  std::size_t size() const { return axes.empty() ? 0 : axes.front().values.size(); }
};

struct Assignment {
  std::string key;
  AxisValue value;
};

// The fractions that are not metrics of the table.
inline constexpr const char* kConvergedFraction = "converged_fraction";  // runs whose verdict is converged
inline constexpr const char* kPassedFraction = "passed_fraction";        // runs that met their world's expect:

struct SweepExpectation {
  std::string metric;     // a numeric metric of scenario::ExpectationMetrics(), or one of the fractions above
  std::string statistic;  // "median", "mean", "min", "max" or "qNN" (NN in 1..99); empty for the fractions
  double limit = 0.0;     // a bound on the statistic (the metric's unit): upper, but lower for the fractions and for
                          // the metrics whose `lower_bound` is set (min_separation_m, min_clearance_m)
  std::vector<Assignment> where;  // the cells it applies to (each key's value as the axis gives it); empty: every cell
  SourceLocation location;        // the statistic's place in the sweep file
};

struct SweepSpec {
  std::string file;            // the sweep file as given
  std::string text;            // its bytes
  std::string name;            // `name:` (default: the file's stem)
  std::string base_world;      // `base:` resolved against the sweep file's folder; empty if `world` is an axis
  std::string base_written;    // `base:` as written
  SourceLocation base_where;
  std::vector<Assignment> fixed;   // `set:` overrides shared by every run, in file order
  std::vector<Dimension> dims;     // product order: zip groups first, then `axes:` in file order; last varies fastest
  std::vector<SweepExpectation> expect;  // `expect:`: statistics over each cell's runs (sweep_expect.hpp)
};

struct RunSpec {
  std::size_t index = 0;           // position in the expansion (the manifest line, the Slurm array index)
  std::string id;                  // stable: from the base world as written and every override (RunId)
  std::string cell;                // the same without the seed (CellId): runs of one cell differ only in the seed
  std::string world;               // the base world, resolved (relative to the working directory)
  std::string world_written;       // as written in the sweep file (part of the id)
  std::vector<Assignment> axes;    // this run's axis values, in dimension order (with `world` if it is an axis)
  std::vector<Assignment> overrides;  // what is passed to the world: `set:` then the axes, without `world`
};

// Reads and validates a sweep file; throws InputError listing every problem as file:line:col.
SweepSpec LoadSweep(const std::string& path);
SweepSpec ParseSweep(const std::string& text, const std::string& path);

// Every run of the product, in order. Throws InputError if two runs would be identical.
std::vector<RunSpec> Expand(const SweepSpec& spec);

// 12 hex digits of FNV-1a over "world=<as written>\n" and the sorted "key=value\n" lines of `overrides`.
std::string RunId(const std::string& world_written, const std::vector<Assignment>& overrides);
std::string CellId(const std::string& world_written, const std::vector<Assignment>& overrides);

// A YAML value as the text a run gets (`--set KEY=VALUE`): a plain scalar as written, anything else in
// flow style.
std::string ValueText(const YAML::Node& n);

// True if `key` is a dotted world key: name ('.' name | '[' digits ']')*, names of [A-Za-z0-9_].
bool IsDottedKey(const std::string& key);

}  // namespace formsim::study
