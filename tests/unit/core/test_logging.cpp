// formsim::Logger / SetLogger: the library's log lines go to stderr by default (never stdout), to the
// caller's logger once replaced, nowhere once silenced; SetupLogging (the CLI) keeps "[level] text".
#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>

#include <sstream>

#include "formsim/core/logging.hpp"

namespace {

class LoggingTest : public ::testing::Test {
 protected:
  void TearDown() override { formsim::SetupLogging("info"); }  // leave the process as the CLI would
};

TEST_F(LoggingTest, DefaultGoesToStderrNotStdout) {
  formsim::SetupLogging("info");
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  formsim::Logger()->info("dmpc: {}", 42);
  const std::string out = testing::internal::GetCapturedStdout();
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(out, "");
  EXPECT_NE(err.find("[info] dmpc: 42"), std::string::npos) << err;
}

TEST_F(LoggingTest, ReplacedLoggerReceivesTheLines) {
  std::ostringstream captured;
  auto logger = std::make_shared<spdlog::logger>("mine", std::make_shared<spdlog::sinks::ostream_sink_mt>(captured));
  logger->set_pattern("%l|%v");
  formsim::SetLogger(logger);
  testing::internal::CaptureStderr();
  formsim::Logger()->warn("robot '{}' tipped", "r1");
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  EXPECT_EQ(captured.str(), "warning|robot 'r1' tipped\n");
}

TEST_F(LoggingTest, NullSilences) {
  formsim::SetLogger(nullptr);
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  formsim::Logger()->error("nothing to see");
  EXPECT_EQ(testing::internal::GetCapturedStdout(), "");
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  EXPECT_NE(formsim::Logger(), nullptr);
}

TEST_F(LoggingTest, SetupLoggingRejectsUnknownLevels) {
  EXPECT_FALSE(formsim::SetupLogging("loud"));
  EXPECT_TRUE(formsim::SetupLogging("off"));
  EXPECT_EQ(formsim::Logger()->level(), spdlog::level::off);
}

// The run's log line printed a real-time factor of 0.47 as "0x" ({:.0f}); three significant digits at
// every scale, no exponent.
TEST(FormatSignificant, ThreeDigitsAtEveryScale) {
  EXPECT_EQ(formsim::FormatSignificant(0.47, 3), "0.470");
  EXPECT_EQ(formsim::FormatSignificant(0.4712, 3), "0.471");
  EXPECT_EQ(formsim::FormatSignificant(0.000471, 3), "0.000471");
  EXPECT_EQ(formsim::FormatSignificant(5.0, 3), "5.00");
  EXPECT_EQ(formsim::FormatSignificant(92.34, 3), "92.3");
  EXPECT_EQ(formsim::FormatSignificant(1012.4, 3), "1012");  // the integer part is never cut
  EXPECT_EQ(formsim::FormatSignificant(0.0, 3), "0");        // a run of no time
}

}  // namespace
