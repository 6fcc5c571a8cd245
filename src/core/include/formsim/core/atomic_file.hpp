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
  // Closes and removes "<path>.partial" (a write that failed: nothing half-written is left).
  void Discard();
  const std::string& path() const { return path_; }
  std::string partial_path() const { return path_ + ".partial"; }

 private:
  std::string path_;
  std::FILE* f_ = nullptr;
};

// An exclusive lock on an output folder for as long as it lives: "<dir>/.formsim.lock" (created if missing,
// holding the owner's pid) locked with flock(2). A second writer - another process or the same one - is
// refused with an InputError naming the folder and the pid holding it, before it touches anything there. On
// a filesystem without locks (flock fails otherwise) it warns and does not lock.
class FolderLock {
 public:
  explicit FolderLock(const std::string& dir);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  static constexpr const char* kFileName = ".formsim.lock";

 private:
  int fd_ = -1;
};

// Writes `content` to `path` atomically (temporary file + rename); on failure (a full disk) the temporary
// file is removed and `path` is untouched.
void WriteFileAtomically(const std::string& path, const std::string& content);
// Reads a whole file; throws std::runtime_error naming the path if it cannot.
std::string ReadFile(const std::string& path);

}  // namespace formsim
