// Exact, locale-independent number formatting for traces: the shortest text that reads back to the
// same double (std::to_chars), so re-reading a trace gives the recorded values bit for bit.
#pragma once
#include <charconv>
#include <string>

namespace formsim::runner {

inline void AppendNumber(std::string& out, double v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, res.ptr);
}
inline void AppendNumber(std::string& out, long long v) {
  char buf[24];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, res.ptr);
}

}  // namespace formsim::runner
