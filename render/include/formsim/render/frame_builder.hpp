// The ONE way frames are made: scene + the samples seen so far → Frame. Rendering during a run (feed
// each recorded TickSample as it is recorded) and re-rendering from a run directory (feed RunData's
// samples in order) go through this class and FrameSchedule, so they give the same frames.
#pragma once
#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "formsim/render/frame.hpp"
#include "formsim/render/run_data.hpp"

namespace formsim::render {

// How the camera moves when none is given: kFit shows the whole scene (bounds and paths); kFollow keeps the
// team centred (the centre of the robots' bounding box at each frame) in a view of fixed width; kAuto follows
// when the whole scene would be wider than kAutoFollowSceneM (a long lane), else fits.
enum class CameraMode { kAuto, kFit, kFollow };
inline constexpr double kAutoFollowSceneM = 25.0;
// A following view is this many times the team's first extent plus kFollowMarginM wide (at least
// kMinFollowWidthM), unless follow_width_m says otherwise [m].
inline constexpr double kFollowTeamFactor = 3.0, kFollowMarginM = 4.0, kMinFollowWidthM = 6.0;

struct FrameBuilderOptions {
  std::optional<Camera> camera;       // fixed camera; unset: camera_mode
  CameraMode camera_mode = CameraMode::kAuto;
  double follow_width_m = 0.0;        // kFollow: the view's width [m]; 0: from the team's extent
  double fit_margin = 0.08;           // automatic fit: margin on each side, fraction of the view
  double trail_seconds = 5.0;         // trail length [s]; 0 for none
  double trail_point_interval_s = 1.0 / 30.0;  // trail points at least this far apart in time [s]
  double edge_error_scale_m = 0.10;   // |error| drawn fully red [m]
  bool edge_labels = true;            // error label at each edge's midpoint (only for <= 12 edges)
  int max_hud_edges = 8;              // HUD lists at most this many edges (the worst ones beyond)
  int max_legend_robots = 8;          // legend lists at most this many robots
  bool grid = true;
  bool scale_bar = true;
};

// Top-view footprints of a robot's visuals (robot frame), in drawing order.
std::vector<Footprint> FootprintsOf(const SceneRobot& robot);

// The camera region that shows the whole scene (bounds, paths and robot sizes) with `margin` (a
// fraction of the region) on each side; the renderer fits it into the image beside its panels.
Camera FitCamera(const Scene& scene, double margin);

class FrameBuilder {
 public:
  FrameBuilder(Scene scene, FrameBuilderOptions options);

  // Appends the samples of one recorded tick (ticks ascending). Throws InputError when the sample
  // does not match the scene (robot or edge count).
  void Push(const TickSample& sample);
  // The frame at the latest pushed sample; its trails cover [t - trail_seconds, t].
  // Requires at least one pushed sample.
  Frame Build() const;
  bool empty() const { return !latest_; }
  const TickSample& latest() const { return *latest_; }
  const Scene& scene() const { return scene_; }
  const Camera& camera() const { return camera_; }  // fixed or fitted; a following camera moves from this one
  bool follows() const { return follow_; }

 private:
  struct TrailPoint {
    std::int64_t index;  // running sample count
    double t;
    Vec2 p;
  };
  Scene scene_;
  FrameBuilderOptions options_;
  Camera camera_;
  bool follow_ = false;
  std::vector<std::vector<Footprint>> footprints_;
  std::vector<std::deque<TrailPoint>> trails_;
  std::optional<TickSample> latest_;
  std::int64_t pushed_ = 0;
};

// Which video frames are due: frame k shows time t0 + k / fps [s], where t0 is the first sample's
// time, and is made from the first sample at or after that time.
class FrameSchedule {
 public:
  explicit FrameSchedule(double fps);
  // Called once per sample, times ascending: how many frames are due now (0, 1 or more: a trace
  // recorded more coarsely than the frame rate repeats a sample).
  int DueAt(double t);
  std::int64_t next_index() const { return next_; }
  double TimeOf(std::int64_t index) const;
  // The number of frames a run from t_first to t_last [s] gives.
  static std::int64_t FrameCount(double t_first, double t_last, double fps);

 private:
  double fps_;
  std::optional<double> t0_;
  std::int64_t next_ = 0;
};

// The frame at time `t` [s] of a run: built from the samples up to the first one at or after `t`
// (the same frame the video shows at that time). Throws InputError when `t` is outside the run.
Frame BuildFrameAt(const RunData& run, const FrameBuilderOptions& options, double t);

}  // namespace formsim::render
