#include "formsim/scenario/yaml_reader.hpp"

#include "formsim/core/text_location.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace formsim::scenario {
namespace {

std::string FormatNumber(double v) {
  std::ostringstream ss;
  ss << v;
  return ss.str();
}

std::size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

const char* TypeName(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Map: return "a mapping";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Null: return "nothing";
    default: return "a scalar";
  }
}

}  // namespace

std::string Range::Describe() const {
  const bool lo = std::isfinite(min), hi = std::isfinite(max);
  if (lo && hi) return std::string("in ") + (min_exclusive ? "(" : "[") + FormatNumber(min) + ", " + FormatNumber(max) + "]";
  if (lo) return (min_exclusive ? "> " : ">= ") + FormatNumber(min);
  if (hi) return "<= " + FormatNumber(max);
  return "a finite number";
}

SourceLocation NodeLocation(const YAML::Node& node, const std::string& file, std::string key_path) {
  SourceLocation loc{file, 0, 0, std::move(key_path)};
  if (node.IsDefined()) {
    const YAML::Mark m = node.Mark();
    if (m.line >= 0) {
      loc.line = m.line + 1;
      loc.column = m.column + 1;
    }
  }
  return loc;
}

void CheckYamlText(const std::string& text, const std::string& file) {
  RequireUtf8(file, text, "a world or sweep file");  // text_location.hpp: with the place of the first bad byte
  int line = 1, column = 1, depth = 0, max_depth = 0, deep_line = 0, deep_column = 0;
  char quote = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\0')
      throw InputError({file, line, column}, "the file contains a NUL byte: a world file is UTF-8 text (is it a binary file?)");
    // Flow nesting ({ and [ outside quotes and comments): yaml-cpp gives up at some depth with "bad file".
    if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '#') {
      while (i + 1 < text.size() && text[i + 1] != '\n') ++i;
    } else if (c == '{' || c == '[') {
      if (++depth > max_depth && depth > kMaxYamlDepth && !deep_line) {
        deep_line = line;
        deep_column = column;
      }
      max_depth = std::max(max_depth, depth);
    } else if (c == '}' || c == ']') {
      depth = std::max(0, depth - 1);
    }
    if (c == '\n') {
      ++line;
      column = 1;
      if (quote == '\'') quote = 0;
    } else {
      ++column;
    }
  }
  if (deep_line)
    throw InputError({file, deep_line, deep_column}, "nested more than " + std::to_string(kMaxYamlDepth) +
                                                         " levels deep ({ } and [ ] inside each other): no world file needs that");
}

bool ParseNumber(const YAML::Node& node, double& out) {
  if (!node.IsScalar()) return false;
  // yaml-cpp would read "true" as nothing and "0x10" as 16; accept plain decimal/exponent notation only.
  const std::string& s = node.Scalar();
  if (s.empty() || s.find_first_not_of("+-.0123456789eE") != std::string::npos) return false;
  if (!YAML::convert<double>::decode(node, out)) return false;
  return std::isfinite(out);
}

YamlMap::YamlMap(const YAML::Node& node, std::string key_path, std::string file, Diagnostics& diags)
    : node_(node), path_(std::move(key_path)), file_(std::move(file)), diags_(diags) {
  if (!node_.IsDefined() || node_.IsNull()) {
    node_ = YAML::Node(YAML::NodeType::Map);
    return;
  }
  if (!node_.IsMap()) {
    diags_.Error(NodeLocation(node_, file_, path_), "expected a mapping (key: value lines), found " + std::string(TypeName(node_)));
    valid_ = false;
    node_ = YAML::Node(YAML::NodeType::Map);
    return;
  }
  std::set<std::string> seen;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const std::string k = it->first.Scalar();
    if (!seen.insert(k).second) diags_.Error(NodeLocation(it->first, file_, Path(k)), "duplicate key '" + k + "'");
  }
}

bool YamlMap::Has(const std::string& key) {
  known_.insert(key);
  return node_[key].IsDefined() && !node_[key].IsNull();
}

SourceLocation YamlMap::MapLocation() const { return NodeLocation(node_, file_, path_); }

SourceLocation YamlMap::Location(const std::string& key) const {
  for (auto it = node_.begin(); it != node_.end(); ++it)
    if (it->first.Scalar() == key) return NodeLocation(it->second.IsNull() ? it->first : it->second, file_, Path(key));
  return {MapLocation().file, MapLocation().line, MapLocation().column, Path(key)};
}

void YamlMap::Error(const std::string& key, const std::string& message) { diags_.Error(Location(key), message); }

std::optional<double> YamlMap::OptionalNumber(const std::string& key, Range range, const char* unit) {
  if (!Has(key)) return std::nullopt;
  double v;
  const std::string u = unit && *unit ? std::string(" [") + unit + "]" : "";
  if (!ParseNumber(node_[key], v)) {
    Error(key, "expected a number" + u + " for '" + key + "', found '" +
                   (node_[key].IsScalar() ? node_[key].Scalar() : std::string(TypeName(node_[key]))) + "'");
    return std::nullopt;
  }
  const bool below = range.min_exclusive ? v <= range.min : v < range.min;
  if (below || v > range.max) {
    Error(key, "'" + key + "' = " + FormatNumber(v) + " is out of range: expected " + range.Describe() + u);
    return std::nullopt;
  }
  return v;
}

double YamlMap::Number(const std::string& key, double def, Range range, const char* unit) {
  return OptionalNumber(key, range, unit).value_or(def);
}

double YamlMap::RequiredNumber(const std::string& key, Range range, const char* unit) {
  if (!Has(key)) {
    diags_.Error(Location(key), "missing required key '" + key + "' (a number" +
                                    (unit && *unit ? std::string(" [") + unit + "]" : "") + ", " + range.Describe() + ")");
    return 0.0;
  }
  return Number(key, 0.0, range, unit);
}

long long YamlMap::Integer(const std::string& key, long long def, long long min, long long max) {
  if (!Has(key)) return def;
  const YAML::Node n = node_[key];
  long long v;
  const std::string s = n.IsScalar() ? n.Scalar() : "";
  if (s.empty() || s.find_first_not_of("+-0123456789") != std::string::npos || !YAML::convert<long long>::decode(n, v)) {
    Error(key, "expected an integer for '" + key + "', found '" + (n.IsScalar() ? s : std::string(TypeName(n))) + "'");
    return def;
  }
  if (v < min || v > max) {
    Error(key, "'" + key + "' = " + std::to_string(v) + " is out of range: expected in [" + std::to_string(min) + ", " +
                   std::to_string(max) + "]");
    return def;
  }
  return v;
}

bool YamlMap::Bool(const std::string& key, bool def) {
  if (!Has(key)) return def;
  const YAML::Node n = node_[key];
  bool v;
  if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) {
    Error(key, "expected true or false for '" + key + "'");
    return def;
  }
  return v;
}

std::string YamlMap::String(const std::string& key, const std::string& def, const std::vector<std::string>& allowed) {
  if (!Has(key)) return def;
  const YAML::Node n = node_[key];
  if (!n.IsScalar()) {
    Error(key, "expected a string for '" + key + "', found " + TypeName(n));
    return def;
  }
  const std::string v = n.Scalar();
  if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    Error(key, "'" + key + "' = '" + v + "' is not one of: " + list);
    return def;
  }
  return v;
}

std::optional<std::string> YamlMap::RequiredString(const std::string& key) {
  if (!Has(key)) {
    diags_.Error(Location(key), "missing required key '" + key + "'");
    return std::nullopt;
  }
  const YAML::Node n = node_[key];
  if (!n.IsScalar()) {
    Error(key, "expected a string for '" + key + "', found " + TypeName(n));
    return std::nullopt;
  }
  return n.Scalar();
}

std::vector<std::string> YamlMap::StringList(const std::string& key) {
  std::vector<std::string> out;
  if (!Has(key)) return out;
  const YAML::Node n = node_[key];
  if (n.IsScalar()) return {n.Scalar()};
  if (!n.IsSequence()) {
    Error(key, "expected a string or a list of strings for '" + key + "'");
    return out;
  }
  for (const auto& item : n) {
    if (!item.IsScalar()) {
      diags_.Error(NodeLocation(item, file_, Path(key)), "expected a string in '" + key + "'");
      continue;
    }
    out.push_back(item.Scalar());
  }
  return out;
}

std::optional<std::vector<double>> YamlMap::NumberList(const std::string& key, std::size_t n, Range range, const char* unit) {
  if (!Has(key)) return std::nullopt;
  const YAML::Node node = node_[key];
  if (!node.IsSequence() || node.size() != n) {
    Error(key, "expected a list of " + std::to_string(n) + " numbers for '" + key + "'");
    return std::nullopt;
  }
  std::vector<double> out;
  for (const auto& item : node) {
    double v;
    if (!ParseNumber(item, v)) {
      diags_.Error(NodeLocation(item, file_, Path(key)), "expected a number in '" + key + "'");
      return std::nullopt;
    }
    if ((range.min_exclusive ? v <= range.min : v < range.min) || v > range.max) {
      diags_.Error(NodeLocation(item, file_, Path(key)),
                   "value " + FormatNumber(v) + " in '" + key + "' is out of range: expected " + range.Describe() +
                       (unit && *unit ? std::string(" [") + unit + "]" : ""));
      return std::nullopt;
    }
    out.push_back(v);
  }
  return out;
}

YAML::Node YamlMap::Child(const std::string& key) {
  known_.insert(key);
  return node_[key];
}

void YamlMap::Finish() {
  if (!valid_) return;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    if (!it->first.IsScalar()) {  // `{a: 1}: 2` or `[a]: 2`: yaml-cpp's Scalar() would make it the key ''
      diags_.Error(NodeLocation(it->first, file_, path_), std::string("a key must be a plain name, not a ") +
                                                             (it->first.IsMap() ? "mapping" : it->first.IsSequence() ? "list" : "null") +
                                                             (path_.empty() ? "" : " (in '" + path_ + "')"));
      continue;
    }
    const std::string k = it->first.Scalar();
    if (known_.count(k)) continue;
    std::string best;
    std::size_t best_d = 3;
    for (const auto& cand : known_) {
      const std::size_t d = EditDistance(k, cand);
      if (d < best_d) {
        best_d = d;
        best = cand;
      }
    }
    std::string msg = "unknown key '" + k + "'" + (path_.empty() ? "" : " in '" + path_ + "'");
    if (!best.empty()) msg += " (did you mean '" + best + "'?)";
    diags_.Error(NodeLocation(it->first, file_, Path(k)), msg);
  }
}

}  // namespace formsim::scenario
