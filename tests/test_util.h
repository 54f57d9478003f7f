#pragma once
// Shared test helpers: a temporary directory owned by the test, and paths to the build.

#include <cstdlib>
#include <filesystem>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>

namespace rpn::testing {

// A fresh directory under the system temp dir, removed when the object dies.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = "rpn-test";
    if (info != nullptr) name += std::string("-") + info->test_suite_name() + "-" + info->name();
    path_ = std::filesystem::temp_directory_path() / (name + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& p) const { return path_ / p; }

 private:
  std::filesystem::path path_;
};

// The build directory (for build/rpn) and the source directory, set by ctest.
inline std::filesystem::path binary_dir() {
  const char* d = std::getenv("RPN_BINARY_DIR");
  return d != nullptr ? d : ".";
}
inline std::filesystem::path source_dir() {
  const char* d = std::getenv("RPN_SOURCE_DIR");
  return d != nullptr ? d : "..";
}

}  // namespace rpn::testing
