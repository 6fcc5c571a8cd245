// What a harness accepts as the outcome of one input: success, or an InputError every diagnostic of which
// names its file and a place in it (a line or a key). Anything else (another exception, a crash, a
// sanitizer report, an InputError without a location) is a finding: the harness aborts.
#pragma once
#include <cstdio>
#include <cstdlib>
#include <string>

#include "formsim/core/diagnostics.hpp"

namespace formsim::fuzz {

// `require_place` = false accepts a diagnostic that names only its file (the URDF loader's whole-file
// errors: urdfdom reports no position).
inline void CheckInputError(const InputError& e, bool require_place = true) {
  if (e.diagnostics().empty()) {
    std::fprintf(stderr, "fuzz: InputError without diagnostics: %s\n", e.what());
    std::abort();
  }
  for (const Diagnostic& d : e.diagnostics()) {
    if (d.where.file.empty() || (require_place && d.where.line <= 0 && d.where.key.empty())) {
      std::fprintf(stderr, "fuzz: input error without a location: %s\n", d.Format().c_str());
      std::abort();
    }
  }
}

inline std::string AsText(const unsigned char* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

}  // namespace formsim::fuzz
