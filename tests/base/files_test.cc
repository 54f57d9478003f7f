#include "rpn/base/files.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>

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

TEST(Files, ReadingADirectoryOrDeviceIsAnError) {
  testing::TempDir dir;
  auto d = read_file(dir.path());
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().message.find("is a directory"), std::string::npos) << d.error().message;
  ASSERT_EQ(mkfifo((dir / "fifo").c_str(), 0600), 0);
  auto f = read_file(dir / "fifo");  // would block forever if opened
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.error().message.find("a FIFO"), std::string::npos) << f.error().message;
}

TEST(Files, UnwritableDirectoryIsAnError) {
  auto st = write_file_atomic("/proc/rpn-cannot-write/x", "x");
  EXPECT_FALSE(st.ok());
}

namespace fs = std::filesystem;

void touch(const fs::path& p, const std::string& text = "x") { std::ofstream(p) << text; }

// The pid of a process that has exited (and was reaped).
long dead_pid() {
  const pid_t child = fork();
  if (child == 0) _exit(0);
  int status = 0;
  waitpid(child, &status, 0);
  return child;
}

TEST(Files, ParseTempName) {
  auto t = parse_temp_name(".best.pt.tmp.1234");
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(t->target, "best.pt");
  EXPECT_EQ(t->pid, 1234);
  EXPECT_FALSE(parse_temp_name("best.pt").has_value());
  EXPECT_FALSE(parse_temp_name(".best.pt.tmp.").has_value());
  EXPECT_FALSE(parse_temp_name(".best.pt.tmp.12a").has_value());
  EXPECT_FALSE(parse_temp_name("x.tmp.12").has_value());
  EXPECT_EQ(temp_path_for("dir/a.h5").filename().string(), ".a.h5.tmp." + std::to_string(getpid()));
}

TEST(Files, StaleTemporariesOfDeadProcessesAreRemoved) {
  testing::TempDir dir;
  const auto target = dir / "out.h5";
  const auto dead = dir / (".out.h5.tmp." + std::to_string(dead_pid()));
  const auto live = dir / (".out.h5.tmp." + std::to_string(getppid()));
  const auto other = dir / (".other.h5.tmp." + std::to_string(dead_pid()));
  for (const auto& p : {dead, live, other}) touch(p);
  ASSERT_TRUE(write_file_atomic(target, "data").ok());
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_TRUE(fs::exists(live));   // its process still runs
  EXPECT_TRUE(fs::exists(other));  // another target's
}

TEST(Files, OutputsThatAreNotRegularFilesAreNeverReplaced) {
  testing::TempDir dir;
  const auto fifo = dir / "fifo";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  for (bool force : {false, true}) {
    auto st = check_output_file(fifo, force);
    ASSERT_FALSE(st.ok());
    EXPECT_NE(st.error().message.find("a FIFO"), std::string::npos) << st.error().message;
    auto dev = check_output_file("/dev/null", force);
    ASSERT_FALSE(dev.ok());
    EXPECT_NE(dev.error().message.find("character device"), std::string::npos);
    EXPECT_FALSE(check_output_file(dir.path(), force).ok());
  }
  // The atomic writer refuses too, and leaves no temporary behind.
  EXPECT_FALSE(write_file_atomic(fifo, "x").ok());
  EXPECT_TRUE(fs::is_fifo(fifo));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
  // Regular files: refused without force only.
  touch(dir / "f");
  EXPECT_FALSE(check_output_file(dir / "f", false).ok());
  EXPECT_TRUE(check_output_file(dir / "f", true).ok());
  EXPECT_TRUE(check_output_file(dir / "new", false).ok());
}

TEST(Files, ClearOwnedDirectoryRemovesOnlyOwnFiles) {
  testing::TempDir dir;
  const auto run = dir / "run";
  fs::create_directories(run);
  auto owned = [](std::string_view name) { return name == "best.pt" || name == "log.txt"; };
  touch(run / "best.pt");
  touch(run / ".log.txt.tmp.99");
  // A foreign file: nothing is removed.
  touch(run / "data.h5");
  auto st = clear_owned_directory(run, owned);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("data.h5"), std::string::npos) << st.error().message;
  EXPECT_TRUE(fs::exists(run / "best.pt"));
  EXPECT_TRUE(fs::exists(run / "data.h5"));
  // A subdirectory, even with an owned name, is refused.
  fs::remove(run / "data.h5");
  fs::create_directories(run / "log.txt");
  EXPECT_FALSE(clear_owned_directory(run, owned).ok());
  EXPECT_TRUE(fs::exists(run / "best.pt"));
  fs::remove(run / "log.txt");
  // Only owned files and their temporaries: all removed, the directory stays.
  ASSERT_TRUE(clear_owned_directory(run, owned).ok());
  EXPECT_TRUE(fs::is_directory(run));
  EXPECT_TRUE(fs::is_empty(run));
  // Missing is fine; a file is not a directory.
  EXPECT_TRUE(clear_owned_directory(dir / "missing", owned).ok());
  touch(dir / "plain");
  EXPECT_FALSE(clear_owned_directory(dir / "plain", owned).ok());
  EXPECT_TRUE(fs::exists(dir / "plain"));
}

TEST(Files, DirectoryLockRefusesASecondOwnerUntilReleased) {
  testing::TempDir dir;
  {
    auto first = DirectoryLock::acquire(dir.path(), "rpn reproduce");
    ASSERT_TRUE(first.ok()) << first.error().message;
    auto second = DirectoryLock::acquire(dir.path(), "rpn reproduce");
    ASSERT_FALSE(second.ok());
    const std::string msg = second.error().message;
    EXPECT_NE(msg.find("in use by another rpn reproduce (pid " + std::to_string(getpid()) + ")"),
              std::string::npos)
        << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
  // Released with its owner; the lock file stays and is reused.
  EXPECT_TRUE(std::filesystem::exists(dir / ".rpn.lock"));
  EXPECT_TRUE(DirectoryLock::acquire(dir.path(), "rpn reproduce").ok());
  // A process that dies holding it (kill -9 is the same for the kernel) releases it too.
  const pid_t child = fork();
  if (child == 0) {
    auto held = DirectoryLock::acquire(dir.path(), "rpn reproduce");
    _exit(held.ok() ? 0 : 1);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_TRUE(DirectoryLock::acquire(dir.path(), "rpn reproduce").ok());
  // A directory that cannot hold the file is an error naming it.
  auto missing = DirectoryLock::acquire(dir / "no/such/dir", "rpn reproduce");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find(".rpn.lock"), std::string::npos);
}

}  // namespace
}  // namespace rpn
