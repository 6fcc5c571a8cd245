#include "formsim/render/video_encoder.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>
#include <vector>

#include "formsim/core/diagnostics.hpp"

extern char** environ;

namespace formsim::render {
namespace {
constexpr int kPipeBytes = 1 << 20;  // a bigger pipe lets drawing and encoding overlap
constexpr std::size_t kMaxStderrBytes = 16 * 1024;
constexpr std::size_t kQueuedFrames = 2;  // frames buffered between drawing and ffmpeg
}  // namespace

// RGBA (top row first) -> planar yuv420p, BT.709 limited range (Y 16..235, Cb/Cr 16..240), chroma from
// the mean of each 2x2 block. 8-bit fixed-point coefficients; the rows of each matrix sum so that grey
// maps to Cb = Cr = 128 exactly.
void RgbaToYuv420(const std::uint8_t* rgba, int w, int h, std::uint8_t* out) {
  std::uint8_t* y_plane = out;
  std::uint8_t* u_plane = out + static_cast<std::size_t>(w) * h;
  std::uint8_t* v_plane = u_plane + static_cast<std::size_t>(w / 2) * (h / 2);
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* row = rgba + static_cast<std::size_t>(y) * w * 4;
    std::uint8_t* yo = y_plane + static_cast<std::size_t>(y) * w;
    for (int x = 0; x < w; ++x) {
      const int r = row[4 * x], g = row[4 * x + 1], b = row[4 * x + 2];
      yo[x] = static_cast<std::uint8_t>(((47 * r + 157 * g + 16 * b + 128) >> 8) + 16);
    }
  }
  for (int y = 0; y < h / 2; ++y) {
    const std::uint8_t* r0 = rgba + static_cast<std::size_t>(2 * y) * w * 4;
    const std::uint8_t* r1 = r0 + static_cast<std::size_t>(w) * 4;
    std::uint8_t* uo = u_plane + static_cast<std::size_t>(y) * (w / 2);
    std::uint8_t* vo = v_plane + static_cast<std::size_t>(y) * (w / 2);
    for (int x = 0; x < w / 2; ++x) {
      const int i = 8 * x;
      const int r = r0[i] + r0[i + 4] + r1[i] + r1[i + 4];
      const int g = r0[i + 1] + r0[i + 5] + r1[i + 1] + r1[i + 5];
      const int b = r0[i + 2] + r0[i + 6] + r1[i + 2] + r1[i + 6];
      uo[x] = static_cast<std::uint8_t>(((-26 * r - 86 * g + 112 * b + 512) >> 10) + 128);
      vo[x] = static_cast<std::uint8_t>(((112 * r - 102 * g - 10 * b + 512) >> 10) + 128);
    }
  }
}

struct VideoEncoder::Impl {
  int width = 0, height = 0;
  std::vector<std::uint8_t> yuv;  // the writer's conversion buffer
  pid_t pid = -1;
  int in_fd = -1;   // our end of ffmpeg's stdin
  int err_fd = -1;  // our end of ffmpeg's stderr
  std::thread err_reader;
  std::mutex err_mutex;
  std::string err_text;
  struct sigaction old_pipe {};
  bool finished = false;

  // A writer thread feeds the pipe, so drawing the next frame overlaps with ffmpeg reading this one.
  std::thread writer;
  std::mutex q_mutex;
  std::condition_variable q_cv;
  std::deque<std::vector<std::uint8_t>> queue;  // frames waiting for the pipe
  std::vector<std::vector<std::uint8_t>> spare;  // recycled buffers
  bool closing = false;
  int write_errno = 0;  // set by the writer when the pipe broke

  void WriterLoop() {
    while (true) {
      std::vector<std::uint8_t> frame;
      {
        std::unique_lock<std::mutex> lock(q_mutex);
        q_cv.wait(lock, [&] { return !queue.empty() || closing; });
        if (queue.empty()) return;
        frame = std::move(queue.front());
        queue.pop_front();
      }
      yuv.resize(static_cast<std::size_t>(width) * height * 3 / 2);
      RgbaToYuv420(frame.data(), width, height, yuv.data());
      const std::uint8_t* p = yuv.data();
      std::size_t left = yuv.size();
      int err = 0;
      while (left > 0) {
        const ssize_t n = write(in_fd, p, left);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) {
          err = errno;
          break;
        }
        p += n;
        left -= static_cast<std::size_t>(n);
      }
      std::lock_guard<std::mutex> lock(q_mutex);
      spare.push_back(std::move(frame));
      if (err != 0) {
        write_errno = err;
        queue.clear();
      }
      q_cv.notify_all();
      if (err != 0) return;
    }
  }
  void StopWriter() {
    {
      std::lock_guard<std::mutex> lock(q_mutex);
      closing = true;
    }
    q_cv.notify_all();
    if (writer.joinable()) writer.join();
  }

  std::string Stderr() {
    std::lock_guard<std::mutex> lock(err_mutex);
    std::string s = err_text;
    while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
    return s;
  }
  // Closes the pipe, waits for ffmpeg; returns its exit status (or -1 when killed by a signal).
  int Wait() {
    StopWriter();
    if (in_fd >= 0) close(in_fd), in_fd = -1;
    int status = 0;
    if (pid > 0) {
      while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
      }
      pid = -1;
    }
    if (err_reader.joinable()) err_reader.join();
    if (err_fd >= 0) close(err_fd), err_fd = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
};

VideoEncoder::VideoEncoder(VideoOptions options) : options_(std::move(options)), impl_(std::make_unique<Impl>()) {
  namespace fs = std::filesystem;
  const std::string partial = partial_path();
  if (options_.width % 2 != 0 || options_.height % 2 != 0 || options_.width <= 0 || options_.height <= 0)
    throw InputError(SourceLocation{options_.path, 0, 0, {}}, "H.264 yuv420p needs an even, positive image size");
  if (!(options_.fps > 0.0)) throw InputError(SourceLocation{options_.path, 0, 0, {}}, "frame rate must be positive");
  if (fs::is_directory(options_.path))
    throw InputError(SourceLocation{options_.path, 0, 0, {}}, "cannot write the video: this is a directory");
  {
    const int fd = open(partial.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0)
      throw InputError(SourceLocation{options_.path, 0, 0, {}},
                       "cannot write the video ('" + partial + "': " + std::strerror(errno) + ")");
    close(fd);
  }

  int in_pipe[2], err_pipe[2];
  if (pipe2(in_pipe, O_CLOEXEC) != 0 || pipe2(err_pipe, O_CLOEXEC) != 0)
    throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  fcntl(in_pipe[1], F_SETPIPE_SZ, kPipeBytes);

  char size[32], fps[32], crf[16];
  std::snprintf(size, sizeof size, "%dx%d", options_.width, options_.height);
  std::snprintf(fps, sizeof fps, "%.10g", options_.fps);
  std::snprintf(crf, sizeof crf, "%d", options_.crf);
  std::vector<std::string> args = {options_.ffmpeg, "-hide_banner", "-loglevel", "error", "-y",
                                   "-f", "rawvideo", "-pix_fmt", "yuv420p", "-video_size", size,
                                   "-framerate", fps, "-i", "pipe:0", "-an",
                                   "-c:v", "libx264", "-preset", options_.preset, "-crf", crf,
                                   "-pix_fmt", "yuv420p", "-color_range", "tv", "-colorspace", "bt709",
                                   "-color_primaries", "bt709", "-color_trc", "bt709",
                                   "-movflags", "+faststart", "-f", "mp4", partial};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, in_pipe[0], 0);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&fa, err_pipe[1], 2);
  // ffmpeg in a process group of its own: a Ctrl-C on the terminal or `timeout`'s signal to formsim's group
  // reaches formsim alone, which ends the run as interrupted and stops the encoder itself (the destructor),
  // instead of an encoder that dies first turning the interrupted run into a failed one.
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setpgroup(&attr, 0);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
  pid_t pid = -1;
  const int rc = posix_spawnp(&pid, options_.ffmpeg.c_str(), &fa, &attr, argv.data(), environ);
  posix_spawnattr_destroy(&attr);
  posix_spawn_file_actions_destroy(&fa);
  close(in_pipe[0]);
  close(err_pipe[1]);
  if (rc != 0) {
    close(in_pipe[1]);
    close(err_pipe[0]);
    std::remove(partial.c_str());
    throw InputError(SourceLocation{options_.ffmpeg, 0, 0, {}},
                     std::string("cannot start ffmpeg (") + std::strerror(rc) +
                         "): install the Debian package ffmpeg, or name the program with --ffmpeg");
  }
  Impl& m = *impl_;
  m.width = options_.width;
  m.height = options_.height;
  m.pid = pid;
  m.in_fd = in_pipe[1];
  m.err_fd = err_pipe[0];
  // Writing to a pipe whose reader died must give EPIPE (reported with ffmpeg's message), not kill us.
  struct sigaction ign {};
  ign.sa_handler = SIG_IGN;
  sigaction(SIGPIPE, &ign, &m.old_pipe);
  m.writer = std::thread([&m] { m.WriterLoop(); });
  m.err_reader = std::thread([&m] {
    char buf[4096];
    while (true) {
      const ssize_t n = read(m.err_fd, buf, sizeof buf);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;
      std::lock_guard<std::mutex> lock(m.err_mutex);
      if (m.err_text.size() < kMaxStderrBytes) m.err_text.append(buf, static_cast<std::size_t>(n));
    }
  });
}

VideoEncoder::~VideoEncoder() {
  Impl& m = *impl_;
  if (!m.finished) {
    if (m.pid > 0) kill(m.pid, SIGTERM);
    {
      std::lock_guard<std::mutex> lock(m.q_mutex);
      m.queue.clear();
    }
    m.Wait();
    std::remove(partial_path().c_str());
  }
  sigaction(SIGPIPE, &m.old_pipe, nullptr);
}

void VideoEncoder::AddFrame(const Image& image) {
  Impl& m = *impl_;
  if (m.in_fd < 0) throw std::runtime_error("video encoder already finished");
  if (image.width != options_.width || image.height != options_.height)
    throw std::runtime_error("video frame has the wrong size");
  std::unique_lock<std::mutex> lock(m.q_mutex);
  m.q_cv.wait(lock, [&] { return m.queue.size() < kQueuedFrames || m.write_errno != 0; });
  if (m.write_errno != 0) {
    lock.unlock();
    const int status = m.Wait();
    std::remove(partial_path().c_str());
    m.finished = true;
    throw std::runtime_error("ffmpeg stopped while encoding '" + options_.path + "' (exit status " +
                             std::to_string(status) + "): " + m.Stderr());
  }
  std::vector<std::uint8_t> buf;
  if (!m.spare.empty()) {
    buf = std::move(m.spare.back());
    m.spare.pop_back();
  }
  lock.unlock();
  buf.assign(image.rgba.begin(), image.rgba.end());
  lock.lock();
  m.queue.push_back(std::move(buf));
  lock.unlock();
  m.q_cv.notify_all();
  ++frames_;
}

void VideoEncoder::Finish() {
  Impl& m = *impl_;
  if (m.finished) return;
  const int status = m.Wait();
  m.finished = true;
  if (status != 0) {
    std::remove(partial_path().c_str());
    throw std::runtime_error("ffmpeg failed on '" + options_.path + "' (exit status " + std::to_string(status) +
                             "): " + m.Stderr());
  }
  if (std::rename(partial_path().c_str(), options_.path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(partial_path().c_str());
    throw std::runtime_error("cannot finish '" + options_.path + "': " + why);
  }
}

}  // namespace formsim::render
