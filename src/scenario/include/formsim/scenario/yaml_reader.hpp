// Strict, diagnosing access to a YAML mapping: every read states its type and range, every problem is
// recorded with file:line:col, and Finish() reports the keys nobody asked for (typos) with a suggestion.
#pragma once
#include <yaml-cpp/yaml.h>

#include <limits>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "formsim/core/diagnostics.hpp"
#include "formsim/scenario/choice.hpp"

namespace formsim::scenario {

struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_exclusive = false;
  static Range Positive() { return {0.0, std::numeric_limits<double>::infinity(), true}; }
  static Range NonNegative() { return {0.0, std::numeric_limits<double>::infinity(), false}; }
  static Range Closed(double a, double b) { return {a, b, false}; }
  std::string Describe() const;
};

class YamlMap {
 public:
  // `node` must be a mapping (else an error is recorded and every read returns its default).
  YamlMap(const YAML::Node& node, std::string key_path, std::string file, Diagnostics& diags);

  bool Has(const std::string& key);
  SourceLocation Location(const std::string& key) const;  // of the key, or of the map if absent
  SourceLocation MapLocation() const;
  const std::string& key_path() const { return path_; }
  std::string Path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  Diagnostics& diags() { return diags_; }
  const std::string& file() const { return file_; }

  double Number(const std::string& key, double def, Range range, const char* unit);
  std::optional<double> OptionalNumber(const std::string& key, Range range, const char* unit);
  double RequiredNumber(const std::string& key, Range range, const char* unit);
  long long Integer(const std::string& key, long long def, long long min, long long max);
  bool Bool(const std::string& key, bool def);
  std::string String(const std::string& key, const std::string& def, const std::vector<std::string>& allowed = {});
  std::optional<std::string> RequiredString(const std::string& key);
  // One of `table`'s names, as its value (an error naming the names otherwise; `def` when absent or wrong).
  template <class E, std::size_t N>
  E Enum(const std::string& key, E def, const std::array<Choice<E>, N>& table) {
    std::vector<std::string> names;
    for (const Choice<E>& c : table) names.emplace_back(c.name);
    const std::string got = String(key, NameOf(def, table), names);
    for (const Choice<E>& c : table)
      if (got == c.name) return c.value;
    return def;
  }
  std::vector<std::string> StringList(const std::string& key);  // a string or a list of strings
  // A list of exactly n numbers, or nullopt (error recorded if present and malformed).
  std::optional<std::vector<double>> NumberList(const std::string& key, std::size_t n, Range range, const char* unit);
  // The raw child (for nested maps and lists); marks the key as known. Null if absent.
  YAML::Node Child(const std::string& key);
  // Records errors for keys that were never read.
  void Finish();

  void Error(const std::string& key, const std::string& message);

 private:
  YAML::Node node_;
  std::string path_, file_;
  Diagnostics& diags_;
  std::set<std::string> known_;
  bool valid_ = true;
};

// Throws InputError, with the place, for text yaml-cpp would refuse with an unclear message: a NUL byte
// ("unknown escape character") and nesting deeper than kMaxYamlDepth ("bad file").
inline constexpr int kMaxYamlDepth = 64;
void CheckYamlText(const std::string& text, const std::string& file);

// Location of a node in `file` (yaml-cpp marks are 0-based; ours are 1-based).
SourceLocation NodeLocation(const YAML::Node& node, const std::string& file, std::string key_path);
// Parses a number node; false if it is not a finite number.
bool ParseNumber(const YAML::Node& node, double& out);

}  // namespace formsim::scenario
