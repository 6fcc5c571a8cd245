// Output files that never pose as complete while being written: data goes to "<path>.partial" and is
// renamed to <path> only by Commit(). An interrupted writer leaves "<path>.partial": readable, and
// visibly incomplete.
#pragma once
#include <cstdio>
#include <string>

namespace formsim {

class AtomicFile {
 public:
  // Opens "<path>.partial" for writing; throws std::runtime_error naming the path if it cannot.
  explicit AtomicFile(std::string path);
  ~AtomicFile();  // an uncommitted file stays as "<path>.partial"
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::FILE* stream() { return f_; }
  void Write(const std::string& s);
  void Flush();
  // Flushes, closes and renames "<path>.partial" to <path>.
  void Commit();
  // Flushes and closes, leaving "<path>.partial" in place (for interrupted runs).
  void Abandon();
  const std::string& path() const { return path_; }
  std::string partial_path() const { return path_ + ".partial"; }

 private:
  std::string path_;
  std::FILE* f_ = nullptr;
};

// Writes `content` to `path` atomically (temporary file + rename).
void WriteFileAtomically(const std::string& path, const std::string& content);
// Reads a whole file; throws std::runtime_error naming the path if it cannot.
std::string ReadFile(const std::string& path);

}  // namespace formsim
