#pragma once
// For tests that write files: a fixture with an empty folder of its own under GoogleTest's
// TempDir (named by a tag and the process id, so parallel ctest processes never share one),
// removed after each test.
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <utility>

#include <gtest/gtest.h>
#include <unistd.h>

namespace etdmpc::test_support {

class ScratchFolderTest : public ::testing::Test {
 protected:
  explicit ScratchFolderTest(std::string tag) : tag_(std::move(tag)) {}
  void SetUp() override {
    dir_ = std::filesystem::path(::testing::TempDir()) /
           ("etdmpc-" + tag_ + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  /// A path inside the folder.
  std::string file(const std::string& name) const { return (dir_ / name).string(); }
  /// A file's bytes ("" when it cannot be read).
  static std::string contents(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }

  std::filesystem::path dir_;

 private:
  std::string tag_;
};

}  // namespace etdmpc::test_support
