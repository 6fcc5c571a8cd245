// URDF -> RobotModel. Parsing is urdfdom's; this file turns its tree into merged bodies, resolves
// meshes through the model search path, and finds the differential drive.
#include "formsim/sim/urdf_loader.hpp"

#include "formsim/core/text_location.hpp"

#include <console_bridge/console.h>

#include <LinearMath/btConvexHullComputer.h>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <list>
#include <map>
#include <mutex>
#include <sstream>
#include <tuple>

#include "formsim/core/atomic_file.hpp"
#include "formsim/core/logging.hpp"

namespace formsim::sim {
namespace {

namespace fs = std::filesystem;

// A joint axis counts as lateral (a wheel candidate) within this angle of the root frame's y axis.
constexpr double kLateralAxisCos = 0.966;  // cos(15 deg)
// Wheels on one side must agree in radius within this fraction to form a skid-steer set.
constexpr double kWheelRadiusAgreement = 0.10;
// ... and their centres in height within this distance [m].
constexpr double kWheelHeightAgreementM = 0.01;
// A wheel centre closer than this to the root's x-z plane has no side [m].
constexpr double kMinWheelLateralOffsetM = 0.005;
// Moving bodies without mass get this mass [kg] and the inertia of a sphere of kMinBodyRadiusM.
constexpr double kMinBodyMassKg = 0.001;
constexpr double kMinBodyRadiusM = 0.01;
// Relative tolerance of the inertia triangle inequality I1 + I2 >= I3 (rounding in the URDF's decimals).
constexpr double kInertiaTriangleTolerance = 1e-6;
// Drive wheel radii outside this range [m] are refused: the same range as a world's wheel_radius override
// (scenario/ranges.hpp); 1 mm to 10 m keeps contact and motor numbers well inside single precision.
constexpr double kMinWheelRadiusM = 1e-3, kMaxWheelRadiusM = 10.0;
// Total robot mass [kg]: accurate range (no message), and the range outside which it is an error.
constexpr double kAccurateMinTotalMassKg = 0.05, kAccurateMaxTotalMassKg = 1000.0;
constexpr double kMinTotalMassKg = 0.01, kMaxTotalMassKg = 1e5;
// Collision geometry (worlds/README.md, 'Ranges'): every size of a box, cylinder or sphere and every extent
// of a mesh hull [m], and how far a collision shape or a joint sits from its link's or parent's frame [m].
// Below 0.1 mm a shape is all collision margin (Bullet's is 1 mm); a robot part beyond 100 m (the world's
// position range is 10 km) is a units mistake, and it lifted a robot to z = 5e8 m that then barely moved
// while the health limits, made from its size, grew with it.
constexpr double kMinShapeSizeM = 1e-4, kMaxShapeSizeM = 100.0;
constexpr double kMaxShapeOffsetM = 100.0;
// Defaults when neither the URDF nor the world gives a motor limit (see worlds/README.md).
constexpr double kDefaultRimSpeedMps = 5.0;
constexpr double kGravityMps2 = 9.81;

// Line and column (1-based) of byte offset `pos` in `text`.
SourceLocation LocationAt(const std::string& file, const std::string& text, std::size_t pos, std::string key = {}) {
  SourceLocation loc{file, 1, 1, std::move(key)};
  for (std::size_t i = 0; i < pos && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++loc.line;
      loc.column = 1;
    } else {
      ++loc.column;
    }
  }
  return loc;
}

// Finds the element <tag ... name="NAME"> in the raw text, to give line:col for errors about it.
// (Locating only: the XML itself is parsed by urdfdom.)
SourceLocation LocateElement(const std::string& file, const std::string& text, const std::string& tag,
                             const std::string& name) {
  const std::string needle = "name=\"" + name + "\"";
  for (std::size_t pos = text.find(needle); pos != std::string::npos; pos = text.find(needle, pos + 1)) {
    const std::size_t open = text.rfind('<', pos);
    const std::size_t comment = text.rfind("<!--", pos);  // an element quoted in a comment is not the element
    if (comment != std::string::npos && text.find("-->", comment + 4) > pos) continue;
    if (open != std::string::npos && text.compare(open + 1, tag.size(), tag) == 0 &&
        text.find('>', open) > pos)
      return LocationAt(file, text, open, "<" + tag + " name=\"" + name + "\">");
  }
  return {file, 0, 0, "<" + tag + " name=\"" + name + "\">"};
}

// urdfdom's messages name the element they are about as "Joint [name]" or "link [name]" but give no line:
// the first such element that the text has, located; else the file alone.
SourceLocation LocateNamedElement(const std::string& file, const std::string& text, const std::string& message) {
  // A plain scan, not std::regex: libstdc++'s regex recurses per character and a name can be long.
  for (std::size_t open = message.find(" ["); open != std::string::npos; open = message.find(" [", open + 1)) {
    const std::size_t close = message.find(']', open + 2);
    if (close == std::string::npos) break;
    // The word before " [", lower-cased: "joint" or "link" (a longer word, e.g. "sublink", is neither).
    std::size_t begin = open;
    while (begin > 0 && open - begin < 6 && std::isalpha(static_cast<unsigned char>(message[begin - 1]))) --begin;
    std::string word = message.substr(begin, open - begin);
    for (char& c : word) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (word != "joint" && word != "link") continue;
    const SourceLocation loc = LocateElement(file, text, word, message.substr(open + 2, close - open - 2));
    if (loc.line > 0) return loc;
  }
  return SourceLocation{file};
}

// Positions of "$(" and "${" outside XML comments: xacro leftovers.
std::vector<std::size_t> FindXacroLeftovers(const std::string& text) {
  std::vector<std::size_t> out;
  bool in_comment = false;
  for (std::size_t i = 0; i + 1 < text.size(); ++i) {
    if (!in_comment && text.compare(i, 4, "<!--") == 0) in_comment = true;
    if (in_comment && text.compare(i, 3, "-->") == 0) in_comment = false;
    if (!in_comment && text[i] == '$' && (text[i + 1] == '(' || text[i + 1] == '{')) out.push_back(i);
  }
  return out;
}

// Collects urdfdom's console_bridge messages while parsing.
class CapturingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) messages.push_back(text);
  }
  std::vector<std::string> messages;
};

Eigen::Isometry3d ToIsometry(const urdf::Pose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  Eigen::Quaterniond q(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z);
  t.linear() = q.normalized().toRotationMatrix();
  return t;
}

// Resolves a mesh URI: package://PKG/rest through the search path, file:// and relative paths against
// the URDF's folder and then the search path. Returns "" if not found.
std::string ResolveMesh(const std::string& uri, const fs::path& urdf_dir, const std::vector<std::string>& search) {
  auto exists = [](const fs::path& p) { std::error_code ec; return fs::is_regular_file(p, ec); };
  if (uri.rfind("package://", 0) == 0) {
    const std::string rest = uri.substr(10);
    const auto slash = rest.find('/');
    const std::string pkg = rest.substr(0, slash);
    const std::string sub = slash == std::string::npos ? "" : rest.substr(slash + 1);
    std::vector<fs::path> roots;
    for (const auto& s : search) roots.emplace_back(s);
    roots.push_back(urdf_dir);
    roots.push_back(urdf_dir.parent_path());
    for (const auto& r : roots) {
      // A folder that holds the package, the package folder itself, or a folder that holds its files.
      for (const fs::path& cand : {r / pkg / sub, r.filename() == pkg ? r / sub : fs::path(), r / sub})
        if (!cand.empty() && exists(cand)) return cand.string();
    }
    return "";
  }
  std::string path = uri.rfind("file://", 0) == 0 ? uri.substr(7) : uri;
  const fs::path p(path);
  if (p.is_absolute()) return exists(p) ? p.string() : "";
  if (exists(urdf_dir / p)) return (urdf_dir / p).string();
  for (const auto& s : search)
    if (exists(fs::path(s) / p)) return (fs::path(s) / p).string();
  return "";
}

// Loads a mesh file's vertices (with node transforms and `scale`) through assimp and reduces them to
// their convex hull. Returns false with `error` set on failure.
bool LoadMeshHull(const std::string& path, const Eigen::Vector3d& scale, std::vector<Eigen::Vector3d>& out,
                  std::string& error) {
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices);
  if (!scene || !scene->mRootNode) {
    error = importer.GetErrorString();
    return false;
  }
  std::vector<double> coords;
  std::function<void(const aiNode*, const aiMatrix4x4&)> walk = [&](const aiNode* node, const aiMatrix4x4& parent) {
    const aiMatrix4x4 t = parent * node->mTransformation;
    for (unsigned m = 0; m < node->mNumMeshes; ++m) {
      const aiMesh* mesh = scene->mMeshes[node->mMeshes[m]];
      for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
        const aiVector3D p = t * mesh->mVertices[v];
        coords.push_back(p.x * scale.x());
        coords.push_back(p.y * scale.y());
        coords.push_back(p.z * scale.z());
      }
    }
    for (unsigned c = 0; c < node->mNumChildren; ++c) walk(node->mChildren[c], t);
  };
  walk(scene->mRootNode, aiMatrix4x4());
  if (coords.size() < 12) {
    error = "fewer than 4 vertices";
    return false;
  }
  btConvexHullComputer hull;
  hull.compute(coords.data(), 3 * static_cast<int>(sizeof(double)), static_cast<int>(coords.size() / 3), 0, 0);
  out.clear();
  for (int i = 0; i < hull.vertices.size(); ++i)
    out.emplace_back(hull.vertices[i].x(), hull.vertices[i].y(), hull.vertices[i].z());
  return out.size() >= 4;
}

// Rolling radius of a wheel about `axis` (unit, body frame) from its collision shapes placed in the body frame.
double WheelRadius(const std::vector<PlacedShape>& shapes, const Eigen::Vector3d& axis) {
  double r = 0.0;
  auto radial = [&](const Eigen::Vector3d& p) { return (p - p.dot(axis) * axis).norm(); };
  for (const auto& ps : shapes) {
    const Shape& s = ps.shape;
    const Eigen::Isometry3d& t = ps.pose;
    switch (s.type) {
      case ShapeType::kSphere: r = std::max(r, radial(t.translation()) + s.radius); break;
      case ShapeType::kCylinder: {
        const Eigen::Vector3d n = t.linear() * Eigen::Vector3d::UnitZ();
        if (std::abs(n.dot(axis)) > kLateralAxisCos) r = std::max(r, radial(t.translation()) + s.radius);
        else r = std::max(r, radial(t.translation()) + 0.5 * s.length);  // odd: cylinder across the axis
        break;
      }
      case ShapeType::kBox:
        for (int i = 0; i < 8; ++i)
          r = std::max(r, radial(t * Eigen::Vector3d((i & 1 ? 0.5 : -0.5) * s.box_size.x(),
                                                     (i & 2 ? 0.5 : -0.5) * s.box_size.y(),
                                                     (i & 4 ? 0.5 : -0.5) * s.box_size.z())));
        break;
      case ShapeType::kConvexHull:
        for (const auto& p : s.points) r = std::max(r, radial(t * p));
        break;
    }
  }
  return r;
}

// urdfdom's tree of a URDF text and what it logged while parsing.
struct ParsedUrdf {
  urdf::ModelInterfaceSharedPtr model;  // nullptr if the text is not a valid URDF
  CapturingHandler log;
};

// The last `capacity` results of an expensive load, the least recently used dropped first: a team of N
// robots from one file loads it once, and a long session that loads many different files (a Python study over
// wheel radii, a fuzzer) stays bounded in memory. Not synchronized: its user holds a mutex.
template <class Key, class Value>
class RecentCache {
 public:
  explicit RecentCache(std::size_t capacity) : capacity_(capacity) {}
  const Value* Find(const Key& key) {
    for (auto it = items_.begin(); it != items_.end(); ++it) {
      if (it->first != key) continue;
      items_.splice(items_.begin(), items_, it);
      return &items_.front().second;
    }
    return nullptr;
  }
  void Insert(Key key, Value value) {
    items_.emplace_front(std::move(key), std::move(value));
    if (items_.size() > capacity_) items_.pop_back();
  }

 private:
  std::size_t capacity_;
  std::list<std::pair<Key, Value>> items_;  // most recently used first
};

// Distinct URDF texts and meshes kept parsed (a world's models, with room to spare).
constexpr std::size_t kParsedUrdfCacheEntries = 16, kMeshHullCacheEntries = 64;

// urdfdom's tree of a URDF text, parsed once while it is in use (RecentCache). Keyed by the text itself, so an
// edited file is parsed again. A text urdfdom refuses is not kept: loading it throws, and nothing runs.
ParsedUrdf ParseCached(const std::string& text) {
  static std::mutex mutex;
  static RecentCache<std::string, ParsedUrdf> cache(kParsedUrdfCacheEntries);
  const std::lock_guard<std::mutex> lock(mutex);  // also serializes console_bridge's global handler
  if (const ParsedUrdf* hit = cache.Find(text)) return *hit;
  ParsedUrdf p;
  console_bridge::useOutputHandler(&p.log);
  try {
    p.model = urdf::parseURDF(text);
  } catch (const std::exception& e) {
    p.log.messages.push_back(e.what());
  }
  console_bridge::restorePreviousOutputHandler();
  if (p.model) cache.Insert(text, p);
  return p;
}

// LoadMeshHull once per distinct (file contents, scale) while in use: robots of one model share their hulls.
// A mesh that does not load is not kept (the URDF is refused).
bool LoadMeshHullCached(const std::string& path, const Eigen::Vector3d& scale, std::vector<Eigen::Vector3d>& out,
                        std::string& error) {
  static std::mutex mutex;
  static RecentCache<std::tuple<std::string, double, double, double>, std::vector<Eigen::Vector3d>> cache(
      kMeshHullCacheEntries);
  std::string bytes;
  try {
    bytes = ReadFile(path);
  } catch (const std::exception&) {
    return LoadMeshHull(path, scale, out, error);  // let assimp say why
  }
  auto key = std::make_tuple(path + '\n' + bytes, scale.x(), scale.y(), scale.z());
  const std::lock_guard<std::mutex> lock(mutex);
  if (const auto* hit = cache.Find(key)) {
    out = *hit;
    error.clear();
    return true;
  }
  if (!LoadMeshHull(path, scale, out, error)) return false;
  cache.Insert(std::move(key), out);
  return true;
}

class Loader {
 public:
  Loader(std::string path, const ModelOptions& options) : path_(std::move(path)), opt_(options) {}

  RobotModel Load() {
    std::string text;
    try {
      text = ReadFile(path_);
    } catch (const std::exception&) {
      throw InputError(opt_.location.file.empty() ? SourceLocation{path_} : opt_.location,
                       "cannot read URDF file '" + path_ + "'");
    }
    RequireUtf8(path_, text, "a URDF");  // names and strings go into run.json and summary.json
    text_ = text;
    model_.file = path_;
    urdf::ModelInterfaceSharedPtr urdf = Parse();
    model_.name = urdf->getName();
    Build(*urdf);
    CheckMassRange();
    ClassifyDrive();
    ClassifyCasters();
    CollectVisuals(*urdf);
    for (const auto& w : warnings_.Warnings()) model_.warnings.push_back(w);
    return std::move(model_);
  }

 private:
  urdf::ModelInterfaceSharedPtr Parse() {
    const ParsedUrdf parsed = ParseCached(text_);
    const urdf::ModelInterfaceSharedPtr& urdf = parsed.model;
    const CapturingHandler& handler = parsed.log;
    const auto leftovers = FindXacroLeftovers(text_);
    if (!urdf) {
      std::string reason;
      for (const auto& m : handler.messages) reason += (reason.empty() ? "" : "; ") + m;
      if (!leftovers.empty()) {
        const std::size_t end = text_.find_first_of(")}", leftovers[0]);
        const std::string snippet = text_.substr(leftovers[0], end == std::string::npos ? 20 : end - leftovers[0] + 1);
        throw InputError(LocationAt(path_, text_, leftovers[0]),
                         "xacro leftover '" + snippet + "': this is a xacro template, not a URDF (expand it with "
                         "xacro first); urdfdom says: " + reason);
      }
      throw InputError(LocateNamedElement(path_, text_, reason),
                       "not a valid URDF: " + (reason.empty() ? "urdfdom could not parse it" : reason));
    }
    for (std::size_t pos : leftovers) {
      const std::size_t end = text_.find_first_of(")}", pos);
      warnings_.Warning(LocationAt(path_, text_, pos),
                        "xacro leftover '" + text_.substr(pos, end == std::string::npos ? 20 : end - pos + 1) +
                            "' kept literally");
      if (warnings_.All().size() > 3) break;  // one is enough to tell the story; names stay literal
    }
    return urdf;
  }

  // The robot's total mass against the range single-precision Bullet simulates accurately (measured on the
  // formsim_diffbot with every mass and inertia scaled, scripted 1 m circle: radius error 0.001 % from
  // 0.061 to 61 kg, 0.007 % at 610 kg, 0.064 % at 6.1 t, 0.7 % at 61 t; at 6.1 g the circle is 2.5 m).
  void CheckMassRange() {
    const double m = model_.total_mass;
    const SourceLocation where = LocateElement(path_, text_, "robot", model_.name);
    const std::string figure = "the robot's total mass " + Fmt(m) + " kg";
    if (m < kMinTotalMassKg || m > kMaxTotalMassKg)
      throw InputError(where, figure + " is outside [" + Fmt(kMinTotalMassKg) + ", " + Fmt(kMaxTotalMassKg) +
                                  "] kg, where single-precision Bullet is not accurate (worlds/README.md, 'Ranges')");
    if (m < kAccurateMinTotalMassKg || m > kAccurateMaxTotalMassKg)
      warnings_.Warning(where, figure + " is outside [" + Fmt(kAccurateMinTotalMassKg) + ", " + Fmt(kAccurateMaxTotalMassKg) +
                                   "] kg, where formsim is accurate to 0.01 % (worlds/README.md, 'Ranges')");
  }

  void AddShape(const urdf::Geometry& g, const Eigen::Isometry3d& pose_in_body, const std::string& link,
                std::vector<PlacedShape>& out, bool for_collision) {
    PlacedShape ps;
    ps.pose = pose_in_body;
    ps.link = link;
    switch (g.type) {
      case urdf::Geometry::BOX: {
        const auto& b = static_cast<const urdf::Box&>(g);
        ps.shape.type = ShapeType::kBox;
        ps.shape.box_size = Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z);
        break;
      }
      case urdf::Geometry::CYLINDER: {
        const auto& c = static_cast<const urdf::Cylinder&>(g);
        ps.shape.type = ShapeType::kCylinder;
        ps.shape.radius = c.radius;
        ps.shape.length = c.length;
        break;
      }
      case urdf::Geometry::SPHERE:
        ps.shape.type = ShapeType::kSphere;
        ps.shape.radius = static_cast<const urdf::Sphere&>(g).radius;
        break;
      case urdf::Geometry::MESH: {
        const auto& m = static_cast<const urdf::Mesh&>(g);
        auto search = opt_.model_paths;
        for (auto& p : ModelPathFromEnvironment()) search.push_back(p);
        const std::string file = ResolveMesh(m.filename, fs::path(path_).parent_path(), search);
        const SourceLocation where = LocateElement(path_, text_, "link", link);
        const char* what = for_collision ? "collision" : "visual";
        // A missing or unreadable collision mesh is an error: leaving it out would silently drop, say, a
        // chassis's collision geometry. A visual mesh only changes the drawing (warning; drawn from the
        // collision geometry, as the shipped TurtleBot3 models are, whose meshes are not in the repository).
        if (file.empty()) {
          const std::string msg = "link '" + link + "': " + what + " mesh '" + m.filename +
                                  "' not found (searched next to the URDF, in --model-path / the world's model_paths "
                                  "and FORMSIM_MODEL_PATH)";
          if (for_collision) throw InputError(where, msg);
          warnings_.Warning(where, msg + "; drawn from collision geometry");
          return;
        }
        std::string error;
        if (!LoadMeshHullCached(file, Eigen::Vector3d(m.scale.x, m.scale.y, m.scale.z), ps.shape.points, error)) {
          const std::string msg = "link '" + link + "': " + what + " mesh '" + file + "' could not be read (" + error + ")";
          if (for_collision) throw InputError(where, msg);
          warnings_.Warning(where, msg + "; left out");
          return;
        }
        ps.shape.type = ShapeType::kConvexHull;
        ps.shape.source = file;
        break;
      }
    }
    if (for_collision) CheckShapeRange(ps, link);
    out.push_back(std::move(ps));
  }

  // A collision shape's sizes and place within the ranges above (an input error at the link's line).
  void CheckShapeRange(const PlacedShape& ps, const std::string& link) const {
    const SourceLocation where = LocateElement(path_, text_, "link", link);
    auto size_ok = [](double v) { return std::isfinite(v) && v >= kMinShapeSizeM && v <= kMaxShapeSizeM; };
    auto refuse = [&](const std::string& what, const std::string& value, double lo, double hi) {
      throw InputError(where, "link '" + link + "': collision " + what + " " + value + " m is outside [" + Fmt(lo) + ", " + Fmt(hi) +
                                  "] m (worlds/README.md, 'Ranges')");
    };
    const Shape& sh = ps.shape;
    switch (sh.type) {
      case ShapeType::kBox:
        for (int k = 0; k < 3; ++k)
          if (!size_ok(sh.box_size(k)))
            refuse("box size", "[" + Fmt(sh.box_size(0)) + ", " + Fmt(sh.box_size(1)) + ", " + Fmt(sh.box_size(2)) + "]",
                   kMinShapeSizeM, kMaxShapeSizeM);
        break;
      case ShapeType::kCylinder:
        if (!size_ok(sh.radius)) refuse("cylinder radius", Fmt(sh.radius), kMinShapeSizeM, kMaxShapeSizeM);
        if (!size_ok(sh.length)) refuse("cylinder length", Fmt(sh.length), kMinShapeSizeM, kMaxShapeSizeM);
        break;
      case ShapeType::kSphere:
        if (!size_ok(sh.radius)) refuse("sphere radius", Fmt(sh.radius), kMinShapeSizeM, kMaxShapeSizeM);
        break;
      case ShapeType::kConvexHull:
        for (const Eigen::Vector3d& p : sh.points)
          if (!p.allFinite() || p.cwiseAbs().maxCoeff() > kMaxShapeSizeM)
            refuse("mesh '" + sh.source + "' reaches", Fmt(p.cwiseAbs().maxCoeff()), 0.0, kMaxShapeSizeM);
        break;
    }
    const Eigen::Vector3d t = ps.pose.translation();
    if (!ps.pose.matrix().allFinite() || t.norm() > kMaxShapeOffsetM)
      refuse("origin (in its body, fixed joints merged) at distance", Fmt(t.norm()), 0.0, kMaxShapeOffsetM);
  }

  void Build(const urdf::ModelInterface& urdf) {
    const urdf::LinkConstSharedPtr root = urdf.getRoot();
    if (!root) throw InputError(SourceLocation{path_}, "the URDF has no root link");
    model_.root_link = root->name;
    std::vector<urdf::LinkSharedPtr> links;
    urdf.getLinks(links);
    for (const auto& l : links) model_.links.push_back(l->name);

    // Depth-first from the root: a fixed joint merges the child into its parent's body.
    struct Item { urdf::LinkConstSharedPtr link; int body; Eigen::Isometry3d in_body; };
    std::vector<Item> stack{{root, NewBody(root->name, -1), Eigen::Isometry3d::Identity()}};
    model_.body_in_root.push_back(Eigen::Isometry3d::Identity());
    std::vector<Eigen::Vector3d> com_sum(1, Eigen::Vector3d::Zero());
    while (!stack.empty()) {
      Item it = stack.back();
      stack.pop_back();
      Body& body = model_.bodies[it.body];
      body.links.push_back(it.link->name);
      link_body_[it.link->name] = it.body;
      link_in_body_[it.link->name] = it.in_body;
      AddInertial(*it.link, it.body, it.in_body);
      for (const auto& c : it.link->collision_array)
        if (c && c->geometry) AddShape(*c->geometry, it.in_body * ToIsometry(c->origin), it.link->name, body.collisions, true);
      // Children in reverse so that the stack pops them in urdfdom's (name) order.
      for (auto j = it.link->child_joints.rbegin(); j != it.link->child_joints.rend(); ++j) {
        const urdf::Joint& joint = **j;
        urdf::LinkSharedPtr child;
        urdf.getLink(joint.child_link_name, child);
        const Eigen::Isometry3d origin = ToIsometry(joint.parent_to_joint_origin_transform);
        if (!origin.matrix().allFinite() || origin.translation().norm() > kMaxShapeOffsetM)
          throw InputError(LocateElement(path_, text_, "joint", joint.name),
                           "joint '" + joint.name + "': its origin at distance " + Fmt(origin.translation().norm()) +
                               " m from its parent is outside [0, " + Fmt(kMaxShapeOffsetM) + "] m (worlds/README.md, 'Ranges')");
        if (joint.type == urdf::Joint::FIXED) {
          stack.push_back({child, it.body, it.in_body * origin});
          continue;
        }
        if (joint.type == urdf::Joint::FLOATING || joint.type == urdf::Joint::PLANAR) {
          throw InputError(LocateElement(path_, text_, "joint", joint.name),
                           "joint '" + joint.name + "' is " +
                               (joint.type == urdf::Joint::FLOATING ? "floating" : "planar") +
                               ": formsim supports continuous, revolute, prismatic and fixed joints");
        }
        Joint mj;
        mj.name = joint.name;
        mj.type = joint.type == urdf::Joint::CONTINUOUS ? JointType::kContinuous
                  : joint.type == urdf::Joint::REVOLUTE ? JointType::kRevolute
                                                         : JointType::kPrismatic;
        mj.parent_body = it.body;
        mj.parent_to_joint = it.in_body * origin;
        Eigen::Vector3d axis(joint.axis.x, joint.axis.y, joint.axis.z);
        if (axis.norm() < 1e-9) {
          throw InputError(LocateElement(path_, text_, "joint", joint.name),
                           "joint '" + joint.name + "' has a zero <axis>");
        }
        mj.axis = axis.normalized();
        if (joint.limits) {
          mj.lower = joint.limits->lower;
          mj.upper = joint.limits->upper;
          mj.effort = joint.limits->effort;
          mj.velocity = joint.limits->velocity;
        }
        if (joint.dynamics) {
          mj.damping = joint.dynamics->damping;
          mj.friction = joint.dynamics->friction;
        }
        const int child_body = NewBody(child->name, static_cast<int>(model_.joints.size()));
        mj.child_body = child_body;
        model_.joints.push_back(mj);
        model_.body_in_root.push_back(model_.body_in_root[it.body] * mj.parent_to_joint);
        stack.push_back({child, child_body, Eigen::Isometry3d::Identity()});
      }
    }
    FinishInertia();
  }

  int NewBody(const std::string& name, int parent_joint) {
    Body b;
    b.name = name;
    b.parent_joint = parent_joint;
    model_.bodies.push_back(std::move(b));
    mass_moments_.push_back(Eigen::Vector3d::Zero());
    inertia_parts_.emplace_back();
    return static_cast<int>(model_.bodies.size()) - 1;
  }

  void AddInertial(const urdf::Link& link, int body, const Eigen::Isometry3d& link_in_body) {
    if (!link.inertial) return;
    const urdf::Inertial& in = *link.inertial;
    if (in.mass < 0) {
      throw InputError(LocateElement(path_, text_, "link", link.name), "link '" + link.name + "' has a negative mass");
    }
    if (in.mass == 0) return;
    const Eigen::Isometry3d frame = link_in_body * ToIsometry(in.origin);
    Eigen::Matrix3d inertia;
    inertia << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(inertia);
    const Eigen::Vector3d ev = es.eigenvalues();
    // A rigid body's principal moments are positive and obey the triangle inequality (I1 + I2 >= I3).
    if (!ev.allFinite() || ev.minCoeff() <= 0 || ev(0) + ev(1) < ev(2) * (1 - kInertiaTriangleTolerance)) {
      throw InputError(LocateElement(path_, text_, "link", link.name),
                       "link '" + link.name + "' has an inertia tensor that no rigid body can have (principal moments " +
                           Fmt(ev(0)) + ", " + Fmt(ev(1)) + ", " + Fmt(ev(2)) + " kg*m^2: " +
                           (ev.minCoeff() <= 0 ? "not positive definite" : "the two smaller do not add up to the largest") + ")");
    }
    Body& b = model_.bodies[body];
    b.mass += in.mass;
    mass_moments_[body] += in.mass * frame.translation();
    inertia_parts_[body].push_back({in.mass, frame.translation(), frame.linear() * inertia * frame.linear().transpose()});
    model_.total_mass += in.mass;
  }

  void FinishInertia() {
    for (std::size_t i = 0; i < model_.bodies.size(); ++i) {
      Body& b = model_.bodies[i];
      if (b.mass <= 0) {
        if (i == 0 && model_.bodies.size() == 1) throw InputError(SourceLocation{path_}, "the robot has no mass");
        if (b.parent_joint >= 0) {
          warnings_.Warning(LocateElement(path_, text_, "link", b.name),
                            "link '" + b.name + "' moves on joint '" + model_.joints[b.parent_joint].name +
                                "' but has no mass; given " + Fmt(kMinBodyMassKg) + " kg");
        }
        b.mass = kMinBodyMassKg;
        b.com = Eigen::Vector3d::Zero();
        b.inertia = Eigen::Matrix3d::Identity() * (0.4 * kMinBodyMassKg * kMinBodyRadiusM * kMinBodyRadiusM);
        continue;
      }
      b.com = mass_moments_[i] / b.mass;
      Eigen::Matrix3d total = Eigen::Matrix3d::Zero();
      for (const auto& part : inertia_parts_[i]) {
        const Eigen::Vector3d d = part.com - b.com;
        total += part.inertia + part.mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
      }
      b.inertia = total;
    }
  }

  SourceLocation WheelsLocation() const {
    return opt_.wheels_location.file.empty() ? SourceLocation{path_} : opt_.wheels_location;
  }

  void ClassifyDrive() {
    DriveModel& d = model_.drive;
    auto make_wheel = [&](int j, WheelSide side) {
      const Joint& joint = model_.joints[j];
      const Body& body = model_.bodies[joint.child_body];
      Wheel w;
      w.joint = j;
      w.joint_name = joint.name;
      w.side = side;
      const Eigen::Isometry3d& in_root = model_.body_in_root[joint.child_body];
      w.center_in_root = in_root.translation();
      const Eigen::Vector3d axis_root = in_root.linear() * joint.axis;
      w.axis_sign = axis_root.y() >= 0 ? 1.0 : -1.0;
      w.radius = WheelRadius(body.collisions, joint.axis);
      return w;
    };
    const bool named = !opt_.left_wheels.empty() || !opt_.right_wheels.empty();
    if (named) {
      Diagnostics errors;
      if (opt_.left_wheels.empty() || opt_.right_wheels.empty())
        errors.Error(WheelsLocation(), "name at least one left and one right wheel joint");
      for (int s = 0; s < 2; ++s) {
        for (const auto& name : s == 0 ? opt_.left_wheels : opt_.right_wheels) {
          int found = -1;
          for (std::size_t j = 0; j < model_.joints.size(); ++j)
            if (model_.joints[j].name == name) found = static_cast<int>(j);
          if (found < 0) {
            const bool fixed = text_.find("name=\"" + name + "\"") != std::string::npos;
            errors.Error(WheelsLocation(), "wheel joint '" + name + "' " +
                                               (fixed ? "is not a movable joint in " : "does not exist in ") + path_ +
                                               (fixed ? " (a drive wheel must be continuous or revolute)" : ""));
            continue;
          }
          if (model_.joints[found].type == JointType::kPrismatic) {
            errors.Error(WheelsLocation(), "wheel joint '" + name + "' is prismatic");
            continue;
          }
          const Joint& jt = model_.joints[found];
          const Eigen::Vector3d axis_root = model_.body_in_root[jt.child_body].linear() * jt.axis;
          if (std::abs(axis_root.y()) < kLateralAxisCos) {
            errors.Error(WheelsLocation(), "wheel joint '" + name + "' turns about (" + Fmt(axis_root.x()) + ", " +
                                               Fmt(axis_root.y()) + ", " + Fmt(axis_root.z()) +
                                               ") in the root frame: a drive wheel's axis must be lateral (within 15 deg of y)");
            continue;
          }
          d.wheels.push_back(make_wheel(found, s == 0 ? WheelSide::kLeft : WheelSide::kRight));
        }
      }
      errors.ThrowIfErrors();
    } else {
      std::vector<int> left, right, lateral;
      for (std::size_t j = 0; j < model_.joints.size(); ++j) {
        const Joint& joint = model_.joints[j];
        if (joint.type != JointType::kContinuous) continue;
        const Eigen::Isometry3d& in_root = model_.body_in_root[joint.child_body];
        const Eigen::Vector3d axis_root = in_root.linear() * joint.axis;
        if (std::abs(axis_root.y()) < kLateralAxisCos) continue;
        const double y = in_root.translation().y();
        if (std::abs(y) < kMinWheelLateralOffsetM) continue;
        (y > 0 ? left : right).push_back(static_cast<int>(j));
      }
      if (left.empty() || right.empty()) {
        std::string fixed_wheels;
        for (const std::string& name : FixedJointsNamedLikeWheels())
          fixed_wheels += (fixed_wheels.empty() ? "" : ", ") + name;
        SourceLocation where{path_};
        std::string msg = "cannot be driven: no continuous joint with a lateral axis on " +
                          std::string(left.empty() && right.empty() ? "either side" : left.empty() ? "the left" : "the right");
        if (!fixed_wheels.empty()) {
          const std::string first = fixed_wheels.substr(0, fixed_wheels.find(','));
          where = LocateElement(path_, text_, "joint", first);
          msg += "; the joints named like wheels are fixed (" + fixed_wheels +
                 "), so nothing can turn them: make the drive wheel joints continuous";
        } else {
          msg += "; name the drive wheel joints in the world file (robots[].wheels.left / .right)";
        }
        throw InputError(where, msg);
      }
      for (int j : left) d.wheels.push_back(make_wheel(j, WheelSide::kLeft));
      for (int j : right) d.wheels.push_back(make_wheel(j, WheelSide::kRight));
      // A consistent set per side: same radius and height (skid-steer), else ambiguous.
      for (WheelSide side : {WheelSide::kLeft, WheelSide::kRight}) {
        std::vector<const Wheel*> ws;
        for (const auto& w : d.wheels)
          if (w.side == side) ws.push_back(&w);
        for (const Wheel* w : ws) {
          if (std::abs(w->radius - ws[0]->radius) > kWheelRadiusAgreement * ws[0]->radius ||
              std::abs(w->center_in_root.z() - ws[0]->center_in_root.z()) > kWheelHeightAgreementM) {
            std::string names;
            for (const auto& x : d.wheels) names += (names.empty() ? "" : ", ") + x.joint_name;
            throw InputError(LocateElement(path_, text_, "joint", w->joint_name),
                             "ambiguous drive in " + path_ + ": the wheel candidates (" + names +
                                 ") differ in radius or height; name the drive joints in the world file "
                                 "(robots[].wheels.left / .right)");
          }
        }
      }
    }
    Diagnostics errors;
    for (const auto& w : d.wheels) {
      const Body& child = model_.bodies[model_.joints[w.joint].child_body];
      const SourceLocation where = LocateElement(path_, text_, "joint", w.joint_name);
      if (child.collisions.empty()) {
        errors.Error(where, "wheel joint '" + w.joint_name + "' has a child link without collision geometry: "
                            "a wheel needs a collision shape to push the ground");
      } else if (!(w.radius >= kMinWheelRadiusM && w.radius <= kMaxWheelRadiusM)) {
        errors.Error(where, "wheel joint '" + w.joint_name + "': the wheel's radius " + Fmt(w.radius) + " m (from link '" +
                                child.name + "') is outside [" + Fmt(kMinWheelRadiusM) + ", " + Fmt(kMaxWheelRadiusM) +
                                "] m, the wheel sizes single-precision Bullet simulates accurately" +
                                (w.radius <= 0 ? " (a wheel of zero radius cannot roll)" : ""));
      }
    }
    errors.ThrowIfErrors();

    double yl = 0, yr = 0, x = 0, z = 0, r = 0;
    int nl = 0, nr = 0;
    for (const auto& w : d.wheels) {
      (w.side == WheelSide::kLeft ? yl : yr) += w.center_in_root.y();
      (w.side == WheelSide::kLeft ? nl : nr) += 1;
      x += w.center_in_root.x();
      z += w.center_in_root.z();
      r += w.radius;
    }
    const double n = static_cast<double>(d.wheels.size());
    d.wheel_radius = r / n;
    d.track = yl / nl - yr / nr;
    if (opt_.wheel_radius) {
      d.wheel_radius = *opt_.wheel_radius;
      d.radius_overridden = true;
    }
    if (opt_.track) {
      d.track = *opt_.track;
      d.track_overridden = true;
    }
    if (d.track <= 0) {
      throw InputError(WheelsLocation(), "the left wheels are not to the left of the right wheels (track " +
                                             Fmt(d.track) + " m): check the wheel names or sides");
    }
    d.root_to_robot = Eigen::Isometry3d::Identity();
    d.root_to_robot.translation() = Eigen::Vector3d(x / n, 0.5 * (yl / nl + yr / nr), z / n - r / n);

    // Motor limits: the smallest URDF limit over the wheels, a world override, or a default.
    double effort = 0, velocity = 0;
    for (const auto& w : d.wheels) {
      const Joint& j = model_.joints[w.joint];
      if (j.effort > 0) effort = effort > 0 ? std::min(effort, j.effort) : j.effort;
      if (j.velocity > 0) velocity = velocity > 0 ? std::min(velocity, j.velocity) : j.velocity;
    }
    if (opt_.max_torque) {
      d.max_torque = *opt_.max_torque;
      d.torque_source = LimitSource::kWorld;
    } else if (effort > 0) {
      d.max_torque = effort;
      d.torque_source = LimitSource::kUrdf;
    } else {
      d.max_torque = model_.total_mass * kGravityMps2 * d.wheel_radius / n;
      d.torque_source = LimitSource::kDefault;
      warnings_.Warning(SourceLocation{path_}, "no wheel torque limit in the URDF or the world: using m*g*r/n = " +
                                                   Fmt(d.max_torque) + " N*m per wheel");
    }
    if (opt_.max_speed) {
      d.max_speed = *opt_.max_speed;
      d.speed_source = LimitSource::kWorld;
    } else if (velocity > 0) {
      d.max_speed = velocity;
      d.speed_source = LimitSource::kUrdf;
    } else {
      d.max_speed = kDefaultRimSpeedMps / d.wheel_radius;
      d.speed_source = LimitSource::kDefault;
      warnings_.Warning(SourceLocation{path_}, "no wheel speed limit in the URDF or the world: using " +
                                                   Fmt(kDefaultRimSpeedMps) + " m/s at the rim = " +
                                                   Fmt(d.max_speed) + " rad/s");
    }
    d.motor_lag = opt_.motor_lag;
    d.max_acceleration = opt_.max_acceleration;
    for (const auto& w : d.wheels) model_.bodies[model_.joints[w.joint].child_body].role = BodyRole::kWheel;
    model_.bodies[0].role = BodyRole::kChassis;
    formsim::Logger()->info("{}: {} drive wheels, radius {:.4f} m{}, track {:.4f} m{}, motor {:.3g} N*m ({}), {:.4g} rad/s ({})",
                 path_, d.wheels.size(), d.wheel_radius, d.radius_overridden ? " (override)" : "", d.track,
                 d.track_overridden ? " (override)" : "", d.max_torque, SourceName(d.torque_source), d.max_speed,
                 SourceName(d.speed_source));
  }

  // Fixed joints whose name or child link name says "wheel" (for the "cannot be driven" message).
  std::vector<std::string> FixedJointsNamedLikeWheels() const {
    std::vector<std::string> out;
    const std::string needle = "type=\"fixed\"";
    for (std::size_t pos = text_.find("<joint"); pos != std::string::npos; pos = text_.find("<joint", pos + 1)) {
      const std::size_t end = text_.find('>', pos);
      const std::string tag = text_.substr(pos, end - pos);
      const auto n0 = tag.find("name=\"");
      if (n0 == std::string::npos || tag.find(needle) == std::string::npos) continue;
      const std::string name = tag.substr(n0 + 6, tag.find('"', n0 + 6) - n0 - 6);
      std::string lower = name;
      std::transform(lower.begin(), lower.end(), lower.begin(), ::tolower);
      if (lower.find("wheel") != std::string::npos || lower.find("hub") != std::string::npos) out.push_back(name);
    }
    // Drive-wheel names first (a caster's wheel is not what the user meant to drive).
    std::stable_partition(out.begin(), out.end(), [](const std::string& n) { return n.find("caster") == std::string::npos; });
    return out;
  }

  // Links (not drive wheels) with collision geometry within kCasterClearanceM of the ground at rest.
  void ClassifyCasters() {
    const Eigen::Isometry3d robot_from_root = model_.drive.root_to_robot.inverse();
    for (std::size_t b = 0; b < model_.bodies.size(); ++b) {
      Body& body = model_.bodies[b];
      if (body.role == BodyRole::kWheel) continue;
      const Eigen::Isometry3d to_robot = robot_from_root * model_.body_in_root[b];
      for (auto& ps : body.collisions) {
        ps.role = b == 0 ? BodyRole::kChassis : BodyRole::kOther;
        if (LowestPointZ(ps.shape, to_robot * ps.pose) < kCasterClearanceM) caster_links_.push_back(ps.link);
      }
    }
    for (auto& body : model_.bodies) {
      for (auto& ps : body.collisions) {
        if (body.role == BodyRole::kWheel) ps.role = BodyRole::kWheel;
        else if (std::find(caster_links_.begin(), caster_links_.end(), ps.link) != caster_links_.end())
          ps.role = BodyRole::kCaster;
      }
      if (&body != &model_.bodies[0] && body.role != BodyRole::kWheel) {
        bool caster = false;
        for (const auto& l : body.links)
          caster |= std::find(caster_links_.begin(), caster_links_.end(), l) != caster_links_.end();
        if (caster) body.role = BodyRole::kCaster;
      }
    }
  }

  BodyRole LinkRole(const std::string& link) const {
    const int b = link_body_.at(link);
    if (model_.bodies[b].role == BodyRole::kWheel) return BodyRole::kWheel;
    if (std::find(caster_links_.begin(), caster_links_.end(), link) != caster_links_.end()) return BodyRole::kCaster;
    return b == 0 ? BodyRole::kChassis : BodyRole::kOther;
  }

  void CollectVisuals(const urdf::ModelInterface& urdf) {
    for (const auto& link_name : model_.links) {
      urdf::LinkSharedPtr link;
      urdf.getLink(link_name, link);
      if (!link || !link_body_.count(link_name)) continue;
      const int b = link_body_.at(link_name);
      const Eigen::Isometry3d link_in_root = model_.body_in_root[b] * link_in_body_.at(link_name);
      const BodyRole role = LinkRole(link_name);
      bool drawn = false;
      for (const auto& v : link->visual_array) {
        if (!v || !v->geometry) continue;
        std::vector<PlacedShape> shapes;
        AddShape(*v->geometry, link_in_root * ToIsometry(v->origin), link_name, shapes, false);
        for (auto& ps : shapes) {
          ps.role = role;
          VisualShape vs{ps, role};
          urdf::MaterialSharedPtr mat = v->material;
          if (!mat && !v->material_name.empty()) mat = urdf.getMaterial(v->material_name);
          if (mat && (mat->color.r + mat->color.g + mat->color.b + mat->color.a) > 0)
            vs.rgba = Eigen::Vector4d(mat->color.r, mat->color.g, mat->color.b, mat->color.a);
          model_.visuals.push_back(vs);
          drawn = true;
        }
      }
      if (!drawn) {  // no usable visual: draw the collision geometry
        for (const auto& ps : model_.bodies[b].collisions) {
          if (ps.link != link_name) continue;
          PlacedShape placed = ps;
          placed.pose = model_.body_in_root[b] * ps.pose;
          model_.visuals.push_back({placed, ps.role});
        }
      }
    }
  }

  static const char* SourceName(LimitSource s) {
    return s == LimitSource::kUrdf ? "urdf" : s == LimitSource::kWorld ? "world" : "default";
  }
  static std::string Fmt(double v) {
    std::ostringstream ss;
    ss.precision(6);
    ss << v;
    return ss.str();
  }

  struct InertiaPart { double mass; Eigen::Vector3d com; Eigen::Matrix3d inertia; };

  std::string path_;
  const ModelOptions& opt_;
  std::string text_;
  RobotModel model_;
  Diagnostics warnings_;
  std::map<std::string, int> link_body_;
  std::map<std::string, Eigen::Isometry3d> link_in_body_;
  std::vector<Eigen::Vector3d> mass_moments_;
  std::vector<std::vector<InertiaPart>> inertia_parts_;
  std::vector<std::string> caster_links_;
};

}  // namespace

// Lowest z of a placed shape after transform `t` (shape frame -> target frame).
double LowestPointZ(const Shape& s, const Eigen::Isometry3d& t) {
  double zmin = 1e300;
  auto take = [&](const Eigen::Vector3d& p) { zmin = std::min(zmin, (t * p).z()); };
  switch (s.type) {
    case ShapeType::kSphere: return t.translation().z() - s.radius;
    case ShapeType::kBox:
      for (int i = 0; i < 8; ++i)
        take(Eigen::Vector3d((i & 1 ? 0.5 : -0.5) * s.box_size.x(), (i & 2 ? 0.5 : -0.5) * s.box_size.y(),
                             (i & 4 ? 0.5 : -0.5) * s.box_size.z()));
      return zmin;
    case ShapeType::kCylinder: {
      // The lowest point of a circle of radius r in a plane with normal n: centre - r * |n x z| ...
      const Eigen::Vector3d n = t.linear() * Eigen::Vector3d::UnitZ();
      const double horiz = std::sqrt(std::max(0.0, 1.0 - n.z() * n.z()));
      for (double h : {-0.5 * s.length, 0.5 * s.length}) zmin = std::min(zmin, (t * Eigen::Vector3d(0, 0, h)).z() - s.radius * horiz);
      return zmin;
    }
    case ShapeType::kConvexHull:
      for (const auto& p : s.points) take(p);
      return zmin;
  }
  return zmin;
}

std::vector<std::string> ModelPathFromEnvironment() {
  std::vector<std::string> out;
  const char* env = std::getenv("FORMSIM_MODEL_PATH");
  if (!env) return out;
  std::stringstream ss(env);
  std::string item;
  while (std::getline(ss, item, ':'))
    if (!item.empty()) out.push_back(item);
  return out;
}

RobotModel LoadRobotModel(const std::string& urdf_path, const ModelOptions& options) {
  return Loader(urdf_path, options).Load();
}

}  // namespace formsim::sim
