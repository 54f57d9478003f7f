#include "rpn/base/files.h"

#include <gtest/gtest.h>

#include "test_util.h"

namespace rpn {
namespace {

TEST(Files, AtomicWriteCreatesParentsAndReplaces) {
  testing::TempDir dir;
  const auto path = dir / "a/b/c.txt";
  ASSERT_TRUE(write_file_atomic(path, "one").ok());
  ASSERT_TRUE(write_file_atomic(path, "two").ok());
  auto text = read_file(path);
  ASSERT_TRUE(text.ok());
  EXPECT_EQ(*text, "two");
  // No temporary file is left behind.
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(path.parent_path())) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 1);
}

TEST(Files, ReadMissingFileIsAnError) {
  auto text = read_file("/nonexistent/rpn/file");
  ASSERT_FALSE(text.ok());
  EXPECT_NE(text.error().message.find("/nonexistent/rpn/file"), std::string::npos);
}

TEST(Files, UnwritableDirectoryIsAnError) {
  auto st = write_file_atomic("/proc/rpn-cannot-write/x", "x");
  EXPECT_FALSE(st.ok());
}

}  // namespace
}  // namespace rpn
