// Output files: written whole or not at all, temporaries of dead writers cleaned up, and output
// locations checked before any work.
#include "common/atomic_file.hpp"

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include "common/input_error.hpp"
#include "tests/input_error_support.hpp"
#include "tests/scratch_folder_support.hpp"

namespace etdmpc {
namespace {

namespace fs = std::filesystem;
using test_support::error_of;

class AtomicFileTest : public test_support::ScratchFolderTest {
 protected:
  AtomicFileTest() : ScratchFolderTest("atomic") {}
  /// The pid of a process that has exited (and been reaped): certainly not running.
  static pid_t dead_pid() {
    const pid_t child = ::fork();
    if (child == 0) ::_exit(0);
    int status = 0;
    ::waitpid(child, &status, 0);
    return child;
  }
};

TEST_F(AtomicFileTest, WritesTheFileAndRemovesOnlyTheTemporariesOfDeadWriters) {
  const std::string out = file("record.json");
  const std::string dead = out + ".tmp." + std::to_string(dead_pid());
  const std::string alive = out + ".tmp." + std::to_string(::getppid());  // our parent runs
  const std::string other = file("other.json.tmp." + std::to_string(dead_pid()));
  for (const auto& f : {dead, alive, other}) std::ofstream(f) << "partial";
  write_file_atomically(out, "{}\n");
  EXPECT_EQ(contents(out), "{}\n");
  EXPECT_FALSE(fs::exists(dead)) << "a dead writer's temporary is left behind";
  EXPECT_TRUE(fs::exists(alive)) << "a running writer's temporary was removed";
  EXPECT_TRUE(fs::exists(other)) << "another file's temporary was removed";
  EXPECT_EQ(remove_stale_temporaries(out), 0);
  EXPECT_EQ(remove_stale_temporaries(file("other.json")), 1);
}

TEST_F(AtomicFileTest, OutputLocationsAreCheckedBeforeAnyWork) {
  std::ofstream(file("plain")) << "x";
  fs::create_directories(file("folder"));
  EXPECT_NO_THROW(check_output_file(file("new.json"), "--out"));
  EXPECT_NO_THROW(check_output_file(file("plain"), "--out"));              // replaced, later
  EXPECT_NO_THROW(check_output_file(file("sub/deeper/x.json"), "--out"));  // folders created
  EXPECT_FALSE(fs::exists(file("sub"))) << "a check must not create anything";
  EXPECT_EQ(error_of([&] { check_output_file(file("folder"), "--out"); }).reason(),
            file("folder") + " is a folder; expected a file name");
  const InputError under_file = error_of([&] { check_output_file(file("plain/x.json"), "--out"); });
  EXPECT_EQ(under_file.path(), "--out");
  EXPECT_EQ(under_file.reason(), file("plain") + " is a file, so " + file("plain") +
                                     " cannot be a folder; give another location");
  EXPECT_EQ(error_of([&] { check_output_file("/dev/null", "--csv"); }).reason(),
            "/dev/null is not a regular file (a device, pipe or socket); expected a file name");
  EXPECT_EQ(error_of([&] { check_output_file("", "--out"); }).reason(),
            "empty; expected a file name");

  EXPECT_NO_THROW(check_output_folder(file("folder"), "--figures"));
  EXPECT_NO_THROW(check_output_folder(file("new/folder"), "--figures"));
  EXPECT_EQ(error_of([&] { check_output_folder(file("plain"), "--out"); }).reason(),
            file("plain") + " is a file; expected a folder");
  // Nothing is left behind by the probes.
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir_)) ++entries;
  EXPECT_EQ(entries, 2u);
}

TEST_F(AtomicFileTest, AFolderThatTakesNoFilesIsRefused) {
  if (::geteuid() == 0) {
    // Root may write anywhere; a read-only bind is the only refusal root sees, and the test
    // cannot make one. The probe (a file created and removed) is what catches it.
    GTEST_SKIP() << "running as root: permissions do not refuse";
  }
  fs::create_directories(file("locked"));
  fs::permissions(file("locked"), fs::perms::owner_read | fs::perms::owner_exec);
  const InputError e = error_of([&] { check_output_file(file("locked/x.json"), "--out"); });
  fs::permissions(file("locked"), fs::perms::owner_all);
  EXPECT_EQ(e.reason().rfind("cannot write in " + file("locked") + ": ", 0), 0u) << e.reason();
}

}  // namespace
}  // namespace etdmpc
