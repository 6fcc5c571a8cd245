#include "formsim/core/atomic_file.hpp"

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
  f.Write(content);
  f.Commit();
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read '" + path + "'");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace formsim
