// `formsim view`: a run directory as one self-contained HTML page (docs/viewer.md) — the replay with its
// plots, data and code inside, which opens from the file system with no server and no network.
//
// The page holds the run's recorded ticks as "frames" (every tick, or every k-th when the run is larger
// than the data budget), as little-endian Float32/Float64 arrays, base64 in 1 MB pieces, after a JSON header
// naming each array (window.formsimViewData = {header, bytes, data: [pieces]}; docs/viewer.md, "Page
// format"); the viewer's JavaScript (viewer/src/) and uPlot's are pasted in as given.
#pragma once
#include <cstddef>
#include <string>

#include "formsim/render/run_data.hpp"

namespace formsim::render {

// Format of the page's data header ("format": "formsim-view"); the viewer refuses other versions.
inline constexpr int kViewDataVersion = 1;

// The page's text parts: the HTML template (with the markers <!--formsim:title-->, <!--formsim:style-->,
// <!--formsim:data--> and <!--formsim:script-->), formsim's viewer code and style, and uPlot's.
struct ViewAssets {
  std::string page_html, viewer_js, viewer_css;
  std::string uplot_js, uplot_css, uplot_license;
};

struct ViewOptions {
  // Budget for the frame arrays before base64 [bytes]: above it every k-th recorded tick becomes a frame
  // (k the smallest that fits; the first and the last tick are always frames). 40 MB of arrays make a
  // page of about 54 MB (base64: 4/3).
  std::size_t max_data_bytes = 40'000'000;
  std::size_t max_frames = 100'000;  // at most this many frames, whatever the budget
};

struct ViewPage {
  std::string html;
  std::size_t frames = 0;       // ticks in the page
  std::size_t stride = 1;       // every stride-th recorded tick is a frame
  std::size_t data_bytes = 0;   // the arrays, before base64
};

// The page of `run` (as LoadRunDirectory reads it). `run_json` and `summary_json` are those files' text
// (the latter may be empty: an interrupted run has none); they go into the page as parsed JSON, so that
// the page shows the run's metadata, metrics and any events. `name` titles the page (the run folder's
// name). Throws InputError for text that is not JSON, or a template or script the page cannot hold.
ViewPage BuildViewPage(const RunData& run, const std::string& run_json, const std::string& summary_json,
                       const std::string& name, const ViewAssets& assets, const ViewOptions& options = {});

// Standard base64 (RFC 4648, with padding) of `size` bytes.
std::string Base64(const void* data, std::size_t size);

}  // namespace formsim::render
