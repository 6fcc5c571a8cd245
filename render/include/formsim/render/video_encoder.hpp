// MP4 (H.264, yuv420p, BT.709, +faststart) through Debian's ffmpeg CLI. Frames are converted to
// yuv420p on a writer thread and fed to ffmpeg through a pipe.
// The video is written to "<path>.partial" and renamed to <path> only when ffmpeg has finished
// successfully, so a failed or interrupted encode never leaves a complete-looking .mp4.
#pragma once
#include <memory>
#include <string>

#include "formsim/render/image.hpp"

namespace formsim::render {

struct VideoOptions {
  std::string path;            // output .mp4
  int width = 1280;            // [px], even
  int height = 720;            // [px], even
  double fps = 30.0;           // [frames/s]
  std::string ffmpeg = "ffmpeg";  // program name (searched in PATH) or path
  std::string preset = "veryfast";  // libx264 preset
  int crf = 20;                // libx264 quality (lower is better, 18..23 is typical)
};

class VideoEncoder {
 public:
  // Starts ffmpeg. Throws InputError when the output cannot be written or ffmpeg cannot be started
  // (naming the file or the program).
  explicit VideoEncoder(VideoOptions options);
  // Without Finish(): stops ffmpeg and removes the partial file.
  ~VideoEncoder();
  VideoEncoder(const VideoEncoder&) = delete;
  VideoEncoder& operator=(const VideoEncoder&) = delete;

  // Sends one frame (must have the configured size). Throws std::runtime_error (with ffmpeg's
  // message) when ffmpeg has failed.
  void AddFrame(const Image& image);
  // Closes the pipe, waits for ffmpeg, renames the partial file. Throws std::runtime_error on failure
  // (the partial file is removed).
  void Finish();
  long frames() const { return frames_; }
  std::string partial_path() const { return options_.path + ".partial"; }

 private:
  struct Impl;
  VideoOptions options_;
  std::unique_ptr<Impl> impl_;
  long frames_ = 0;
};

}  // namespace formsim::render
