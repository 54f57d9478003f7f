#pragma once
// Shared test helpers: a temporary directory owned by the test, paths to the build, and a check
// that a text contains each of several pieces.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <initializer_list>
#include <string>
#include <string_view>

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

// Expects each of `needles` in `text`; a missing one fails naming itself.
inline void expect_contains(const std::string& text,
                            std::initializer_list<std::string_view> needles) {
  for (std::string_view n : needles) EXPECT_NE(text.find(n), std::string::npos) << "missing: " << n;
}

}  // namespace rpn::testing
