// The `formsim view` page (view_page.hpp): the run's frames as typed arrays in one base64 block, a JSON
// header, and the viewer's assets pasted into the HTML template.
#include "formsim/render/view_page.hpp"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string_view>
#include <utility>
#include <vector>

#include "formsim/core/diagnostics.hpp"
#include "formsim/render/frame_builder.hpp"

namespace formsim::render {
namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

// The frame arrays, each at an offset that is a multiple of 8 (so that the page can view them in place
// as Float64Array / Float32Array), with the header entry naming its type, offset and length.
class Blob {
 public:
  void AddF32(const std::string& name, const std::vector<float>& v) {
    Begin(name, "f32", v.size());
    for (float x : v) Put(std::bit_cast<std::uint32_t>(x));
  }
  void AddF64(const std::string& name, const std::vector<double>& v) {
    Begin(name, "f64", v.size());
    for (double x : v) Put(std::bit_cast<std::uint64_t>(x));
  }
  const std::string& bytes() const { return bytes_; }
  const json& index() const { return index_; }

 private:
  void Begin(const std::string& name, const char* type, std::size_t length) {
    while (bytes_.size() % 8 != 0) bytes_.push_back('\0');
    index_[name] = {{"type", type}, {"offset", bytes_.size()}, {"length", length}};
  }
  template <typename U>
  void Put(U bits) {  // little-endian, whatever the host
    for (std::size_t b = 0; b < sizeof(U); ++b) bytes_.push_back(static_cast<char>((bits >> (8 * b)) & 0xFFU));
  }
  std::string bytes_;
  json index_ = json::object();
};

// Base64 characters per data script: a multiple of 4, so that each piece decodes on its own.
constexpr std::size_t kDataChunkChars = std::size_t{1} << 20;
static_assert(kDataChunkChars % 4 == 0);

float F32(double v) { return static_cast<float>(v); }  // NaN stays NaN
double WrapAngle(double a) { return std::isfinite(a) ? std::remainder(a, 2.0 * std::numbers::pi) : a; }
double MaxIgnoringNan(double a, double b) { return std::isnan(a) ? b : std::isnan(b) ? a : std::max(a, b); }

const char* RoleName(ShapeRole r) {
  switch (r) {
    case ShapeRole::kChassis: return "chassis";
    case ShapeRole::kWheel: return "wheel";
    case ShapeRole::kCaster: return "caster";
    case ShapeRole::kOther: return "other";
  }
  return "other";
}

json ShapesJson(const std::vector<Footprint>& shapes) {
  json out = json::array();
  for (const Footprint& f : shapes) {
    json s = {{"role", RoleName(f.role)}};
    if (f.is_circle) {
      s["circle"] = {f.center.x, f.center.y, f.radius};
    } else {
      json pts = json::array();
      for (const Vec2& p : f.polygon) pts.push_back({p.x, p.y});
      s["polygon"] = pts;
    }
    out.push_back(s);
  }
  return out;
}

// The scene as the page draws it: robots (footprints shared between robots of one model), paths,
// edges and bounds.
json SceneJson(const Scene& scene) {
  json robots = json::array(), shapes = json::array();
  std::map<std::string, std::size_t> shape_index;  // a footprint list's JSON text -> its index in `shapes`
  for (const SceneRobot& r : scene.robots) {
    const json s = ShapesJson(FootprintsOf(r));
    const auto [it, added] = shape_index.emplace(s.dump(), shapes.size());
    if (added) shapes.push_back(s);
    robots.push_back({{"id", r.id}, {"name", r.name}, {"color", r.color}, {"shapes", it->second}});
  }
  json paths = json::array();
  for (const ScenePath& p : scene.paths) {
    if (p.kind == ScenePath::Kind::kCircle)
      paths.push_back({{"robot", p.robot}, {"type", "circle"}, {"center", p.center}, {"radius", p.radius}});
    else
      paths.push_back({{"robot", p.robot}, {"type", "polyline"}, {"points", p.points}, {"closed", p.closed}});
  }
  json edges = json::array();
  for (const SceneEdge& e : scene.edges) edges.push_back({{"i", e.i}, {"j", e.j}, {"desired_m", e.desired_m}});
  json events = json::array();  // the world's events: lines on the plots
  for (const SceneEvent& e : scene.events)
    events.push_back({{"t", e.t}, {"label", e.label}, {"action", e.action}, {"robot", e.robot}, {"fault", e.fault}});
  return {{"robots", robots},
          {"shapes", shapes},
          {"paths", paths},
          {"edges", edges},
          {"events", events},
          {"bounds", {{"min", scene.bounds_min}, {"max", scene.bounds_max}}}};
}

json ParseOrNull(const std::string& text, const std::string& file) {
  if (text.empty()) return nullptr;
  try {
    return json::parse(text);
  } catch (const json::exception& e) {
    throw InputError(SourceLocation{file, 0, 0, {}}, std::string("invalid JSON: ") + e.what());
  }
}

// Which recorded samples become frames: every stride-th, and the last.
std::vector<std::size_t> FrameIndices(std::size_t samples, std::size_t stride) {
  std::vector<std::size_t> idx;
  for (std::size_t k = 0; k < samples; k += stride) idx.push_back(k);
  if (idx.back() != samples - 1) idx.push_back(samples - 1);
  return idx;
}

// The template with each of its markers ("<!--formsim:NAME-->", each exactly once) replaced by its text.
std::string FillTemplate(const std::string& page, const std::vector<std::pair<std::string, const std::string*>>& parts) {
  std::vector<std::pair<std::size_t, std::size_t>> at;  // (position in `page`, index in `parts`)
  std::size_t size = page.size();
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const std::string marker = "<!--formsim:" + parts[k].first + "-->";
    const std::size_t p = page.find(marker);
    if (p == std::string::npos || page.find(marker, p + 1) != std::string::npos)
      throw InputError(SourceLocation{"viewer/src/page.html", 0, 0, {}}, "the page template must hold '" + marker + "' exactly once");
    at.emplace_back(p, k);
    size += parts[k].second->size();
  }
  std::sort(at.begin(), at.end());
  std::string out;
  out.reserve(size);
  std::size_t from = 0;
  for (const auto& [p, k] : at) {
    out.append(page, from, p - from);
    out += *parts[k].second;
    from = p + parts[k].first.size() + std::string_view("<!--formsim:-->").size();
  }
  out.append(page, from, std::string::npos);
  return out;
}

// A script or style pasted into the page must not end its own element early.
std::string Inline(const std::string& text, const char* element, const char* what) {
  std::string lower(text);
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (lower.find(std::string("</") + element) != std::string::npos)
    throw InputError(SourceLocation{what, 0, 0, {}}, std::string("cannot be inlined: it contains '</") + element + "'");
  return text;
}

std::string EscapeHtml(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

// JSON text that is also a JavaScript expression safe inside a <script> element: ASCII only (so no line
// separators U+2028/9 either), and '<' only inside strings, where \u003c means the same.
std::string ScriptSafeJson(const json& j) {
  const std::string text = j.dump(-1, ' ', true, json::error_handler_t::replace);
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    if (c == '<') out += "\\u003c";
    else out += c;
  }
  return out;
}

}  // namespace

std::string Base64(const void* data, std::size_t size) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* p = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 3 <= size; i += 3) {
    const std::uint32_t v = (std::uint32_t{p[i]} << 16) | (std::uint32_t{p[i + 1]} << 8) | p[i + 2];
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i < size) {
    std::uint32_t v = std::uint32_t{p[i]} << 16;
    if (i + 1 < size) v |= std::uint32_t{p[i + 1]} << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < size ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

ViewPage BuildViewPage(const RunData& run, const std::string& run_json, const std::string& summary_json,
                       const std::string& name, const ViewAssets& assets, const ViewOptions& options) {
  const std::size_t n = run.scene.robots.size(), e = run.scene.edges.size(), total = run.samples.size();
  if (total == 0) throw InputError(SourceLocation{run.dir, 0, 0, {}}, "the run has no recorded ticks");
  for (const TickSample& s : run.samples)
    if (s.robots.size() != n || s.edges.size() != e)
      throw InputError(SourceLocation{run.dir, 0, 0, {}}, "tick " + std::to_string(s.tick) + " does not match the scene");

  // What the run recorded (an array only when some sample has it).
  bool has_est = false, has_cov = false, has_path = false, has_iter = false, has_msgs = false, has_edges = false;
  for (const TickSample& s : run.samples) {
    for (const RobotSample& r : s.robots) {
      has_est |= !std::isnan(r.est_x) && !std::isnan(r.est_y);
      has_cov |= !std::isnan(r.est_cov_xx);
      has_path |= !std::isnan(r.y_e);
      has_iter |= r.ctrl_iter >= 0;
      has_msgs |= !std::isnan(r.msgs_sent);
    }
    for (const EdgeSample& x : s.edges) has_edges |= !std::isnan(x.error);
  }
  has_cov &= has_est;

  // The stride: the smallest that fits the budget and the frame limit.
  const std::size_t per_robot = 3 + (has_est ? 3 : 0) + (has_cov ? 3 : 0) + (has_path ? 3 : 0) + (has_msgs ? 1 : 0);
  const std::size_t per_frame = 16 + 4 * (1 + (has_edges ? 1 : 0) + (has_path ? 3 : 0) + (has_est ? 1 : 0) + (has_iter ? 2 : 0)) +
                                4 * (n * per_robot + (has_edges ? e : 0));
  const std::size_t budget = std::max<std::size_t>(options.max_data_bytes, per_frame);
  std::size_t stride = std::max<std::size_t>(1, (total * per_frame + budget - 1) / budget);
  if (options.max_frames > 0) stride = std::max(stride, (total + options.max_frames - 1) / options.max_frames);
  const std::vector<std::size_t> idx = FrameIndices(total, stride);
  const std::size_t f = idx.size();

  std::vector<double> t(f), tick(f);
  std::vector<float> x(f * n), y(f * n), yaw(f * n);
  std::vector<float> ex, ey, eyaw, cxx, cxy, cyy, xe, ye, ae, msgs, err, iter;
  if (has_est) ex.resize(f * n), ey.resize(f * n), eyaw.resize(f * n);
  if (has_cov) cxx.resize(f * n), cxy.resize(f * n), cyy.resize(f * n);
  if (has_path) xe.resize(f * n), ye.resize(f * n), ae.resize(f * n);
  if (has_msgs) msgs.resize(f * n);
  if (has_edges) err.resize(f * e);
  if (has_iter) iter.resize(f);
  // Per frame, over every recorded tick since the previous frame (so that a peak between two frames of a
  // decimated page still shows in the plots): the largest |error| of any edge, |x_e|, |y_e|, |alpha_e| of
  // any robot, estimation error of any robot, controller iterations.
  std::vector<float> env_err, env_xe, env_ye, env_ae, env_est, env_iter;
  if (has_edges) env_err.resize(f);
  if (has_path) env_xe.resize(f), env_ye.resize(f), env_ae.resize(f);
  if (has_est) env_est.resize(f);
  if (has_iter) env_iter.resize(f);

  std::vector<double> msgs_before(n, 0.0);  // msgs_sent at the previous frame
  for (std::size_t k = 0; k < f; ++k) {
    const TickSample& s = run.samples[idx[k]];
    t[k] = s.t;
    tick[k] = static_cast<double>(s.tick);
    int it = -1;
    for (std::size_t i = 0; i < n; ++i) {
      const RobotSample& r = s.robots[i];
      const std::size_t a = k * n + i;
      x[a] = F32(r.x), y[a] = F32(r.y), yaw[a] = F32(WrapAngle(r.yaw));
      if (has_est) ex[a] = F32(r.est_x), ey[a] = F32(r.est_y), eyaw[a] = F32(WrapAngle(r.est_yaw));
      if (has_cov) cxx[a] = F32(r.est_cov_xx), cxy[a] = F32(r.est_cov_xy), cyy[a] = F32(r.est_cov_yy);
      if (has_path) xe[a] = F32(r.x_e), ye[a] = F32(r.y_e), ae[a] = F32(r.alpha_e);
      if (has_msgs) {
        msgs[a] = F32(r.msgs_sent - msgs_before[i]);
        if (!std::isnan(r.msgs_sent)) msgs_before[i] = r.msgs_sent;
      }
      it = std::max(it, r.ctrl_iter);
    }
    if (has_iter) iter[k] = it >= 0 ? static_cast<float>(it) : std::numeric_limits<float>::quiet_NaN();
    for (std::size_t j = 0; j < e && has_edges; ++j) err[k * e + j] = F32(s.edges[j].error);

    const std::size_t from = k == 0 ? 0 : idx[k - 1] + 1;
    double m_err = kNotAvailable, m_xe = kNotAvailable, m_ye = kNotAvailable, m_ae = kNotAvailable, m_est = kNotAvailable,
           m_iter = kNotAvailable;
    for (std::size_t q = from; q <= idx[k]; ++q) {
      const TickSample& b = run.samples[q];
      for (const EdgeSample& es : b.edges) m_err = MaxIgnoringNan(m_err, std::abs(es.error));
      for (const RobotSample& r : b.robots) {
        m_xe = MaxIgnoringNan(m_xe, std::abs(r.x_e));
        m_ye = MaxIgnoringNan(m_ye, std::abs(r.y_e));
        m_ae = MaxIgnoringNan(m_ae, std::abs(WrapAngle(r.alpha_e)));
        m_est = MaxIgnoringNan(m_est, std::hypot(r.est_x - r.x, r.est_y - r.y));
        if (r.ctrl_iter >= 0) m_iter = MaxIgnoringNan(m_iter, r.ctrl_iter);
      }
    }
    if (has_edges) env_err[k] = F32(m_err);
    if (has_path) env_xe[k] = F32(m_xe), env_ye[k] = F32(m_ye), env_ae[k] = F32(m_ae);
    if (has_est) env_est[k] = F32(m_est);
    if (has_iter) env_iter[k] = F32(m_iter);
  }

  Blob blob;
  blob.AddF64("t", t);
  blob.AddF64("tick", tick);
  blob.AddF32("x", x);
  blob.AddF32("y", y);
  blob.AddF32("yaw", yaw);
  if (has_est) blob.AddF32("est_x", ex), blob.AddF32("est_y", ey), blob.AddF32("est_yaw", eyaw), blob.AddF32("max_est_err", env_est);
  if (has_cov) blob.AddF32("est_cov_xx", cxx), blob.AddF32("est_cov_xy", cxy), blob.AddF32("est_cov_yy", cyy);
  if (has_path) {
    blob.AddF32("x_e", xe), blob.AddF32("y_e", ye), blob.AddF32("alpha_e", ae);
    blob.AddF32("max_abs_x_e", env_xe), blob.AddF32("max_abs_y_e", env_ye), blob.AddF32("max_abs_alpha_e", env_ae);
  }
  if (has_msgs) blob.AddF32("msgs", msgs);
  if (has_edges) blob.AddF32("error", err), blob.AddF32("max_abs_error", env_err);
  if (has_iter) blob.AddF32("ctrl_iter", iter), blob.AddF32("max_ctrl_iter", env_iter);

  const fs::path dir(run.dir);
  json header = {{"format", "formsim-view"},
                 {"version", kViewDataVersion},
                 {"name", name},
                 {"status", run.info.status},
                 {"dt_s", run.info.dt_s},
                 {"run", ParseOrNull(run_json, (dir / "run.json").string())},
                 {"summary", ParseOrNull(summary_json, (dir / "summary.json").string())},
                 {"scene", SceneJson(run.scene)},
                 {"frames",
                  {{"count", f},
                   {"stride", stride},
                   {"recorded", total},
                   {"t_first", run.samples.front().t},
                   {"t_last", run.samples.back().t}}},
                 {"has",
                  {{"estimate", has_est},
                   {"covariance", has_cov},
                   {"path_errors", has_path},
                   {"ctrl_iter", has_iter},
                   {"msgs", has_msgs},
                   {"formation", has_edges}}},
                 {"arrays", blob.index()}};

  ViewPage page;
  page.frames = f;
  page.stride = stride;
  page.data_bytes = blob.bytes().size();
  // The header in one classic script, then the arrays' base64 in scripts of kDataChunkChars each: Chromium
  // parses a JavaScript string literal several times faster than the same text in a data element, and a
  // 40 MB page in 1 MB pieces about twice as fast as in one (docs/viewer.md, "Page format").
  const std::string b64 = Base64(blob.bytes().data(), blob.bytes().size());
  std::string data = "<script>\nwindow.formsimViewData = {\"header\": " + ScriptSafeJson(header) + ",\n\"bytes\": " +
                     std::to_string(blob.bytes().size()) + ", \"data\": []};\n</script>\n";
  data.reserve(data.size() + b64.size() + (b64.size() / kDataChunkChars + 1) * 64);
  for (std::size_t at = 0; at < b64.size(); at += kDataChunkChars) {
    data += "<script>formsimViewData.data.push(\"";
    data.append(b64, at, kDataChunkChars);
    data += "\")</script>\n";
  }
  std::string style = "<style>\n" + Inline(assets.uplot_css, "style", "uPlot.min.css") + "\n</style>\n<style>\n" +
                      Inline(assets.viewer_css, "style", "viewer.css") + "\n</style>";
  if (assets.uplot_license.find("*/") != std::string::npos)
    throw InputError(SourceLocation{"uPlot LICENSE", 0, 0, {}}, "cannot be inlined in a comment: it contains '*/'");
  std::string script = "<script>\n/* uPlot (MIT License), https://github.com/leeoniya/uPlot\n" +
                       Inline(assets.uplot_license, "script", "uPlot LICENSE") + "*/\n" +
                       Inline(assets.uplot_js, "script", "uPlot.iife.min.js") + "\n</script>\n<script>\n" +
                       Inline(assets.viewer_js, "script", "viewer.js") + "\n</script>";
  const std::string title = EscapeHtml(name);
  std::string html = FillTemplate(assets.page_html, {{"title", &title}, {"style", &style}, {"script", &script}, {"data", &data}});
  page.html = std::move(html);
  return page;
}

}  // namespace formsim::render
