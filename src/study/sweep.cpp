// Sweep file parsing (every problem with file:line:col, all at once) and the deterministic expansion of
// its product into runs with stable ids.
#include "formsim/study/sweep.hpp"
#include "formsim/study/sweep_expect.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>
#include <set>

#include "formsim/core/atomic_file.hpp"
#include "formsim/core/hash.hpp"
#include "formsim/scenario/yaml_reader.hpp"

namespace formsim::study {
namespace {

namespace fs = std::filesystem;
using scenario::NodeLocation;
using scenario::YamlMap;

constexpr long long kMaxRangeValues = 100000;  // a range longer than this is surely a typo
constexpr std::size_t kMaxRuns = 1000000;      // the product of the axes must stay below this

bool ParseInteger(const YAML::Node& n, long long& out) {
  if (!n.IsScalar()) return false;
  try {
    std::size_t used = 0;
    const std::string s = n.Scalar();
    out = std::stoll(s, &used);
    return used == s.size();
  } catch (const std::exception&) {
    return false;
  }
}

// `{range: [first, last]}` or `{range: [first, last], step: k}`: integers, both ends included.
std::vector<AxisValue> RangeValues(const YAML::Node& node, const std::string& key, const std::string& file,
                                   Diagnostics& diags) {
  YamlMap m(node, key, file, diags);
  const YAML::Node r = m.Child("range");
  const long long step = m.Integer("step", 1, 1, kMaxRangeValues);
  m.Finish();
  long long a = 0, b = 0;
  if (!r.IsSequence() || r.size() != 2 || !ParseInteger(r[0], a) || !ParseInteger(r[1], b)) {
    diags.Error(NodeLocation(r.IsDefined() ? r : node, file, key + ".range"),
                "expected 'range: [FIRST, LAST]' with two integers (both included); list other values explicitly");
    return {};
  }
  if (b < a || (b - a) / step >= kMaxRangeValues) {
    diags.Error(NodeLocation(r, file, key + ".range"),
                "the range must run upwards and hold at most " + std::to_string(kMaxRangeValues) + " values");
    return {};
  }
  std::vector<AxisValue> values;
  for (long long v = a; v <= b; v += step) values.push_back({std::to_string(v), NodeLocation(r, file, key)});
  return values;
}

// `distinct`: a value may not repeat (an axis; a zip group's key may repeat one, its rows must differ).
std::vector<AxisValue> AxisValues(const YAML::Node& node, const std::string& key, const std::string& file,
                                  bool distinct, Diagnostics& diags) {
  if (node.IsMap()) return RangeValues(node, key, file, diags);
  if (!node.IsSequence() || node.size() == 0) {
    diags.Error(NodeLocation(node, file, key), "an axis takes a non-empty list of values or {range: [FIRST, LAST]}");
    return {};
  }
  std::vector<AxisValue> values;
  std::set<std::string> seen;
  for (const YAML::Node& v : node) {
    AxisValue av{ValueText(v), NodeLocation(v, file, key)};
    if (!seen.insert(av.text).second && distinct)
      diags.Error(av.where, "the value " + av.text + " is listed twice in axis '" + key + "'");
    values.push_back(std::move(av));
  }
  return values;
}

void CheckKey(const std::string& key, const SourceLocation& where, bool axis, Diagnostics& diags) {
  if (key == kWorldAxis) {
    if (!axis) diags.Error(where, "'world' cannot be in 'set:': give the base world as 'base:'");
    return;
  }
  if (!IsDottedKey(key))
    diags.Error(where, "'" + key + "' is not a dotted world key (like comms.loss or robots[1].start.yaw)");
}

// `axes:` (one dimension per key) or one group of `zip:` (one dimension, equal lengths).
std::vector<Axis> ReadAxes(const YAML::Node& node, const std::string& path, const std::string& file, bool zip,
                           Diagnostics& diags) {
  std::vector<Axis> axes;
  if (!node.IsMap()) {
    diags.Error(NodeLocation(node, file, path), "expected a mapping of dotted world keys to lists of values");
    return axes;
  }
  for (const auto& kv : node) {
    Axis ax;
    ax.key = kv.first.Scalar();
    ax.where = NodeLocation(kv.first, file, path + "." + ax.key);
    CheckKey(ax.key, ax.where, true, diags);
    ax.values = AxisValues(kv.second, ax.key, file, !zip, diags);
    axes.push_back(std::move(ax));
  }
  return axes;
}

void ReadDimensions(YamlMap& top, SweepSpec& spec, Diagnostics& diags) {
  const YAML::Node zip = top.Child("zip");
  if (zip.IsDefined() && !zip.IsSequence())
    diags.Error(top.Location("zip"), "'zip' takes a list of groups, each a mapping of keys to lists of equal length");
  if (zip.IsSequence()) {
    for (std::size_t g = 0; g < zip.size(); ++g) {
      Dimension d{ReadAxes(zip[g], "zip[" + std::to_string(g) + "]", spec.file, true, diags), true};
      bool equal_lengths = true;
      for (const Axis& ax : d.axes)
        if (ax.values.size() != d.size() && !ax.values.empty() && d.size() != 0) {
          equal_lengths = false;
          diags.Error(ax.where, "zip group " + std::to_string(g) + ": '" + ax.key + "' has " + std::to_string(ax.values.size()) +
                                    " values, '" + d.axes.front().key + "' has " + std::to_string(d.size()) + " (they must match)");
        }
      // A key's values may repeat (pairs such as world and controller), a row may not: it would be one run twice.
      if (equal_lengths && !d.axes.empty()) {
        std::map<std::vector<std::string>, std::size_t> rows;
        for (std::size_t r = 0; r < d.size(); ++r) {
          std::vector<std::string> row;
          for (const Axis& ax : d.axes) row.push_back(ax.values[r].text);
          if (const auto [it, fresh] = rows.emplace(row, r); !fresh)
            diags.Error(d.axes.front().values[r].where, "zip group " + std::to_string(g) + ": row " + std::to_string(r + 1) +
                                                             " repeats row " + std::to_string(it->second + 1) +
                                                             " (every key's value the same): it would be the same runs twice");
        }
      }
      if (!d.axes.empty()) spec.dims.push_back(std::move(d));
    }
  }
  if (const YAML::Node axes = top.Child("axes"); axes.IsDefined())
    for (Axis& ax : ReadAxes(axes, "axes", spec.file, false, diags)) spec.dims.push_back({{std::move(ax)}, false});
  if (spec.dims.empty()) diags.Error(top.MapLocation(), "the sweep has no axes: give 'axes:' or 'zip:'");
  std::map<std::string, SourceLocation> keys;
  for (const Assignment& f : spec.fixed) keys.emplace(f.key, f.value.where);
  for (const Dimension& d : spec.dims)
    for (const Axis& ax : d.axes)
      if (!keys.emplace(ax.key, ax.where).second)
        diags.Error(ax.where, "'" + ax.key + "' is set twice (in 'set:', 'axes:' or 'zip:')");
}

std::string Canonical(const std::string& world_written, const std::vector<Assignment>& overrides, bool with_seed) {
  std::vector<std::string> lines;
  for (const Assignment& a : overrides)
    if (with_seed || a.key != kSeedAxis) lines.push_back(a.key + "=" + a.value.text + "\n");
  std::sort(lines.begin(), lines.end());
  std::string text = "world=" + world_written + "\n";
  for (const std::string& l : lines) text += l;
  return text;
}

}  // namespace

// Plain scalars verbatim, quoted ones double-quoted, lists and maps in flow style.
std::string ValueText(const YAML::Node& n) {
  if (n.IsNull()) return "null";
  if (n.IsScalar() && n.Tag() != "!") return n.Scalar();
  YAML::Emitter out;
  out.SetSeqFormat(YAML::Flow);
  out.SetMapFormat(YAML::Flow);
  if (n.IsScalar()) out << YAML::DoubleQuoted << n.Scalar();
  else out << n;
  return out.c_str();
}

bool IsDottedKey(const std::string& key) {
  std::size_t i = 0;
  auto name = [&] {
    const std::size_t start = i;
    while (i < key.size() && (std::isalnum(static_cast<unsigned char>(key[i])) || key[i] == '_')) ++i;
    return i > start;
  };
  if (!name()) return false;
  while (i < key.size()) {
    if (key[i] == '.') {
      ++i;
      if (!name()) return false;
    } else if (key[i] == '[') {
      const std::size_t start = ++i;
      while (i < key.size() && std::isdigit(static_cast<unsigned char>(key[i]))) ++i;
      if (i == start || i >= key.size() || key[i] != ']') return false;
      ++i;
    } else {
      return false;
    }
  }
  return true;
}

SweepSpec ParseSweep(const std::string& text, const std::string& path) {
  scenario::CheckYamlText(text, path);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError({path, e.mark.line + 1, e.mark.column + 1}, "YAML syntax: " + e.msg);
  }
  Diagnostics diags;
  SweepSpec spec;
  spec.file = path;
  spec.text = text;
  YamlMap top(root, "", path, diags);
  spec.name = top.String("name", fs::path(path).stem().string());
  top.String("description", "");
  if (top.Has("base")) {
    spec.base_where = top.Location("base");
    spec.base_written = *top.RequiredString("base");
    spec.base_world = (fs::path(path).parent_path() / spec.base_written).lexically_normal().string();
    if (!fs::is_regular_file(spec.base_world))
      diags.Error(spec.base_where, "the base world '" + spec.base_world + "' does not exist");
  }
  if (const YAML::Node set = top.Child("set"); set.IsDefined()) {
    if (!set.IsMap()) diags.Error(top.Location("set"), "'set' takes a mapping of dotted world keys to values");
    else
      for (const auto& kv : set) {
        Assignment a{kv.first.Scalar(), {ValueText(kv.second), NodeLocation(kv.second, path, "set." + kv.first.Scalar())}};
        CheckKey(a.key, NodeLocation(kv.first, path, "set." + a.key), false, diags);
        spec.fixed.push_back(std::move(a));
      }
  }
  ReadDimensions(top, spec, diags);
  std::vector<std::string> axis_keys;
  for (const Dimension& d : spec.dims)
    for (const Axis& ax : d.axes) axis_keys.push_back(ax.key);
  ReadSweepExpectations(top, axis_keys, spec.expect, diags);
  top.Finish();
  bool world_axis = false;
  for (const Dimension& d : spec.dims)
    for (const Axis& ax : d.axes) {
      if (ax.key != kWorldAxis) continue;
      world_axis = true;
      for (const AxisValue& v : ax.values) {
        const fs::path p = fs::path(path).parent_path() / v.text;
        if (!fs::is_regular_file(p)) diags.Error(v.where, "the world '" + p.lexically_normal().string() + "' does not exist");
      }
    }
  if (world_axis && !spec.base_written.empty())
    diags.Error(spec.base_where, "give the base world either as 'base:' or as the 'world' axis, not both");
  if (!world_axis && spec.base_written.empty())
    diags.Error(top.MapLocation(), "no base world: give 'base: PATH' (relative to this file) or a 'world' axis");
  std::size_t runs = 1;
  for (const Dimension& d : spec.dims) runs = std::min(kMaxRuns, runs * std::max<std::size_t>(1, d.size()));
  if (runs >= kMaxRuns) diags.Error(top.MapLocation(), "the sweep expands to too many runs (" + std::to_string(kMaxRuns) + " or more)");
  diags.ThrowIfErrors();
  return spec;
}

SweepSpec LoadSweep(const std::string& path) {
  std::string text;
  try {
    text = ReadFile(path);
  } catch (const std::exception&) {
    throw InputError(SourceLocation{path}, "cannot read the sweep file");
  }
  return ParseSweep(text, path);
}

std::string RunId(const std::string& world_written, const std::vector<Assignment>& overrides) {
  return Fnv1a64Hex(Canonical(world_written, overrides, true)).substr(0, 12);
}

std::string CellId(const std::string& world_written, const std::vector<Assignment>& overrides) {
  return Fnv1a64Hex(Canonical(world_written, overrides, false)).substr(0, 12);
}

std::vector<RunSpec> Expand(const SweepSpec& spec) {
  std::size_t total = 1;
  for (const Dimension& d : spec.dims) total *= d.size();
  std::vector<RunSpec> runs;
  runs.reserve(total);
  std::map<std::string, std::size_t> ids;
  const fs::path folder = fs::path(spec.file).parent_path();
  for (std::size_t n = 0; n < total; ++n) {
    RunSpec r;
    r.index = n;
    r.world_written = spec.base_written;
    r.overrides = spec.fixed;
    std::size_t rest = n;
    std::vector<std::size_t> pick(spec.dims.size());
    for (std::size_t k = spec.dims.size(); k-- > 0;) {  // the last dimension varies fastest
      pick[k] = rest % spec.dims[k].size();
      rest /= spec.dims[k].size();
    }
    for (std::size_t k = 0; k < spec.dims.size(); ++k)
      for (const Axis& ax : spec.dims[k].axes) {
        const Assignment a{ax.key, ax.values[pick[k]]};
        r.axes.push_back(a);
        if (ax.key == kWorldAxis) r.world_written = a.value.text;
        else r.overrides.push_back(a);
      }
    r.world = spec.base_written == r.world_written ? spec.base_world : (folder / r.world_written).lexically_normal().string();
    r.id = RunId(r.world_written, r.overrides);
    r.cell = CellId(r.world_written, r.overrides);
    if (const auto [it, fresh] = ids.emplace(r.id, n); !fresh)
      throw InputError(r.axes.empty() ? SourceLocation{spec.file} : r.axes.back().value.where,
                       "runs " + std::to_string(it->second) + " and " + std::to_string(n) + " are the same run (id " + r.id + ")");
    runs.push_back(std::move(r));
  }
  return runs;
}

}  // namespace formsim::study
