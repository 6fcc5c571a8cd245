#include "formsim/core/atomic_file.hpp"

#include "formsim/core/diagnostics.hpp"
#include "formsim/core/logging.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace formsim {

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  f_ = std::fopen(partial_path().c_str(), "wb");
  if (!f_) throw std::runtime_error("cannot write '" + partial_path() + "': " + std::strerror(errno));
}

AtomicFile::~AtomicFile() {
  if (f_) std::fclose(f_);
}

void AtomicFile::Write(const std::string& s) {
  if (f_ && std::fwrite(s.data(), 1, s.size(), f_) != s.size())
    throw std::runtime_error("write failed on '" + partial_path() + "': " + std::strerror(errno));
}

void AtomicFile::Flush() {
  if (f_) std::fflush(f_);
}

void AtomicFile::Commit() {
  if (!f_) return;
  bool ok = std::fflush(f_) == 0;
  ok = std::fclose(f_) == 0 && ok;  // a full disk can surface only here
  f_ = nullptr;
  if (!ok || std::rename(partial_path().c_str(), path_.c_str()) != 0)
    throw std::runtime_error("cannot finish '" + path_ + "': " + std::strerror(errno));
}

void AtomicFile::Abandon() {
  if (!f_) return;
  std::fflush(f_);
  std::fclose(f_);
  f_ = nullptr;
}

void WriteFileAtomically(const std::string& path, const std::string& content) {
  AtomicFile f(path);
  try {
    f.Write(content);
    f.Commit();
  } catch (...) {
    f.Discard();  // a full disk must not leave an empty or cut "<path>.partial" behind
    throw;
  }
}

void AtomicFile::Discard() {
  if (f_) std::fclose(f_);
  f_ = nullptr;
  std::remove(partial_path().c_str());
}

FolderLock::FolderLock(const std::string& dir) {
  const std::string path = dir + "/" + kFileName;
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw InputError(SourceLocation{dir}, std::string("cannot write into the output folder: ") + std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    char buf[32] = "";
    const ssize_t n = ::pread(fd_, buf, sizeof buf - 1, 0);
    ::close(fd_);
    fd_ = -1;
    if (err != EWOULDBLOCK) {  // a filesystem without locks (some network ones): run unlocked, as before
      Logger()->warn("{}: cannot lock the output folder ({}): a second run into it would not be refused", dir,
                     std::strerror(err));
      return;
    }
    std::string pid(buf, n > 0 ? static_cast<std::size_t>(n) : 0);
    while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
    throw InputError(SourceLocation{dir}, "the output folder is in use by another formsim run" +
                                              (pid.empty() ? std::string() : " (pid " + pid + ")") +
                                              ": two runs into one folder would mix their files; wait for it or choose another folder");
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) == 0) {
    const ssize_t w = ::pwrite(fd_, pid.data(), pid.size(), 0);
    (void)w;  // the pid is only for the message above
  }
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read '" + path + "'");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace formsim
