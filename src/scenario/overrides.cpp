// World overrides: the `--set KEY=VALUE` grammar, the `extends:`/`set:` world form, applying dotted key
// paths (`comms.loss`, `robots[1].start.yaw`) to a YAML tree before the world is validated, and pointing
// the schema's complaints about an overridden value at the override rather than at the base world.
#include "overrides.hpp"

#include <yaml-cpp/depthguard.h>

#include <filesystem>
#include <optional>
#include <set>

#include "formsim/core/text_location.hpp"
#include "formsim/core/atomic_file.hpp"
#include "formsim/scenario/yaml_reader.hpp"

namespace formsim::scenario {
namespace {

namespace fs = std::filesystem;

// One step of a key path: a mapping key, or an index into a list.
struct KeyStep {
  bool is_index = false;
  std::string key;
  std::size_t index = 0;
};

bool IsKeyChar(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
}

// path := name ('[' digits ']')* ('.' name ('[' digits ']')*)* ; nullopt (and `error`) if malformed.
std::optional<std::vector<KeyStep>> ParseKeyPath(const std::string& path, std::string& error) {
  std::vector<KeyStep> steps;
  std::size_t i = 0;
  while (true) {
    const std::size_t start = i;
    while (i < path.size() && IsKeyChar(path[i])) ++i;
    if (i == start) {
      error = "expected a key name at character " + std::to_string(i + 1) + " of '" + path +
              "' (keys are letters, digits, '_' and '-', joined by '.', with [N] for list entries)";
      return std::nullopt;
    }
    steps.push_back({false, path.substr(start, i - start), 0});
    while (i < path.size() && path[i] == '[') {
      const std::size_t digits = ++i;
      while (i < path.size() && path[i] >= '0' && path[i] <= '9') ++i;
      if (i == digits || i >= path.size() || path[i] != ']' || i - digits > 9) {
        error = "expected a list index [N] (N = 0, 1, ...) at character " + std::to_string(digits) + " of '" + path + "'";
        return std::nullopt;
      }
      steps.push_back({true, "", static_cast<std::size_t>(std::stoul(path.substr(digits, i - digits)))});
      ++i;
    }
    if (i == path.size()) return steps;
    if (path[i] != '.') {
      error = "unexpected '" + std::string(1, path[i]) + "' at character " + std::to_string(i + 1) + " of '" + path + "'";
      return std::nullopt;
    }
    ++i;
  }
}

std::string Describe(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Map: return "a mapping";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Scalar: return "a value";
    default: return "nothing";
  }
}

YAML::Node ParseValue(const Override& o, Diagnostics& diags) {
  if (OffsetOfInvalidUtf8(o.value) != o.value.size()) {
    diags.Error(o.where, "the value of '" + o.key + "' is not UTF-8 text");
    return {};
  }
  try {
    return YAML::Load(o.value);
  } catch (const YAML::Exception& e) {
    diags.Error(o.where, "the value of '" + o.key + "' is not valid YAML: " + e.msg);
    return {};
  }
}

// Whether a key path (robots[1].urdf) names a key whose value is a file path (scenario.cpp's ResolvePath).
bool IsPathKey(const std::string& key) {
  if (key == "controller.library" || key == "team.urdf") return true;
  auto indexed = [&](const std::string& head, const std::string& tail) {
    if (key.size() <= head.size() + tail.size() + 2 || key.compare(0, head.size() + 1, head + "[") != 0) return false;
    const std::size_t close = key.find(']', head.size());
    return close != std::string::npos && close > head.size() + 1 && key.substr(close + 1) == tail &&
           key.find_first_not_of("0123456789", head.size() + 1) == close;
  };
  return indexed("robots", ".urdf") || indexed("model_paths", "");
}

// `dir` made absolute; "" (the folder of a file named without one, `world.yaml`) is the current folder
// (fs::absolute("") throws).
fs::path AbsoluteDir(const fs::path& dir) { return fs::absolute(dir.empty() ? fs::path(".") : dir).lexically_normal(); }

// The relative paths in `value` (the value set at `key`, written in a file of folder `from`) rewritten to mean
// the same seen from folder `to` (the base world's, where relative paths resolve).
void RebasePaths(YAML::Node value, const std::string& key, const fs::path& from, const fs::path& to) {
  if (value.IsScalar()) {
    if (!IsPathKey(key)) return;
    const fs::path p(value.Scalar());
    if (p.empty() || p.is_absolute()) return;
    const fs::path target = (AbsoluteDir(from) / p).lexically_normal();
    const fs::path rel = target.lexically_relative(AbsoluteDir(to));
    value = (rel.empty() ? target : rel).generic_string();
  } else if (value.IsMap()) {
    for (auto it = value.begin(); it != value.end(); ++it)
      if (it->first.IsScalar()) RebasePaths(it->second, key + "." + it->first.Scalar(), from, to);
  } else if (value.IsSequence()) {
    for (std::size_t i = 0; i < value.size(); ++i) RebasePaths(value[i], key + "[" + std::to_string(i) + "]", from, to);
  }
}

// Sets o.key to o.value in `root`; problems go to `diags` at o.where. A relative path in the value resolves
// from the folder of the file that wrote it (an extending world's `set:`), or from the current folder for a
// flag (--set), not from the base world's: it is rewritten to mean that from `base_dir`.
void Apply(YAML::Node& root, const Override& o, Diagnostics& diags, const fs::path& base_dir) {
  std::string error;
  const auto steps = ParseKeyPath(o.key, error);
  if (!steps) return diags.Error(o.where, error);
  YAML::Node value = ParseValue(o, diags);
  if (!value.IsDefined()) return;
  const bool from_file = o.where.line > 0 && !o.where.file.empty();
  const fs::path from = from_file ? fs::path(o.where.file).parent_path() : fs::current_path();
  if (!(from_file && AbsoluteDir(from) == AbsoluteDir(base_dir)))
    RebasePaths(value, o.key, from, base_dir);
  if (!root.IsDefined() || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  YAML::Node cur;
  cur.reset(root);  // reset() rebinds; `cur = x` would overwrite what cur refers to (yaml-cpp semantics)
  std::string walked;
  for (std::size_t s = 0; s < steps->size(); ++s) {
    const KeyStep& step = (*steps)[s];
    const bool last = s + 1 == steps->size();
    const std::string here = walked.empty() ? "the world" : "'" + walked + "'";
    if (step.is_index) {
      if (!cur.IsSequence())
        return diags.Error(o.where, "cannot set '" + o.key + "': " + here + " is " + Describe(cur) + ", not a list");
      if (step.index >= cur.size())
        return diags.Error(o.where, "cannot set '" + o.key + "': " + here + " has " + std::to_string(cur.size()) +
                                        (cur.size() ? " entries (indices 0.." + std::to_string(cur.size() - 1) + ")" : " entries"));
      walked += "[" + std::to_string(step.index) + "]";
      YAML::Node child = cur[step.index];
      if (last) {
        child = value;
        return;
      }
      cur.reset(child);
      continue;
    }
    if (cur.IsNull()) cur = YAML::Node(YAML::NodeType::Map);  // `key:` with nothing under it
    if (!cur.IsMap())
      return diags.Error(o.where, "cannot set '" + o.key + "': " + here + " is " + Describe(cur) + ", not a mapping");
    walked += (walked.empty() ? "" : ".") + step.key;
    YAML::Node child = cur[step.key];
    if (last) {
      child = value;
      return;
    }
    if (!child.IsDefined()) child = YAML::Node(YAML::NodeType::Map);
    cur.reset(child);
  }
}

std::string EmitFlow(const YAML::Node& n) {
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

// The `set:` entries of an extending world, as overrides located at their keys.
std::vector<Override> ReadSetSection(YamlMap& m, const std::string& path, Diagnostics& diags) {
  std::vector<Override> out;
  const YAML::Node set = m.Child("set");
  if (!set.IsDefined() || set.IsNull()) return out;
  if (!set.IsMap()) {
    diags.Error(m.Location("set"), "expected 'set': a mapping of KEY: VALUE (dotted keys such as comms.loss)");
    return out;
  }
  for (auto it = set.begin(); it != set.end(); ++it) {
    const std::string key = it->first.IsScalar() ? it->first.Scalar() : "?";
    out.push_back({key, EmitFlow(it->second), NodeLocation(it->first, path, "set." + key)});
  }
  return out;
}

bool Covers(const std::string& override_key, const std::string& key) {
  if (key.size() < override_key.size() || key.compare(0, override_key.size(), override_key) != 0) return false;
  return key.size() == override_key.size() || key[override_key.size()] == '.' || key[override_key.size()] == '[';
}

}  // namespace

Override ParseOverride(const std::string& text, const SourceLocation& where) {
  const auto eq = text.find('=');
  if (eq == std::string::npos) throw InputError(where, "expected KEY=VALUE (e.g. comms.loss=0.2), got '" + text + "'");
  Override o{text.substr(0, eq), text.substr(eq + 1), where};
  std::string error;
  if (!ParseKeyPath(o.key, error)) throw InputError(where, error);
  Diagnostics diags;
  ParseValue(o, diags);
  diags.ThrowIfErrors();
  return o;
}

std::string RebaseOverridePaths(const std::string& key, const std::string& value, const std::filesystem::path& from,
                                const std::filesystem::path& to) {
  if (value.find_first_of("/.") == std::string::npos) return value;  // no path in it
  YAML::Node n;
  try {
    n = YAML::Load(value);
  } catch (const YAML::Exception&) {
    return value;  // the world's validation reports it
  }
  const std::string before = EmitFlow(n);
  RebasePaths(n, key, from, to);
  const std::string after = EmitFlow(n);
  return after == before ? value : after;
}

namespace detail {

YAML::Node LoadWorldYaml(const std::string& text, const std::string& path) {
  CheckYamlText(text, path);  // yaml_reader.cpp: NUL bytes and deep nesting, which yaml-cpp reports unclearly
  try {
    return YAML::Load(text);
  } catch (const YAML::DeepRecursion& e) {  // yaml-cpp's message is "bad file"
    throw InputError({path, e.mark.line + 1, e.mark.column + 1},
                     "nested too deeply (" + std::to_string(e.depth()) + " levels of mappings or lists): no world file needs that");
  } catch (const YAML::ParserException& e) {
    throw InputError({path, e.mark.line + 1, e.mark.column + 1}, "not valid YAML: " + e.msg);
  }
}

ResolvedWorld ResolveWorld(const std::string& text, const std::string& path, const std::vector<Override>& extra) {
  ResolvedWorld w{path, text, LoadWorldYaml(text, path), {}, !extra.empty()};
  std::vector<std::vector<Override>> layers;  // outermost file first
  std::set<std::string> visited{fs::weakly_canonical(fs::path(path)).string()};
  auto extends = [](const YAML::Node& root) { return root.IsMap() && root["extends"].IsDefined(); };  // const: no zombie key
  while (extends(w.root)) {
    Diagnostics diags;
    YamlMap m(w.root, "", w.base_file, diags);
    const auto base = m.RequiredString("extends");
    layers.push_back(ReadSetSection(m, w.base_file, diags));
    m.Finish();  // a world that extends another holds only `extends` and `set`
    diags.ThrowIfErrors();
    const SourceLocation at = m.Location("extends");
    fs::path next(*base);
    if (next.is_relative()) next = fs::path(w.base_file).parent_path() / next;
    const std::string next_path = next.lexically_normal().string();
    if (!visited.insert(fs::weakly_canonical(next).string()).second)
      throw InputError(at, "'extends' = '" + *base + "' leads back to a world already in this chain (a cycle)");
    if (static_cast<int>(layers.size()) > kMaxExtendsDepth)
      throw InputError(at, "more than " + std::to_string(kMaxExtendsDepth) + " worlds extend each other in a chain");
    try {
      w.base_text = ReadFile(next_path);
    } catch (const std::exception&) {
      throw InputError(at, "cannot read the base world '" + next_path + "' named by 'extends'");
    }
    w.base_file = next_path;
    w.root = LoadWorldYaml(w.base_text, w.base_file);
    w.changed = true;
  }
  for (auto it = layers.rbegin(); it != layers.rend(); ++it) w.overrides.insert(w.overrides.end(), it->begin(), it->end());
  w.overrides.insert(w.overrides.end(), extra.begin(), extra.end());
  Diagnostics diags;
  for (const Override& o : w.overrides) Apply(w.root, o, diags, fs::path(w.base_file).parent_path());
  diags.ThrowIfErrors();
  return w;
}

std::string ResolvedText(const ResolvedWorld& world) {
  std::string out = "# formsim resolved world: " + world.base_file + " with these overrides, applied in order\n";
  out += "# (relative paths in it resolve from that file's folder)\n";
  for (const Override& o : world.overrides) out += "#   " + o.key + " = " + o.value + "\n";
  YAML::Emitter e;
  e << world.root;
  return out + e.c_str() + "\n";
}

SourceLocation RelocateToOverride(const SourceLocation& where, const std::string& base_file, const std::vector<Override>& overrides) {
  if (where.file != base_file) return where;
  for (auto it = overrides.rbegin(); it != overrides.rend(); ++it)
    if (Covers(it->key, where.key)) return {it->where.file, it->where.line, it->where.column, where.key};
  return where;
}

Diagnostics RelocateToOverrides(const Diagnostics& diags, const std::string& base_file, const std::vector<Override>& overrides) {
  Diagnostics out;
  for (const Diagnostic& d : diags.All()) {
    SourceLocation where = d.where;
    if (where.file == base_file)
      for (auto it = overrides.rbegin(); it != overrides.rend(); ++it)
        if (Covers(it->key, where.key)) {  // the last override covering a key wrote what is there
          where = {it->where.file, it->where.line, it->where.column, where.key};
          break;
        }
    if (d.severity == Severity::kError)
      out.Error(std::move(where), d.message);
    else
      out.Warning(std::move(where), d.message);
  }
  return out;
}

}  // namespace detail
}  // namespace formsim::scenario
