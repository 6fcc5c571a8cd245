// MarkRunFailed: after a runtime failure outside the run loop's own checks (an exception: a disk that
// fills up, a video encoder that dies), run.json must say "failed" with the error, never "running".
#include <nlohmann/json.hpp>

#include <cstdio>
#include <exception>
#include <filesystem>

#include "formsim/core/atomic_file.hpp"
#include "formsim/runner/runner.hpp"

namespace formsim::runner {

bool MarkRunFailed(const std::string& out_dir, const std::string& error) {
  const std::string path = (std::filesystem::path(out_dir) / "run.json").string();
  nlohmann::ordered_json run = nlohmann::ordered_json::object();
  try {
    run = nlohmann::ordered_json::parse(ReadFile(path));
  } catch (const std::exception&) {
    // No readable run.json (the failure came before it was written): write one that says what happened.
    run["format_version"] = 1;
  }
  run["status"] = "failed";
  run["error"] = error;
  try {
    WriteFileAtomically(path, run.dump(2) + "\n");
    return true;
  } catch (const std::exception&) {
  }
  // A full disk: no room for a second copy. Overwriting run.json in place frees its blocks first, so a short
  // record of the failure fits where the "running" one was; if even that fails, run.json goes, so that
  // nothing says "running" (a missing run.json reads as a run that did not finish).
  nlohmann::ordered_json brief = {{"format_version", 1}, {"status", "failed"}, {"error", error}};
  const std::string text = brief.dump() + "\n";
  if (std::FILE* f = std::fopen(path.c_str(), "wb")) {
    const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
    if (std::fclose(f) == 0 && ok) return true;
  }
  std::error_code ec;
  std::filesystem::remove(path, ec);
  return false;
}

}  // namespace formsim::runner
