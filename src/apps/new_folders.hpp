// The output folders a command is about to create: when the command is refused (an input error, exit 2)
// after it created them, the ones it created and that are still empty are removed again, so that a refused
// command leaves no folder behind. A command that ran (even if it then failed) keeps its folders.
#pragma once
#include <filesystem>
#include <system_error>
#include <vector>

namespace formsim::apps {

class NewFolders {
 public:
  NewFolders() = default;
  NewFolders(const NewFolders&) = delete;
  NewFolders& operator=(const NewFolders&) = delete;
  // Remembers every part of `dir` that does not exist yet (call before it is created).
  void Expect(const std::filesystem::path& dir) {
    if (dir.empty()) return;
    std::error_code ec;
    std::vector<std::filesystem::path> missing;
    for (std::filesystem::path p = std::filesystem::absolute(dir, ec).lexically_normal(); !p.empty() && !std::filesystem::exists(p, ec);
         p = p.parent_path()) {
      missing.push_back(p);
      if (p == p.parent_path()) break;
    }
    created_.insert(created_.end(), missing.begin(), missing.end());  // deepest first
  }
  void Keep() { keep_ = true; }
  ~NewFolders() {
    if (keep_) return;
    for (const auto& p : created_) {
      std::error_code ec;
      if (std::filesystem::is_directory(p, ec) && std::filesystem::is_empty(p, ec)) std::filesystem::remove(p, ec);
    }
  }

 private:
  std::vector<std::filesystem::path> created_;
  bool keep_ = false;
};

}  // namespace formsim::apps
