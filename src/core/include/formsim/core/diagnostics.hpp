// Diagnostics for bad user input: every problem with its place, reported all at once.
// Bad input throws InputError (exit code 2 at the CLI); broken invariants abort; solver outcomes are values.
#pragma once
#include <stdexcept>
#include <string>
#include <vector>

namespace formsim {

// A place in an input file. line and column are 1-based; 0 means unknown.
struct SourceLocation {
  std::string file;
  int line = 0;
  int column = 0;
  std::string key;  // dotted key path inside the file where that helps (e.g. "robots[1].urdf")
};

enum class Severity { kError, kWarning };

struct Diagnostic {
  Severity severity = Severity::kError;
  SourceLocation where;
  std::string message;
  // "file:line:col: error: message" (line/col omitted when unknown; key appended when set).
  std::string Format() const;
};

class Diagnostics {
 public:
  void Error(SourceLocation where, std::string message);
  void Warning(SourceLocation where, std::string message);
  bool HasErrors() const;
  const std::vector<Diagnostic>& All() const { return items_; }
  std::vector<std::string> Warnings() const;  // formatted warnings only
  // Throws InputError holding every diagnostic if any error was recorded.
  void ThrowIfErrors() const;
  void Append(const Diagnostics& other);

 private:
  std::vector<Diagnostic> items_;
};

// Bad user input (world file, URDF, CLI flags, problem JSON). what() lists every error, one per line.
class InputError : public std::runtime_error {
 public:
  explicit InputError(std::vector<Diagnostic> diagnostics);
  InputError(SourceLocation where, const std::string& message);
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }

 private:
  std::vector<Diagnostic> diagnostics_;
};

// Aborts with a message when an internal invariant is broken (a bug, not bad input).
[[noreturn]] void InvariantFailure(const char* expr, const char* file, int line, const std::string& msg);
#define FORMSIM_ASSERT(cond, msg) \
  do { if (!(cond)) ::formsim::InvariantFailure(#cond, __FILE__, __LINE__, (msg)); } while (0)

}  // namespace formsim
