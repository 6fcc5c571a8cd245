// formsim view's page (view_page.hpp): the frames in the page are the recorded values (as float32, NaN for
// unavailable), the stride keeps the budget, a peak between two frames stays in the envelopes, nothing a
// run holds can end a script element early, and a run still being written is read up to what is whole.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numbers>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "formsim/core/diagnostics.hpp"
#include "formsim/render/run_data.hpp"
#include "formsim/render/view_page.hpp"
#include "synthetic_run.hpp"

namespace formsim::render {
namespace {

using json = nlohmann::json;

// A template with every marker, and stand-ins for the scripts (the real ones are tested in the browser).
ViewAssets Assets() {
  ViewAssets a;
  a.page_html =
      "<html><head><title><!--formsim:title--></title><!--formsim:style--></head><body><!--formsim:data-->"
      "<!--formsim:script--></body></html>";
  a.viewer_js = "/* viewer */";
  a.viewer_css = "body {}";
  a.uplot_js = "var uPlot = 1;";
  a.uplot_css = ".u {}";
  a.uplot_license = "MIT";
  return a;
}

std::vector<unsigned char> FromBase64(const std::string& s) {
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    return c == '+' ? 62 : c == '/' ? 63 : -1;
  };
  std::vector<unsigned char> out;
  std::uint32_t acc = 0;
  int bits = 0;
  for (char c : s) {
    const int v = value(c);
    if (v < 0) continue;  // '=' padding
    acc = (acc << 6) | static_cast<std::uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<unsigned char>((acc >> bits) & 0xFFU));
    }
  }
  return out;
}

// The page's header and its arrays, read back the way the viewer reads them.
struct Decoded {
  json header;
  std::vector<unsigned char> bytes;
  std::vector<double> Array(const std::string& name) const {
    const json& e = header.at("arrays").at(name);
    const std::size_t off = e.at("offset"), n = e.at("length");
    std::vector<double> v(n);
    for (std::size_t k = 0; k < n; ++k) {
      if (e.at("type") == "f64") {
        std::uint64_t b = 0;
        for (int i = 0; i < 8; ++i) b |= std::uint64_t{bytes[off + 8 * k + i]} << (8 * i);  // little-endian
        v[k] = std::bit_cast<double>(b);
      } else {
        std::uint32_t b = 0;
        for (int i = 0; i < 4; ++i) b |= std::uint32_t{bytes[off + 4 * k + i]} << (8 * i);
        v[k] = std::bit_cast<float>(b);
      }
    }
    return v;
  }
};

Decoded Decode(const std::string& html) {
  const std::string head = "window.formsimViewData = {\"header\": ", mid = ",\n\"bytes\": ", push = "formsimViewData.data.push(\"";
  const std::size_t a = html.find(head), b = html.find(mid);
  EXPECT_NE(a, std::string::npos);
  EXPECT_NE(b, std::string::npos);
  Decoded d;
  d.header = json::parse(html.substr(a + head.size(), b - a - head.size()));
  std::string b64;
  for (std::size_t p = html.find(push); p != std::string::npos; p = html.find(push, p + 1)) {
    const std::size_t from = p + push.size();
    b64 += html.substr(from, html.find('"', from) - from);
  }
  d.bytes = FromBase64(b64);
  EXPECT_EQ(d.bytes.size(), std::stoul(html.substr(b + mid.size())));
  return d;
}

TEST(ViewPage, Base64IsRfc4648) {
  const auto b64 = [](const std::string& s) { return Base64(s.data(), s.size()); };
  EXPECT_EQ(b64(""), "");
  EXPECT_EQ(b64("f"), "Zg==");
  EXPECT_EQ(b64("fo"), "Zm8=");
  EXPECT_EQ(b64("foo"), "Zm9v");
  EXPECT_EQ(b64("foob"), "Zm9vYg==");
  EXPECT_EQ(b64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(b64("foobar"), "Zm9vYmFy");
}

TEST(ViewPage, FramesHoldTheRecordedValues) {
  const RunData run = testing::MakeSyntheticRun({.robots = 3, .duration_s = 2.0, .record_every = 4});
  const ViewPage page = BuildViewPage(run, R"({"status": "complete", "seed": 1})", R"({"verdict": {"status": "converged"}})", "demo", Assets());
  const Decoded d = Decode(page.html);
  const std::size_t n = 3, f = run.samples.size();
  ASSERT_EQ(page.stride, 1u);
  ASSERT_EQ(page.frames, f);
  EXPECT_EQ(d.header.at("format"), "formsim-view");
  EXPECT_EQ(d.header.at("version"), kViewDataVersion);
  EXPECT_EQ(d.header.at("run").at("seed"), 1);
  EXPECT_EQ(d.header.at("summary").at("verdict").at("status"), "converged");
  EXPECT_EQ(d.header.at("scene").at("robots").size(), n);
  EXPECT_TRUE(d.header.at("has").at("estimate"));
  EXPECT_FALSE(d.header.at("has").at("covariance"));  // the synthetic trace has no est_cov_* columns
  EXPECT_FALSE(d.header.at("arrays").contains("est_cov_xx"));
  const auto t = d.Array("t"), tick = d.Array("tick"), x = d.Array("x"), yaw = d.Array("yaw"), err = d.Array("error"),
             ex = d.Array("est_x"), iter = d.Array("ctrl_iter");
  ASSERT_EQ(x.size(), f * n);
  for (std::size_t k = 0; k < f; ++k) {
    const TickSample& s = run.samples[k];
    ASSERT_EQ(t[k], s.t);  // float64: exact
    ASSERT_EQ(tick[k], static_cast<double>(s.tick));
    for (std::size_t i = 0; i < n; ++i) {
      ASSERT_EQ(x[k * n + i], static_cast<double>(static_cast<float>(s.robots[i].x)));
      ASSERT_EQ(ex[k * n + i], static_cast<double>(static_cast<float>(s.robots[i].est_x)));
      // Headings are wrapped to [-pi, pi] (the trace's are unwrapped).
      ASSERT_NEAR(std::remainder(yaw[k * n + i] - s.robots[i].yaw, 2 * std::numbers::pi), 0.0, 1e-6);
      ASSERT_LE(std::abs(yaw[k * n + i]), std::numbers::pi + 1e-6);
    }
    for (std::size_t j = 0; j < s.edges.size(); ++j)
      ASSERT_EQ(err[k * s.edges.size() + j], static_cast<double>(static_cast<float>(s.edges[j].error)));
    int most = -1;  // the team's iterations: the largest of the robots' (in a real run they are all the same)
    for (const RobotSample& r : s.robots) most = std::max(most, r.ctrl_iter);
    ASSERT_EQ(iter[k], most);
  }
}

TEST(ViewPage, StrideKeepsTheBudgetAndPeaksStayInTheEnvelopes) {
  RunData run = testing::MakeSyntheticRun({.robots = 3, .duration_s = 10.0, .record_every = 1});
  const std::size_t total = run.samples.size();  // 2401
  run.samples[1001].edges[1].error = -0.75;       // a spike on a tick that is not a frame (the stride is 14)
  ViewOptions opt;
  opt.max_data_bytes = 30'000;
  const ViewPage page = BuildViewPage(run, "{}", "", "big", Assets(), opt);
  EXPECT_GT(page.stride, 1u);
  EXPECT_LE(page.data_bytes, opt.max_data_bytes + 64);  // + alignment
  const Decoded d = Decode(page.html);
  const auto t = d.Array("t"), err = d.Array("error"), env = d.Array("max_abs_error");
  ASSERT_EQ(page.frames, t.size());
  EXPECT_EQ(t.front(), run.samples.front().t);  // the first and the last recorded tick are frames
  EXPECT_EQ(t.back(), run.samples.back().t);
  EXPECT_EQ(page.frames, (total + page.stride - 1) / page.stride + ((total - 1) % page.stride != 0 ? 1 : 0));
  EXPECT_EQ(d.header.at("frames").at("stride"), page.stride);
  // The frame after the spike has it in its envelope, though neither frame's own errors show it.
  const std::size_t after = 1001 / page.stride + 1;
  EXPECT_FLOAT_EQ(static_cast<float>(env[after]), 0.75F);
  for (std::size_t k = 0; k < page.frames; ++k) EXPECT_NE(static_cast<float>(err[k * 2 + 1]), -0.75F);
  double max_next = 0.0;  // the next frame's envelope: the largest |error| of the ticks since frame `after`
  for (std::size_t q = after * page.stride + 1; q <= (after + 1) * page.stride && q < total; ++q)
    for (const EdgeSample& e : run.samples[q].edges) max_next = std::max(max_next, std::abs(e.error));
  EXPECT_FLOAT_EQ(static_cast<float>(env[after + 1]), static_cast<float>(max_next));
}

TEST(ViewPage, NothingFromTheRunEndsTheScriptEarly) {
  RunData run = testing::MakeSyntheticRun({.robots = 2, .duration_s = 0.5});
  run.scene.robots[0].name = "</script><b>x</b>";
  const ViewPage page = BuildViewPage(run, R"({"world_file": "</SCRIPT>.yaml"})", "", "<name> & \"more\"", Assets());
  EXPECT_EQ(page.html.find("</script><b>"), std::string::npos);
  EXPECT_EQ(page.html.find("</SCRIPT>"), std::string::npos);
  EXPECT_NE(page.html.find("<title>&lt;name&gt; &amp; &quot;more&quot;</title>"), std::string::npos);
  const Decoded d = Decode(page.html);
  EXPECT_EQ(d.header.at("scene").at("robots")[0].at("name"), "</script><b>x</b>");
}

TEST(ViewPage, BrokenAssetsAreRefused) {
  const RunData run = testing::MakeSyntheticRun({.robots = 1, .duration_s = 0.1});
  ViewAssets a = Assets();
  a.page_html = "<html><!--formsim:style--><!--formsim:data--><!--formsim:script--></html>";  // no title
  EXPECT_THROW(BuildViewPage(run, "{}", "", "x", a), InputError);
  a = Assets();
  a.viewer_js = "document.write('</script>')";
  EXPECT_THROW(BuildViewPage(run, "{}", "", "x", a), InputError);
  EXPECT_THROW(BuildViewPage(run, "{not json", "", "x", Assets()), InputError);
}

TEST(ViewPage, PolylinePathsAndRobotsWithoutEstimates) {
  RunData run = testing::MakeSyntheticRun({.robots = 2, .duration_s = 0.5, .estimates = false, .nash = false});
  ScenePath p;
  p.robot = -1;
  p.kind = ScenePath::Kind::kPolyline;
  p.points = {{0, 0}, {1, 0}, {1, 1}};
  p.closed = true;
  run.scene.paths.push_back(p);
  const Decoded d = Decode(BuildViewPage(run, "{}", "", "x", Assets()).html);
  const json& last = d.header.at("scene").at("paths").back();
  EXPECT_EQ(last.at("type"), "polyline");
  EXPECT_EQ(last.at("robot"), -1);
  EXPECT_TRUE(last.at("closed"));
  EXPECT_EQ(last.at("points").size(), 3u);
  EXPECT_FALSE(d.header.at("has").at("estimate"));
  EXPECT_FALSE(d.header.at("has").at("ctrl_iter"));
  EXPECT_FALSE(d.header.at("arrays").contains("est_x"));
  EXPECT_FALSE(d.header.at("arrays").contains("ctrl_iter"));
}

// scene.json's polylines, and a trace still being written (cut within a line and within a tick).
TEST(ViewPage, SceneReadsPolylinesAndAGrowingTraceIsReadUpToWhatIsWhole) {
  const Scene scene = ParseScene(
      R"({"format_version": 1, "robots": [{"id": 0}, {"id": 1}], "paths": [{"robot": 0, "type": "circle", "center": [0, 0], "radius": 2},
          {"robot": -1, "type": "polyline", "points": [[0, 0], [3, 1]], "closed": false}], "edges": [{"i": 0, "j": 1}]})",
      "scene.json");
  ASSERT_EQ(scene.paths.size(), 2u);
  EXPECT_EQ(scene.paths[1].kind, ScenePath::Kind::kPolyline);
  EXPECT_EQ(scene.paths[1].robot, -1);
  EXPECT_EQ(scene.paths[1].points[1][0], 3.0);
  EXPECT_THROW(ParseScene(R"({"format_version": 1, "paths": [{"type": "polyline", "points": [[0, 0]]}]})", "s.json"), InputError);

  const std::string text = "tick,t,robot,x,y,yaw,est_cov_xx,msgs_sent\n0,0,0,1,2,3,0.25,4\n0,0,1,1,2,3,,\n4,0.1,0,1,2,3,,\n4,0.1,1,1,";
  EXPECT_THROW(ParseTrace(text, "trace.csv", scene), InputError);  // a finished file cut like this is broken
  const std::vector<TickSample> s = ParseTrace(text, "trace.csv.partial", scene, /*growing=*/true);
  ASSERT_EQ(s.size(), 1u);  // tick 4 lacks robot 1's whole row
  EXPECT_EQ(s[0].robots[0].est_cov_xx, 0.25);
  EXPECT_EQ(s[0].robots[0].msgs_sent, 4.0);
  EXPECT_TRUE(std::isnan(s[0].robots[1].msgs_sent));
  std::vector<TickSample> copy = s;
  const std::string formation = "tick,edge,s_ij,error\n0,0,0.5,0.01\n4,0,0.5,0.02\n8,0";
  EXPECT_THROW(ParseFormation(formation, "formation.csv", copy), InputError);  // tick 4 is not in the trace
  ParseFormation(formation, "formation.csv.partial", copy, /*growing=*/true);
  EXPECT_EQ(copy[0].edges[0].error, 0.01);
}

}  // namespace
}  // namespace formsim::render
