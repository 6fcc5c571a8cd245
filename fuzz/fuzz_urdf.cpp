// libFuzzer harness: a URDF's text through the model loader (sim::LoadRobotModel: urdfdom, drive
// detection, mesh hulls). The loader reads a file, so each input is written to robot.urdf in a
// temporary folder of this process; package:// and relative meshes resolve in the repository's models/
// and the third-party model folders the seeds come from (TurtleBot3's and the Husky's meshes).
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "formsim/sim/urdf_loader.hpp"
#include "fuzz_check.hpp"

namespace {

namespace fs = std::filesystem;

// A private folder, removed when the process ends.
class TempDir {
 public:
  TempDir() {
    std::string pattern = (fs::temp_directory_path() / "formsim_fuzz_urdf_XXXXXX").string();
    if (!mkdtemp(pattern.data())) {
      std::perror("fuzz_urdf: mkdtemp");
      std::abort();
    }
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

void WriteFileOrAbort(const fs::path& path, const std::uint8_t* data, std::size_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f || std::fwrite(data, 1, size, f) != size || std::fclose(f) != 0) {
    std::perror("fuzz_urdf: writing the input");
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  spdlog::set_level(spdlog::level::off);
  static const TempDir dir;
  const fs::path urdf = dir.path() / "robot.urdf";
  WriteFileOrAbort(urdf, data, size);
  formsim::sim::ModelOptions options;
  options.model_paths = {FORMSIM_SOURCE_DIR "/models", FORMSIM_SOURCE_DIR "/models/thirdparty/turtlebot3",
                         FORMSIM_SOURCE_DIR "/models/thirdparty/husky_bullet3"};
  try {
    formsim::sim::LoadRobotModel(urdf.string(), options);
  } catch (const formsim::InputError& e) {
    formsim::fuzz::CheckInputError(e, /*require_place=*/false);  // urdfdom's own errors carry no line
  }
  return 0;
}
