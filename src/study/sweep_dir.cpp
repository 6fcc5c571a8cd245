// The sweep directory: expanded worlds, validation with the sweep file's places, the manifest, run states.
#include "formsim/study/sweep_dir.hpp"

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include <fstream>
#include <map>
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
  for (const Assignment& a : run.overrides) s << "  " << a.key << ": " << YamlValue(a.value.text) << "\n";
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
  try {
    const Json info = Json::parse(ReadFile(info_path));
    for (const auto& k : info.at("axes")) out.axis_keys.push_back(k.get<std::string>());
    if (info.contains("expect")) out.expect = ExpectationsFrom(info.at("expect"));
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
  }
  return "?";
}

RunState ReadRunState(const fs::path& run_dir, const std::string& world_hash) {
  Json run;
  try {
    run = Json::parse(ReadFile((run_dir / "run.json").string()));
  } catch (const std::exception&) {
    return RunState::kMissing;
  }
  const std::string status = run.value("status", "");
  if (status == "complete") return run.value("world_hash_fnv1a64", "") == world_hash ? RunState::kComplete : RunState::kStale;
  if (status == "failed") return RunState::kFailed;
  if (status == "running") return RunState::kRunning;
  return RunState::kInterrupted;
}

void WriteExitRecord(const fs::path& sweep_dir, const std::string& id, const ExitRecord& r) {
  const Json j{{"exit_code", r.exit_code}, {"message", r.message}, {"wall_time_s", r.wall_time_s}, {"engine", r.engine}};
  fs::create_directories(sweep_dir / kExitsDir);
  WriteFileAtomically((sweep_dir / kExitsDir / (id + ".json")).string(), j.dump(2) + "\n");
}

}  // namespace formsim::study
