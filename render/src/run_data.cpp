// Reader of the run directory (docs/run-directory.md): run.json, scene.json, trace.csv and formation.csv
// into RunData; every problem an InputError naming the file and line.
#include "formsim/render/run_data.hpp"

#include <algorithm>
#include <charconv>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string_view>

#include "formsim/core/diagnostics.hpp"
#include "formsim/core/logging.hpp"
#include "formsim/core/text_location.hpp"

namespace formsim::render {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

[[noreturn]] void Fail(const std::string& file, int line, const std::string& msg) {
  throw InputError(SourceLocation{file, line, 0, {}}, msg);
}

// A file's bytes mapped read-only, its pages mapped at once (a trace of hundreds of MB is neither copied
// nor zero-filled first, and does not take a page fault per 4 kB).
class MappedFile {
 public:
  explicit MappedFile(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) Fail(path, 0, "cannot read file");
    struct stat st {};
    if (::fstat(fd, &st) != 0) {
      ::close(fd);
      Fail(path, 0, "cannot read file");
    }
    size_ = static_cast<std::size_t>(st.st_size);
    if (size_ > 0) {
      void* p = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
      if (p == MAP_FAILED) {
        ::close(fd);
        Fail(path, 0, "cannot read file");
      }
      data_ = static_cast<const char*>(p);
    }
    ::close(fd);
  }
  ~MappedFile() {
    if (data_) ::munmap(const_cast<char*>(data_), size_);
  }
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  std::string_view text() const { return {data_ ? data_ : "", size_}; }

 private:
  const char* data_ = nullptr;
  std::size_t size_ = 0;
};

// The whole file, read in one piece (a stringstream would copy a large trace several times over).
std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) Fail(path, 0, "cannot read file");
  const std::streamoff size = in.tellg();
  std::string text;
  if (size > 0) {
    text.resize(static_cast<std::size_t>(size));
    in.seekg(0);
    in.read(text.data(), size);
    text.resize(static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad()) Fail(path, 0, "cannot read file");
  return text;
}

json ParseJson(const std::string& text, const std::string& file) {
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError(LocationAtOffset(file, text, e.byte > 0 ? e.byte - 1 : 0), std::string("invalid JSON: ") + e.what());
  } catch (const json::out_of_range& e) {  // a number beyond the range of double: nlohmann gives no position
    throw InputError(LocationAtOffset(file, text, OffsetOfOverflowingNumber(text)), std::string("invalid JSON: ") + e.what());
  }
}

// Reads `key` of `j` as T, with the file and key path in the error.
template <typename T>
T Get(const json& j, const char* key, const std::string& file, const std::string& where) {
  if (!j.is_object() || !j.contains(key))
    throw InputError(SourceLocation{file, 0, 0, where + key}, std::string("missing key '") + key + "'");
  try {
    return j.at(key).get<T>();
  } catch (const json::exception& e) {
    throw InputError(SourceLocation{file, 0, 0, where + key}, std::string("wrong type: ") + e.what());
  }
}

template <typename T>
T GetOr(const json& j, const char* key, T fallback, const std::string& file, const std::string& where) {
  if (!j.is_object() || !j.contains(key) || j.at(key).is_null()) return fallback;
  return Get<T>(j, key, file, where);
}

bool IsSet(const json& j, const char* key) { return j.is_object() && j.contains(key) && !j.at(key).is_null(); }

// Reads `key` of `j` as an int: an integer that fits (nlohmann's get<int> would convert 1e300 or 2^40
// with undefined or wrapping results).
int GetInt(const json& j, const char* key, const std::string& file, const std::string& where) {
  if (!j.is_object() || !j.contains(key))
    throw InputError(SourceLocation{file, 0, 0, where + key}, std::string("missing key '") + key + "'");
  const json& v = j.at(key);
  constexpr std::int64_t kMin = std::numeric_limits<int>::min(), kMax = std::numeric_limits<int>::max();
  const bool fits = v.is_number_unsigned() ? v.get<std::uint64_t>() <= static_cast<std::uint64_t>(kMax)
                    : v.is_number_integer() ? v.get<std::int64_t>() >= kMin && v.get<std::int64_t>() <= kMax
                                            : false;
  if (!fits) throw InputError(SourceLocation{file, 0, 0, where + key}, std::string("'") + key + "' must be an integer that fits in an int");
  return static_cast<int>(v.get<std::int64_t>());
}

void CheckVersion(const json& j, const std::string& file) {
  const int v = GetInt(j, "format_version", file, "");
  if (v != kRunFormatVersion)
    throw InputError(SourceLocation{file, 0, 0, "format_version"},
                     "format_version " + std::to_string(v) + " is not supported (this formsim reads version " +
                         std::to_string(kRunFormatVersion) + ")");
}

// A CSV table over the caller's text (which must outlive it): the header's names → column index, every row's
// place, checked to have one cell per column; then only the cells of the columns asked for with Column(),
// split once ReadRows() is called (a trace has some 35 columns; a reader needs a dozen).
struct Csv {
  struct Row {
    std::size_t begin, size;  // the row's text in `text`
    int line;                 // 1-based
  };
  std::string file;
  std::string_view text;
  std::map<std::string, int, std::less<>> columns;
  std::vector<Row> row_at;
  std::vector<int> slot_of;      // per file column: its slot among the kept cells, -1 if not kept
  std::vector<int> column_of;    // per slot: its file column
  std::vector<std::string_view> cells;  // the kept cells, row after row, column_of.size() each
  std::vector<int> lines;        // 1-based line number of each row

  std::size_t rows() const { return lines.size(); }
  std::string_view Cell(std::size_t row, int slot) const { return cells[row * column_of.size() + static_cast<std::size_t>(slot)]; }

  // The slot of column `name` (its cells are kept); -1 when absent and not required.
  int Column(std::string_view name, bool required) {
    auto it = columns.find(name);
    if (it == columns.end()) {
      if (required) Fail(file, 1, "missing column '" + std::string(name) + "'");
      return -1;
    }
    int& slot = slot_of[static_cast<std::size_t>(it->second)];
    if (slot < 0) {
      slot = static_cast<int>(column_of.size());
      column_of.push_back(it->second);
    }
    return slot;
  }

  // Splits every row, keeping the cells of the columns asked for.
  void ReadRows() {
    const std::size_t kept = column_of.size();
    const std::size_t last = kept ? static_cast<std::size_t>(*std::max_element(column_of.begin(), column_of.end())) : 0;
    cells.assign(row_at.size() * kept, std::string_view());
    lines.reserve(row_at.size());
    for (std::size_t r = 0; r < row_at.size(); ++r) {
      const std::string_view line = text.substr(row_at[r].begin, row_at[r].size);
      std::string_view* out = cells.data() + r * kept;
      std::size_t start = 0;
      for (std::size_t c = 0; kept && c <= last; ++c) {  // up to the last column kept
        const std::size_t comma = c + 1 < slot_of.size() ? line.find(',', start) : line.size();
        if (slot_of[c] >= 0) out[slot_of[c]] = line.substr(start, comma - start);
        start = comma + 1;
      }
      lines.push_back(row_at[r].line);
    }
  }
};

void SplitInto(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      out.push_back(line.substr(start));
      return;
    }
    out.push_back(line.substr(start, comma - start));
    start = comma + 1;
  }
}

// A CSV table from `text` (viewed, not copied): its header, and every row checked to have one cell per
// column; `path` names it in errors.
Csv ParseCsv(std::string_view all, const std::string& path) {
  Csv csv;
  csv.file = path;
  csv.text = all;
  std::size_t pos = 0;
  int line_no = 0;
  std::vector<std::string_view> cells;
  while (pos < all.size()) {
    std::size_t end = all.find('\n', pos);
    if (end == std::string_view::npos) end = all.size();
    std::string_view line = all.substr(pos, end - pos);
    const std::size_t begin = pos;
    pos = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.empty()) continue;
    if (csv.columns.empty()) {
      SplitInto(line, cells);
      // A name given twice would leave the header one column wider than the map, and a row as wide as the
      // map short of the last column's index.
      for (std::size_t i = 0; i < cells.size(); ++i)
        if (!csv.columns.emplace(std::string(cells[i]), static_cast<int>(i)).second)
          Fail(path, line_no, "column '" + std::string(cells[i]) + "' is named twice in the header");
      csv.slot_of.assign(csv.columns.size(), -1);
      // A header without a final newline leaves pos one past the end.
      const std::string_view rest = all.substr(std::min(pos, all.size()));
      csv.row_at.reserve(static_cast<std::size_t>(std::count(rest.begin(), rest.end(), '\n')) + 1);
      continue;
    }
    const std::size_t found = static_cast<std::size_t>(std::count(line.begin(), line.end(), ',')) + 1;
    if (found != csv.columns.size())
      Fail(path, line_no, "expected " + std::to_string(csv.columns.size()) + " cells, found " + std::to_string(found));
    csv.row_at.push_back({begin, line.size(), line_no});
  }
  if (csv.columns.empty()) Fail(path, 1, "empty file (no header row)");
  return csv;
}

double Number(const Csv& csv, std::size_t row, int col, bool required) {
  if (col < 0) return kNotAvailable;
  const std::string_view cell = csv.Cell(row, col);
  if (cell.empty()) {
    if (required)
      Fail(csv.file, csv.lines[row], "empty cell in required column " + std::to_string(csv.column_of[static_cast<std::size_t>(col)] + 1));
    return kNotAvailable;
  }
  double v = 0.0;
  const auto [p, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), v);
  if (ec != std::errc() || p != cell.data() + cell.size())
    Fail(csv.file, csv.lines[row], "not a number: '" + std::string(cell) + "'");
  return v;
}

std::int64_t Integer(const Csv& csv, std::size_t row, int col) {
  const std::string_view cell = csv.Cell(row, col);
  std::int64_t v = 0;
  const auto [p, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), v);
  if (ec != std::errc() || p != cell.data() + cell.size())
    Fail(csv.file, csv.lines[row], "not an integer: '" + std::string(cell) + "'");
  return v;
}

// The ctrl_iter (formerly nash_iter) cell: -1 when empty (or the column is absent), else a count in [-1, INT_MAX].
int ControllerIterations(const Csv& csv, std::size_t row, int col) {
  if (col < 0 || csv.Cell(row, col).empty()) return -1;
  const std::int64_t v = Integer(csv, row, col);
  if (v < -1 || v > std::numeric_limits<int>::max())
    Fail(csv.file, csv.lines[row], "ctrl_iter " + std::to_string(v) + " is out of range");
  return static_cast<int>(v);
}

// The finished file, or the `.partial` one of an interrupted run (with a warning); "" when neither.
std::string FindData(const std::string& dir, const std::string& name) {
  const fs::path p = fs::path(dir) / name;
  if (fs::exists(p)) return p.string();
  const fs::path partial = fs::path(dir) / (name + ".partial");
  if (fs::exists(partial)) {
    formsim::Logger()->warn("{}: reading the incomplete '{}' (the run did not finish)", dir, partial.string());
    return partial.string();
  }
  return {};
}

bool IsPartial(const std::string& path) { return fs::path(path).extension() == ".partial"; }

// "r1", "r2", ... (snprintf: GCC 12 warns falsely about "r" + std::to_string).
std::string DefaultName(std::size_t k) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "r%zu", k + 1);
  return buf;
}

// The list `key` of `j` (an empty one when absent or null); anything but a list is an error.
const json& ListOr(const json& j, const char* key, const std::string& file, const std::string& where) {
  static const json kEmpty = json::array();
  if (!j.is_object() || !j.contains(key) || j.at(key).is_null()) return kEmpty;
  const json& v = j.at(key);
  if (!v.is_array()) throw InputError(SourceLocation{file, 0, 0, where + key}, std::string("'") + key + "' must be a list");
  return v;
}

SceneVisual ParseVisual(const json& vj, const std::string& vw, const std::string& file) {
  SceneVisual vis;
  vis.role = GetOr<std::string>(vj, "role", "other", file, vw);
  const auto type = Get<std::string>(vj, "type", file, vw);
  vis.pose = GetOr<std::array<double, 6>>(vj, "pose", vis.pose, file, vw);
  if (type == "box") {
    vis.type = SceneVisual::Type::kBox;
    vis.size = Get<std::array<double, 3>>(vj, "size", file, vw);
  } else if (type == "cylinder") {
    vis.type = SceneVisual::Type::kCylinder;
    vis.radius = Get<double>(vj, "radius", file, vw);
    vis.length = Get<double>(vj, "length", file, vw);
  } else if (type == "sphere") {
    vis.type = SceneVisual::Type::kSphere;
    vis.radius = Get<double>(vj, "radius", file, vw);
  } else if (type == "polygon") {
    vis.type = SceneVisual::Type::kPolygon;
    vis.points = Get<std::vector<std::array<double, 2>>>(vj, "points", file, vw);
    vis.z_min = GetOr<double>(vj, "z_min", 0.0, file, vw);
    vis.z_max = GetOr<double>(vj, "z_max", 0.0, file, vw);
    if (vis.points.size() < 3)
      throw InputError(SourceLocation{file, 0, 0, vw + "points"}, "a polygon needs at least 3 points");
  } else {
    throw InputError(SourceLocation{file, 0, 0, vw + "type"},
                     "unknown visual type '" + type + "' (expected box, cylinder, sphere or polygon)");
  }
  return vis;
}

SceneRobot ParseRobot(const json& r, std::size_t k, const std::string& file) {
  const std::string where = "robots[" + std::to_string(k) + "].";
  SceneRobot robot;
  robot.id = GetInt(r, "id", file, where);
  if (robot.id != static_cast<int>(k))
    throw InputError(SourceLocation{file, 0, 0, where + "id"}, "robot ids must be 0, 1, 2, ... in order");
  robot.name = GetOr<std::string>(r, "name", DefaultName(k), file, where);
  robot.color = GetOr<std::array<double, 3>>(r, "color", robot.color, file, where);
  const json& visuals = ListOr(r, "visuals", file, where);
  for (std::size_t v = 0; v < visuals.size(); ++v)
    robot.visuals.push_back(ParseVisual(visuals[v], where + "visuals[" + std::to_string(v) + "].", file));
  return robot;
}

// A circle or polyline path; nullopt (with a warning) for another type, which is not drawn.
std::optional<ScenePath> ParsePath(const json& p, const std::string& where, const std::string& file) {
  const auto type = Get<std::string>(p, "type", file, where);
  ScenePath path;
  path.robot = IsSet(p, "robot") ? GetInt(p, "robot", file, where) : -1;
  if (type == "circle") {
    path.center = Get<std::array<double, 2>>(p, "center", file, where);
    path.radius = Get<double>(p, "radius", file, where);
  } else if (type == "polyline") {
    path.kind = ScenePath::Kind::kPolyline;
    path.points = Get<std::vector<std::array<double, 2>>>(p, "points", file, where);
    path.closed = GetOr<bool>(p, "closed", false, file, where);
    if (path.points.size() < 2)
      throw InputError(SourceLocation{file, 0, 0, where + "points"}, "a polyline needs at least 2 points");
    for (const auto& q : path.points)
      if (!std::isfinite(q[0]) || !std::isfinite(q[1]))
        throw InputError(SourceLocation{file, 0, 0, where + "points"}, "a polyline point is not finite");
  } else {
    formsim::Logger()->warn("{}: {}type '{}' is not drawn (circles and polylines are)", file, where, type);
    return std::nullopt;
  }
  return path;
}

// An obstacle's shapes (older scene.json files have no obstacles).
SceneObstacle ParseObstacle(const json& o, const std::string& where, const std::string& file) {
  SceneObstacle ob;
  ob.name = GetOr<std::string>(o, "name", "", file, where);
  const json& shapes = ListOr(o, "shapes", file, where);
  for (std::size_t k = 0; k < shapes.size(); ++k) {
    const json& s = shapes[k];
    const std::string at = where + "shapes[" + std::to_string(k) + "].";
    SceneObstacleShape sh;
    sh.kind = Get<std::string>(s, "kind", file, at);
    sh.height = GetOr<double>(s, "height_m", 0.0, file, at);
    if (IsSet(s, "radius_m")) {
      sh.is_circle = true;
      sh.center = Get<std::array<double, 2>>(s, "center", file, at);
      sh.radius = Get<double>(s, "radius_m", file, at);
      if (!std::isfinite(sh.center[0]) || !std::isfinite(sh.center[1]) || !(sh.radius > 0) || !std::isfinite(sh.radius))
        throw InputError(SourceLocation{file, 0, 0, at + "radius_m"}, "an obstacle circle needs a finite centre and a radius > 0");
    } else {
      sh.points = Get<std::vector<std::array<double, 2>>>(s, "points", file, at);
      if (sh.points.size() < 3) throw InputError(SourceLocation{file, 0, 0, at + "points"}, "an obstacle polygon needs at least 3 points");
      for (const auto& q : sh.points)
        if (!std::isfinite(q[0]) || !std::isfinite(q[1]))
          throw InputError(SourceLocation{file, 0, 0, at + "points"}, "an obstacle point is not finite");
    }
    ob.shapes.push_back(std::move(sh));
  }
  return ob;
}

}  // namespace

Scene ParseScene(const std::string& text, const std::string& file) {
  const json j = ParseJson(text, file);
  CheckVersion(j, file);
  Scene scene;
  const json& robots = ListOr(j, "robots", file, "");
  for (std::size_t k = 0; k < robots.size(); ++k) scene.robots.push_back(ParseRobot(robots[k], k, file));
  const int n = static_cast<int>(scene.robots.size());
  const json& paths = ListOr(j, "paths", file, "");
  for (std::size_t k = 0; k < paths.size(); ++k) {
    if (auto path = ParsePath(paths[k], "paths[" + std::to_string(k) + "].", file)) scene.paths.push_back(*path);
  }
  const json& obstacles = ListOr(j, "obstacles", file, "");
  for (std::size_t k = 0; k < obstacles.size(); ++k)
    scene.obstacles.push_back(ParseObstacle(obstacles[k], "obstacles[" + std::to_string(k) + "].", file));
  const json& edges = ListOr(j, "edges", file, "");
  for (std::size_t k = 0; k < edges.size(); ++k) {
    const json& e = edges[k];
    const std::string where = "edges[" + std::to_string(k) + "].";
    SceneEdge edge{GetInt(e, "i", file, where), GetInt(e, "j", file, where),
                   GetOr<double>(e, "desired_m", 0.0, file, where)};
    if (edge.i < 0 || edge.i >= n || edge.j < 0 || edge.j >= n)
      throw InputError(SourceLocation{file, 0, 0, where + "i"}, "edge names a robot that does not exist");
    scene.edges.push_back(edge);
  }
  const json& events = ListOr(j, "events", file, "");
  for (std::size_t k = 0; k < events.size(); ++k) {
    const json& e = events[k];
    const std::string where = "events[" + std::to_string(k) + "].";
    SceneEvent ev;
    ev.t = Get<double>(e, "t", file, where);
    ev.label = GetOr<std::string>(e, "label", "", file, where);
    ev.action = GetOr<std::string>(e, "action", "", file, where);
    ev.robot = IsSet(e, "robot") ? GetInt(e, "robot", file, where) : -1;
    ev.fault = GetOr<bool>(e, "fault", true, file, where);
    if (!std::isfinite(ev.t)) throw InputError(SourceLocation{file, 0, 0, where + "t"}, "an event's time is not finite");
    if (ev.robot >= n) throw InputError(SourceLocation{file, 0, 0, where + "robot"}, "event names a robot that does not exist");
    scene.events.push_back(std::move(ev));
  }
  if (j.contains("bounds")) {
    scene.bounds_min = Get<std::array<double, 2>>(j.at("bounds"), "min", file, "bounds.");
    scene.bounds_max = Get<std::array<double, 2>>(j.at("bounds"), "max", file, "bounds.");
  }
  return scene;
}

RunInfo ReadRunInfo(const std::string& dir) {
  if (!fs::is_directory(dir)) Fail(dir, 0, "no such run directory");
  const std::string run_json = (fs::path(dir) / "run.json").string();
  if (!fs::exists(run_json)) Fail(run_json, 0, "missing: not a formsim run directory");
  const json rj = ParseJson(ReadText(run_json), run_json);
  CheckVersion(rj, run_json);
  RunInfo info;
  info.format_version = kRunFormatVersion;
  info.status = GetOr<std::string>(rj, "status", "complete", run_json, "");
  info.dt_s = GetOr<double>(rj, "dt_s", 0.0, run_json, "");
  info.world_file = GetOr<std::string>(rj, "world_file", "", run_json, "");
  if (info.status != "complete") formsim::Logger()->warn("{}: the run's status is '{}'", run_json, info.status);
  return info;
}

// A file still being written ends with whatever its writer had flushed: up to its last complete line.
std::string_view CompleteLines(std::string_view text, bool growing) {
  if (!growing) return text;
  const std::size_t last = text.rfind('\n');
  return last == std::string_view::npos ? std::string_view() : text.substr(0, last + 1);
}

std::vector<TickSample> ParseTrace(std::string_view text, const std::string& file, const Scene& scene, bool growing) {
  Csv trace = ParseCsv(CompleteLines(text, growing), file);
  const std::size_t n_robots = scene.robots.size();
  const int c_tick = trace.Column("tick", true), c_t = trace.Column("t", true), c_robot = trace.Column("robot", true);
  const int c_x = trace.Column("x", true), c_y = trace.Column("y", true), c_yaw = trace.Column("yaw", true);
  const int c_ex = trace.Column("est_x", false), c_ey = trace.Column("est_y", false),
            c_eyaw = trace.Column("est_yaw", false);
  const int c_xe = trace.Column("x_e", false), c_ye = trace.Column("y_e", false),
            c_ae = trace.Column("alpha_e", false), c_nash = trace.Column("ctrl_iter", false) >= 0 ? trace.Column("ctrl_iter", false)
                                                                               : trace.Column("nash_iter", false);  // before formsim 0.2
  const int c_cxx = trace.Column("est_cov_xx", false), c_cxy = trace.Column("est_cov_xy", false),
            c_cyy = trace.Column("est_cov_yy", false), c_msgs = trace.Column("msgs_sent", false);
  const int c_faults = trace.Column("faults", false);
  trace.ReadRows();

  std::vector<TickSample> samples;
  std::vector<std::vector<bool>> seen;  // per sample and robot: a row was read
  std::vector<int> first_line;          // per sample: the line of its first row
  for (std::size_t r = 0; r < trace.rows(); ++r) {
    const int line = trace.lines[r];
    const std::int64_t tick = Integer(trace, r, c_tick);
    const std::int64_t robot = Integer(trace, r, c_robot);
    if (robot < 0 || static_cast<std::size_t>(robot) >= n_robots)
      Fail(file, line, "robot " + std::to_string(robot) + " is not in scene.json (" + std::to_string(n_robots) +
                           " robots)");
    if (samples.empty() || samples.back().tick != tick) {
      if (!samples.empty() && tick < samples.back().tick) Fail(file, line, "rows are not sorted by tick");
      TickSample s;
      s.tick = tick;
      s.t = Number(trace, r, c_t, true);
      s.robots.assign(n_robots, RobotSample{kNotAvailable, kNotAvailable, kNotAvailable});
      s.edges.assign(scene.edges.size(), EdgeSample{});
      samples.push_back(std::move(s));
      seen.emplace_back(n_robots, false);
      first_line.push_back(line);
    }
    if (seen.back()[static_cast<std::size_t>(robot)])
      Fail(file, line, "a second row for robot " + std::to_string(robot) + " at tick " + std::to_string(tick));
    seen.back()[static_cast<std::size_t>(robot)] = true;
    RobotSample& rs = samples.back().robots[static_cast<std::size_t>(robot)];
    rs.x = Number(trace, r, c_x, true);
    rs.y = Number(trace, r, c_y, true);
    rs.yaw = Number(trace, r, c_yaw, true);
    rs.est_x = Number(trace, r, c_ex, false);
    rs.est_y = Number(trace, r, c_ey, false);
    rs.est_yaw = Number(trace, r, c_eyaw, false);
    rs.x_e = Number(trace, r, c_xe, false);
    rs.y_e = Number(trace, r, c_ye, false);
    rs.alpha_e = Number(trace, r, c_ae, false);
    rs.ctrl_iter = ControllerIterations(trace, r, c_nash);
    rs.est_cov_xx = Number(trace, r, c_cxx, false);
    rs.est_cov_xy = Number(trace, r, c_cxy, false);
    rs.est_cov_yy = Number(trace, r, c_cyy, false);
    rs.msgs_sent = Number(trace, r, c_msgs, false);
    if (const double f = Number(trace, r, c_faults, false); std::isfinite(f) && f > 0) rs.faults = static_cast<unsigned>(f);
  }
  if (growing && samples.size() > 1 &&
      std::find(seen.back().begin(), seen.back().end(), false) != seen.back().end()) {  // cut within its last tick
    samples.pop_back();
    seen.pop_back();
  }
  if (samples.empty()) Fail(file, 1, "no rows after the header");
  for (std::size_t k = 0; k < samples.size(); ++k)
    for (std::size_t i = 0; i < n_robots; ++i)
      if (!seen[k][i])
        Fail(file, first_line[k], "tick " + std::to_string(samples[k].tick) + " has no row for robot " + std::to_string(i));
  return samples;
}

void ParseFormation(std::string_view text, const std::string& file, std::vector<TickSample>& samples, bool growing) {
  Csv f = ParseCsv(CompleteLines(text, growing), file);
  const int c_ftick = f.Column("tick", true), c_edge = f.Column("edge", true);
  const int c_s = f.Column("s_ij", true), c_des = f.Column("desired", false), c_err = f.Column("error", true);
  f.ReadRows();
  const std::size_t n_edges = samples.empty() ? 0 : samples.front().edges.size();  // the same at every tick
  std::map<std::int64_t, std::size_t> index_of_tick;
  for (std::size_t k = 0; k < samples.size(); ++k) index_of_tick.emplace(samples[k].tick, k);
  for (std::size_t r = 0; r < f.rows(); ++r) {
    const std::int64_t tick = Integer(f, r, c_ftick);
    const std::int64_t edge = Integer(f, r, c_edge);
    if (edge < 0 || static_cast<std::size_t>(edge) >= n_edges)
      Fail(file, f.lines[r], "edge " + std::to_string(edge) + " is not in scene.json");
    auto it = index_of_tick.find(tick);
    if (growing && it == index_of_tick.end() && !samples.empty() && tick > samples.back().tick) continue;  // not in the trace yet
    if (it == index_of_tick.end()) Fail(file, f.lines[r], "tick " + std::to_string(tick) + " is not in trace.csv");
    EdgeSample& es = samples[it->second].edges.at(static_cast<std::size_t>(edge));
    es.s_ij = Number(f, r, c_s, false);
    es.desired = Number(f, r, c_des, false);
    es.error = Number(f, r, c_err, false);
  }
}

RunData LoadRunDirectory(const std::string& dir) {
  RunData run;
  run.dir = dir;
  run.info = ReadRunInfo(dir);

  const std::string scene_json = FindData(dir, "scene.json");
  if (scene_json.empty()) Fail((fs::path(dir) / "scene.json").string(), 0, "missing");
  run.scene = ParseScene(ReadText(scene_json), scene_json);

  const std::string trace_csv = FindData(dir, "trace.csv");
  if (trace_csv.empty()) Fail((fs::path(dir) / "trace.csv").string(), 0, "missing");
  // A run still being written (run.json "running") may have its .partial files cut anywhere.
  const bool growing = run.info.status == "running";
  run.samples = ParseTrace(MappedFile(trace_csv).text(), trace_csv, run.scene, growing && IsPartial(trace_csv));

  const std::size_t n_edges = run.scene.edges.size();
  if (n_edges > 0) {
    const std::string formation_csv = FindData(dir, "formation.csv");
    if (formation_csv.empty())
      formsim::Logger()->warn("{}: scene.json lists {} edges but there is no formation.csv", dir, n_edges);
    else
      ParseFormation(MappedFile(formation_csv).text(), formation_csv, run.samples, growing && IsPartial(formation_csv));
  }
  return run;
}

}  // namespace formsim::render
