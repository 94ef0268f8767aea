#include "common/file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "common/error.h"

namespace ehsteer {
namespace {

namespace fs = std::filesystem;

std::string MessageOf(const std::string& path, std::uintmax_t max_bytes) {
  try {
    ReadRegularFile("scenario file", path, max_bytes);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ReadRegularFile, RefusesADeviceBeforeReadingIt) {
  // /dev/zero never ends: reading it was a hang.
  EXPECT_EQ(MessageOf("/dev/zero", 100),
            "scenario file = /dev/zero: is not a regular file (a device, FIFO or socket)");
}

TEST(ReadRegularFile, RefusesADirectoryAndAMissingFile) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("ehsteer_file_test_dir_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  EXPECT_EQ(MessageOf(dir.string(), 100),
            "scenario file = " + dir.string() + ": is a directory, not a regular file");
  EXPECT_EQ(MessageOf((dir / "missing").string(), 100),
            "scenario file = " + (dir / "missing").string() + ": no such file");
}

TEST(ReadRegularFile, RefusesAFileAboveTheLimitAndReadsOneAtIt) {
  const fs::path file = fs::path(::testing::TempDir()) / ("ehsteer_file_test_" + std::to_string(::getpid()) + ".txt");
  std::ofstream(file) << std::string(101, 'x');
  EXPECT_EQ(MessageOf(file.string(), 100),
            "scenario file = " + file.string() + ": is 101 bytes, more than the limit of 100 bytes");
  EXPECT_EQ(ReadRegularFile("f", file.string(), 101), std::string(101, 'x'));
}

}  // namespace
}  // namespace ehsteer
