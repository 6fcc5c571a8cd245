#include <gtest/gtest.h>

#include "formsim/core/diagnostics.hpp"

namespace formsim {
namespace {

TEST(Diagnostics, FormatsFileLineColumn) {
  Diagnostic d{Severity::kError, {"w.yaml", 3, 7, "physics.dt"}, "expected a number"};
  EXPECT_EQ(d.Format(), "w.yaml:3:7: error: expected a number [physics.dt]");
}

TEST(Diagnostics, ThrowsAllErrorsAtOnce) {
  Diagnostics ds;
  ds.Error({"a.yaml", 1, 1, ""}, "first");
  ds.Warning({"a.yaml", 2, 1, ""}, "only a warning");
  ds.Error({"a.yaml", 5, 2, ""}, "second");
  try {
    ds.ThrowIfErrors();
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    ASSERT_EQ(e.diagnostics().size(), 2u);
    EXPECT_STREQ(e.what(), "a.yaml:1:1: error: first\na.yaml:5:2: error: second");
  }
}

}  // namespace
}  // namespace formsim
