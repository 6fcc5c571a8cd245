// The sweep directory: expanded worlds, validation with the sweep file's places, the manifest, run states.
#include "formsim/study/sweep_dir.hpp"

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "formsim/core/atomic_file.hpp"
#include "formsim/core/hash.hpp"
#include "formsim/scenario/scenario.hpp"

namespace formsim::study {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

constexpr int kSweepFormatVersion = 1;
constexpr int kFirstSetLine = 5;  // the line of the first `set:` entry in ExpandedWorldText

std::string YamlValue(const std::string& text) {
  if (text.find('\n') == std::string::npos) return text;
  YAML::Emitter out;
  out << YAML::DoubleQuoted << text;
  return out.c_str();
}

Json AssignmentsJson(const std::vector<Assignment>& list) {
  Json o = Json::object();
  for (const Assignment& a : list) o[a.key] = a.value.text;
  return o;
}

std::vector<Assignment> AssignmentsFrom(const Json& o) {
  std::vector<Assignment> list;
  for (const auto& [k, v] : o.items()) list.push_back({k, {v.get<std::string>(), {}}});
  return list;
}

// The sweep file's expect: as sweep.json keeps it, for formsim report (which reads the folder, not the file).
Json ExpectationsJson(const std::vector<SweepExpectation>& list) {
  Json out = Json::array();
  for (const SweepExpectation& e : list)
    out.push_back({{"metric", e.metric}, {"statistic", e.statistic}, {"limit", e.limit}, {"where", AssignmentsJson(e.where)},
                   {"file", e.location.file}, {"line", e.location.line}, {"column", e.location.column}});
  return out;
}
std::vector<SweepExpectation> ExpectationsFrom(const Json& list) {
  std::vector<SweepExpectation> out;
  for (const Json& e : list)
    out.push_back({e.at("metric").get<std::string>(), e.at("statistic").get<std::string>(), e.at("limit").get<double>(),
                   AssignmentsFrom(e.at("where")),
                   {e.at("file").get<std::string>(), e.at("line").get<int>(), e.at("column").get<int>(), ""}});
  return out;
}

// Where in the sweep file a diagnostic of run `r`'s expanded world comes from: the override on the
// diagnostic's line of the expanded world, or the one whose key the diagnostic names.
const Assignment* Culprit(const Diagnostic& d, const RunSpec& r, const std::string& world_path) {
  if (d.where.file == world_path && d.where.line >= kFirstSetLine &&
      d.where.line < kFirstSetLine + static_cast<int>(r.overrides.size()))
    return &r.overrides[static_cast<std::size_t>(d.where.line - kFirstSetLine)];
  const Assignment* best = nullptr;
  for (const Assignment& a : r.overrides) {
    const std::string& k = d.where.key;
    const bool names = k == a.key || (k.size() > a.key.size() && k.compare(0, a.key.size(), a.key) == 0 &&
                                      (k[a.key.size()] == '.' || k[a.key.size()] == '['));
    if (names && (!best || a.key.size() > best->key.size())) best = &a;
  }
  return best;
}

void AddRunErrors(const InputError& e, const RunSpec& r, const std::string& world_path, Diagnostics& out) {
  for (const Diagnostic& d : e.diagnostics()) {
    if (d.severity != Severity::kError) continue;
    const Assignment* a = Culprit(d, r, world_path);
    if (a && a->value.where.line > 0) {
      out.Error(a->value.where, "run " + r.id + " (index " + std::to_string(r.index) + "), " + a->key + " = " + a->value.text +
                                    ": " + d.message);
    } else {  // not one override's doing (or an override without a place): the world's own place
      out.Error(d.where, "run " + r.id + " (index " + std::to_string(r.index) + ", " + world_path + "): " + d.message);
    }
  }
}

void WriteIfChanged(const fs::path& path, const std::string& text) {
  std::error_code ec;
  if (fs::exists(path, ec)) {
    try {
      if (ReadFile(path.string()) == text) return;  // keep the file (and its time stamp) as it is
    } catch (const std::exception&) {
    }
  }
  WriteFileAtomically(path.string(), text);
}

}  // namespace

ResolvedWorld LoadAndHashWorld(const std::string& path) {
  const scenario::Scenario sc = scenario::LoadScenario(path);
  return {sc.seed, Fnv1a64Hex(sc.text)};
}

std::string ExpandedWorldText(const SweepSpec& spec, const RunSpec& run, const fs::path& worlds_dir,
                              const std::string& base_text) {
  const fs::path base = fs::absolute(run.world).lexically_normal();
  const fs::path from = fs::absolute(worlds_dir).lexically_normal();
  fs::path rel = base.lexically_relative(from);
  // A relative path keeps a sweep folder and its worlds movable together; one that climbs up to the
  // root only hides an absolute path.
  std::size_t ups = 0, depth = 0;
  for (const fs::path& part : rel) ups += part == "..";
  for (const fs::path& part : from.relative_path()) depth += !part.empty();
  if (ups >= depth) rel.clear();
  std::ostringstream s;
  // Nothing here may depend on the run's place in the expansion: the text (and so the world's hash)
  // must stay the same when other runs are added to the sweep.
  s << "# formsim sweep '" << spec.name << "', run " << run.id << ", from " << spec.file << ". Generated: do not edit.\n";
  s << "# base world fnv1a64: " << Fnv1a64Hex(base_text) << "\n";
  s << "extends: " << YamlValue((rel.empty() ? base : rel).generic_string()) << "\n";
  s << "set:" << (run.overrides.empty() ? " {}" : "") << "\n";  // line kFirstSetLine - 1
  // A relative path in a value means what it meant in the sweep file, whose folder is not this one.
  const fs::path sweep_dir = fs::path(spec.file).parent_path();
  for (const Assignment& a : run.overrides)
    s << "  " << a.key << ": " << YamlValue(scenario::RebaseOverridePaths(a.key, a.value.text, sweep_dir, worlds_dir)) << "\n";
  return s.str();
}

SweepDir PrepareSweepDir(const SweepSpec& spec, const std::vector<RunSpec>& runs, const fs::path& dir,
                         const Validator& validate) {
  std::error_code ec;
  fs::create_directories(dir / "worlds", ec);
  fs::create_directories(dir / kLogsDir, ec);
  fs::create_directories(dir / kExitsDir, ec);
  if (ec) throw InputError(SourceLocation{dir.string()}, "cannot create the sweep folder: " + ec.message());
  std::map<std::string, std::string> base_texts;
  SweepDir out{dir, {}, {}, spec.expect};
  for (const Dimension& d : spec.dims)
    for (const Axis& ax : d.axes) out.axis_keys.push_back(ax.key);
  Diagnostics errors;
  for (const RunSpec& r : runs) {
    if (!base_texts.count(r.world)) base_texts[r.world] = ReadFile(r.world);
    const std::string rel = "worlds/" + r.id + ".yaml";
    const fs::path world = dir / rel;
    WriteIfChanged(world, ExpandedWorldText(spec, r, dir / "worlds", base_texts[r.world]));
    RunRecord rec{r.index, r.id, r.cell, rel, "runs/" + r.id, r.axes, r.overrides, 0, {}};
    try {
      const ResolvedWorld w = validate(world.string());
      rec.seed = w.seed;
      rec.world_hash = w.world_hash;
    } catch (const InputError& e) {
      AddRunErrors(e, r, world.string(), errors);
    }
    out.runs.push_back(std::move(rec));
  }
  errors.ThrowIfErrors();
  std::string manifest;
  for (const RunRecord& r : out.runs) {
    Json line{{"index", r.index},      {"id", r.id},           {"cell", r.cell},
              {"world", r.world},      {"out", r.out},         {"seed", r.seed},
              {"world_hash", r.world_hash}, {"axes", AssignmentsJson(r.axes)}, {"overrides", AssignmentsJson(r.overrides)}};
    manifest += line.dump() + "\n";
  }
  WriteFileAtomically((dir / "sweep.yaml").string(), spec.text);
  Json info{{"format_version", kSweepFormatVersion}, {"name", spec.name}, {"sweep_file", spec.file},
            {"sweep_hash_fnv1a64", Fnv1a64Hex(spec.text)}, {"runs", out.runs.size()}, {"axes", out.axis_keys},
            {"fixed", AssignmentsJson(spec.fixed)}, {"expect", ExpectationsJson(spec.expect)}};
  WriteFileAtomically((dir / kSweepInfoFile).string(), info.dump(2) + "\n");
  WriteFileAtomically((dir / kManifestFile).string(), manifest);
  return out;
}

SweepDir ReadSweepDir(const fs::path& dir) {
  SweepDir out{dir, {}, {}, {}};
  const std::string info_path = (dir / kSweepInfoFile).string(), manifest_path = (dir / kManifestFile).string();
  std::optional<std::size_t> expected;  // sweep.json's run count
  try {
    const Json info = Json::parse(ReadFile(info_path));
    for (const auto& k : info.at("axes")) out.axis_keys.push_back(k.get<std::string>());
    if (info.contains("expect")) out.expect = ExpectationsFrom(info.at("expect"));
    if (info.contains("runs") && info["runs"].is_number_unsigned()) expected = info["runs"].get<std::size_t>();
  } catch (const std::exception& e) {
    throw InputError(SourceLocation{info_path}, std::string("not a prepared sweep folder (run 'formsim sweep' first): ") + e.what());
  }
  std::ifstream in(manifest_path);
  if (!in) throw InputError(SourceLocation{manifest_path}, "cannot read the manifest");
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    try {
      const Json j = Json::parse(line);
      out.runs.push_back({j.at("index").get<std::size_t>(), j.at("id").get<std::string>(), j.at("cell").get<std::string>(),
                          j.at("world").get<std::string>(), j.at("out").get<std::string>(), AssignmentsFrom(j.at("axes")),
                          AssignmentsFrom(j.at("overrides")), j.at("seed").get<std::uint64_t>(),
                          j.at("world_hash").get<std::string>()});
    } catch (const std::exception& e) {
      throw InputError(SourceLocation{manifest_path, n, 1}, std::string("bad manifest line: ") + e.what());
    }
  }
  // Every index 0..N-1 once and every id once (a line copied or deleted by hand would count a run twice or
  // drop it silently); tools/sweep_report.py checks the same.
  const std::string damaged = ": the manifest is damaged; rerun 'formsim sweep' to write it again";
  std::map<std::string, int> ids;
  std::map<std::size_t, int> indices;
  for (std::size_t k = 0; k < out.runs.size(); ++k) {
    const int line = static_cast<int>(k) + 1;
    const RunRecord& r = out.runs[k];
    if (auto [it, fresh] = ids.emplace(r.id, line); !fresh)
      throw InputError(SourceLocation{manifest_path, line, 1}, "run id " + r.id + " is listed twice (first at line " +
                                                                   std::to_string(it->second) + ")" + damaged);
    if (auto [it, fresh] = indices.emplace(r.index, line); !fresh)
      throw InputError(SourceLocation{manifest_path, line, 1}, "run index " + std::to_string(r.index) +
                                                                   " is listed twice (first at line " + std::to_string(it->second) + ")" + damaged);
  }
  const std::size_t n_runs = expected.value_or(out.runs.size());
  auto count_error = [&](std::size_t i, const char* what) {
    return InputError(SourceLocation{manifest_path}, "sweep.json says " + std::to_string(n_runs) + " runs; the manifest lists " +
                                                         std::to_string(out.runs.size()) + " (index " + std::to_string(i) + what + ")" +
                                                         damaged);
  };
  for (std::size_t i = 0; i < n_runs; ++i)
    if (!indices.count(i)) throw count_error(i, " missing");
  for (const auto& [i, line] : indices)
    if (i >= n_runs) throw count_error(i, " beyond the sweep's runs");
  return out;
}

const char* ToString(RunState s) {
  switch (s) {
    case RunState::kMissing: return "missing";
    case RunState::kRunning: return "running";
    case RunState::kInterrupted: return "interrupted";
    case RunState::kFailed: return "failed";
    case RunState::kStale: return "stale";
    case RunState::kComplete: return "complete";
    case RunState::kDamaged: return "damaged";
  }
  return "?";
}

namespace {

// A JSON object read from `path`, or the reason it is not one.
std::optional<Json> ReadObject(const fs::path& path, std::string& why) {
  try {
    Json j = Json::parse(ReadFile(path.string()));
    if (j.is_object()) return j;
    why = path.filename().string() + " is not a JSON object";
  } catch (const std::exception& e) {
    why = path.filename().string() + (fs::exists(path) ? " does not parse: " + std::string(e.what()) : " is missing");
  }
  return std::nullopt;
}

// Exit codes: formsim run's complete (0), complete with an expectation missed (3), interrupted (SIGINT, SIGTERM).
constexpr int kExitComplete = 0, kExitExpectation = 3, kExitSigint = 130, kExitSigterm = 143;

}  // namespace

std::optional<std::string> CheckRunFiles(const fs::path& run_dir) {
  std::string why;
  const std::optional<Json> run = ReadObject(run_dir / "run.json", why);
  if (!run) return why;
  if (run->value("format_version", Json()) != Json(1)) return "run.json's format_version is not 1";
  if (run->value("status", Json()) != Json("complete")) return "run.json's status is not \"complete\"";
  const std::optional<Json> summary = ReadObject(run_dir / "summary.json", why);
  if (!summary) return why;
  if (summary->value("status", Json()) != Json("complete")) return "summary.json's status is not \"complete\"";
  for (const char* key : {"robots", "edges"}) {
    if (!summary->contains(key) || !(*summary)[key].is_array()) return std::string("summary.json's '") + key + "' is not a list";
    for (const Json& item : (*summary)[key])
      if (!item.is_object()) return std::string("summary.json's '") + key + "' holds an entry that is not an object";
  }
  for (const char* key : {"controller", "verdict"})
    if (summary->contains(key) && !(*summary)[key].is_object() && !(*summary)[key].is_null())
      return std::string("summary.json's '") + key + "' is not an object";
  const Json files = run->value("files", Json::object());
  if (files.is_object() && files.value("formation", Json("")).is_string()) {
    const std::string formation = files.value("formation", Json("")).get<std::string>();
    if (!formation.empty() && !fs::exists(run_dir / formation)) return formation + " is missing";
  }
  std::ifstream trace(run_dir / "trace.csv");
  std::string header;
  if (!trace || !std::getline(trace, header) || header.rfind("tick,t,robot", 0) != 0)
    return fs::exists(run_dir / "trace.csv") ? "trace.csv has no header" : "trace.csv is missing";
  return std::nullopt;
}

// The string at `key` of `o`, "" when absent or not a string (never a const operator[], which asserts, and
// is undefined without assertions, on a key that is not there: exits/<id>.json from a Slurm task has no
// `state`).
namespace {
std::string StringAt(const std::optional<Json>& o, const char* key) {
  if (!o) return "";
  const auto it = o->find(key);
  return it != o->end() && it->is_string() ? it->get<std::string>() : "";
}
}  // namespace

RunCheck CheckRun(const fs::path& sweep_dir, const RunRecord& r) {
  RunCheck c;
  const fs::path run_dir = sweep_dir / r.out;
  std::string why, ex_why;
  const std::optional<Json> run = ReadObject(run_dir / "run.json", why);
  const std::string status = StringAt(run, "status");
  const std::string error = StringAt(run, "error");
  auto complete_or_damaged = [&] {
    if (const auto bad = CheckRunFiles(run_dir)) {
      c.state = RunState::kDamaged;
      c.message = *bad;
    } else {
      c.state = run->value("world_hash_fnv1a64", Json("")) == Json(r.world_hash) ? RunState::kComplete : RunState::kStale;
    }
  };
  const std::optional<Json> ex = ReadObject(sweep_dir / kExitsDir / (r.id + ".json"), ex_why);
  if (ex && ex->contains("exit_code") && ex->at("exit_code").is_number_integer()) {
    const int code = ex->at("exit_code").get<int>();
    const std::string engine_state = StringAt(ex, "state");
    const std::string message = StringAt(ex, "message");
    c.exit_code = code;
    if (engine_state == "interrupted" || code == kExitSigint || code == kExitSigterm) {
      c.state = RunState::kInterrupted;
    } else if (code == kExitComplete || code == kExitExpectation) {
      if (run) complete_or_damaged();
      else {
        c.state = RunState::kDamaged;
        c.message = why;
      }
    } else {
      c.state = RunState::kFailed;
      c.message = !message.empty() ? message : !error.empty() ? error
                  : code > 128 ? "killed by signal " + std::to_string(code - 128) : "exit code " + std::to_string(code);
    }
    return c;
  }
  if (!run) return c;  // missing
  if (status == "complete") complete_or_damaged();
  else if (status == "failed") {
    c.state = RunState::kFailed;
    c.message = error;
  } else if (status == "running") {
    c.state = RunState::kRunning;
  } else if (status == "interrupted") {
    c.state = RunState::kInterrupted;
  } else {
    c.state = RunState::kDamaged;
    c.message = "run.json's status is not one of complete, failed, interrupted, running";
  }
  return c;
}

RunState ReadRunState(const fs::path& run_dir, const std::string& world_hash) {
  RunRecord r;
  r.id = "\n";  // no exit record can have this name
  r.out = run_dir.filename().string();
  r.world_hash = world_hash;
  return CheckRun(run_dir.parent_path(), r).state;
}

void WriteExitRecord(const fs::path& sweep_dir, const std::string& id, const ExitRecord& r) {
  Json j{{"exit_code", r.exit_code}, {"message", r.message}, {"wall_time_s", r.wall_time_s}, {"engine", r.engine}};
  if (!r.state.empty()) j["state"] = r.state;
  fs::create_directories(sweep_dir / kExitsDir);
  WriteFileAtomically((sweep_dir / kExitsDir / (id + ".json")).string(), j.dump(2) + "\n");
}

}  // namespace formsim::study
