#include <gtest/gtest.h>

#include <filesystem>

#include "formsim/core/atomic_file.hpp"

namespace formsim {
namespace {
namespace fs = std::filesystem;

TEST(AtomicFile, AppearsOnlyOnCommit) {
  const fs::path dir = fs::temp_directory_path() / "formsim_atomic_test";
  fs::create_directories(dir);
  const std::string path = (dir / "out.csv").string();
  fs::remove(path);
  {
    AtomicFile f(path);
    f.Write("a,b\n");
    f.Flush();
    EXPECT_FALSE(fs::exists(path));
    EXPECT_TRUE(fs::exists(path + ".partial"));
    f.Commit();
  }
  EXPECT_TRUE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".partial"));
  EXPECT_EQ(ReadFile(path), "a,b\n");
}

TEST(AtomicFile, AbandonedFileStaysMarkedPartial) {
  const fs::path dir = fs::temp_directory_path() / "formsim_atomic_test";
  fs::create_directories(dir);
  const std::string path = (dir / "abandoned.csv").string();
  fs::remove(path);
  {
    AtomicFile f(path);
    f.Write("x\n");
    f.Abandon();
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_EQ(ReadFile(path + ".partial"), "x\n");
}

}  // namespace
}  // namespace formsim
