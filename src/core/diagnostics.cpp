#include "formsim/core/diagnostics.hpp"

#include <cstdio>
#include <cstdlib>

namespace formsim {

std::string Diagnostic::Format() const {
  std::string out = where.file.empty() ? std::string("<input>") : where.file;
  if (where.line > 0) {
    out += ":" + std::to_string(where.line);
    if (where.column > 0) out += ":" + std::to_string(where.column);
  }
  out += severity == Severity::kError ? ": error: " : ": warning: ";
  out += message;
  if (!where.key.empty()) out += " [" + where.key + "]";
  return out;
}

void Diagnostics::Error(SourceLocation where, std::string message) {
  items_.push_back({Severity::kError, std::move(where), std::move(message)});
}
void Diagnostics::Warning(SourceLocation where, std::string message) {
  items_.push_back({Severity::kWarning, std::move(where), std::move(message)});
}
bool Diagnostics::HasErrors() const {
  for (const auto& d : items_)
    if (d.severity == Severity::kError) return true;
  return false;
}
std::vector<std::string> Diagnostics::Warnings() const {
  std::vector<std::string> out;
  for (const auto& d : items_)
    if (d.severity == Severity::kWarning) out.push_back(d.Format());
  return out;
}
void Diagnostics::ThrowIfErrors() const {
  if (!HasErrors()) return;
  std::vector<Diagnostic> errors;
  for (const auto& d : items_)
    if (d.severity == Severity::kError) errors.push_back(d);
  throw InputError(std::move(errors));
}
void Diagnostics::Append(const Diagnostics& other) {
  items_.insert(items_.end(), other.items_.begin(), other.items_.end());
}

static std::string JoinDiagnostics(const std::vector<Diagnostic>& ds) {
  std::string out;
  for (std::size_t i = 0; i < ds.size(); ++i) {
    if (i) out += "\n";
    out += ds[i].Format();
  }
  return out;
}

InputError::InputError(std::vector<Diagnostic> diagnostics)
    : std::runtime_error(JoinDiagnostics(diagnostics)), diagnostics_(std::move(diagnostics)) {}

InputError::InputError(SourceLocation where, const std::string& message)
    : InputError(std::vector<Diagnostic>{{Severity::kError, std::move(where), message}}) {}

void InvariantFailure(const char* expr, const char* file, int line, const std::string& msg) {
  std::fprintf(stderr, "formsim: internal error at %s:%d: %s (%s)\n", file, line, msg.c_str(), expr);
  std::abort();
}

}  // namespace formsim
