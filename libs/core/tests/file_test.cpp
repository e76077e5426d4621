// Atomic writes: a failed or abandoned AtomicFile leaves no file and never clobbers an
// existing one; commit replaces. Also read_file limits and the path helpers.
#include "cgpipe/core/file.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "cgpipe/core/error.hpp"

namespace cgpipe {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const char* out = std::getenv("CGPIPE_TEST_OUT");
  fs::path dir = fs::path(out ? out : fs::temp_directory_path().string()) / "core_file_test" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

int entries(const fs::path& dir) {
  int n = 0;
  for (auto it = fs::directory_iterator(dir); it != fs::directory_iterator(); ++it) ++n;
  return n;
}

TEST(File, WriteAndReadBack) {
  fs::path dir = scratch("roundtrip");
  std::string path = (dir / "a.bin").string();
  std::string data("hello\0world", 11);
  write_file_atomic(path, data);
  EXPECT_EQ(read_file(path), data);
  EXPECT_EQ(entries(dir), 1);  // no temporary left behind
  const uint8_t bytes[] = {1, 2, 3};
  write_file_atomic(path, std::span<const uint8_t>(bytes));
  EXPECT_EQ(read_file(path), std::string("\1\2\3"));
}

TEST(File, AbandonedAtomicFileLeavesNoFile) {
  fs::path dir = scratch("abandon");
  std::string path = (dir / "out.png").string();
  {
    AtomicFile f(path);
    f.write("partial");
    EXPECT_FALSE(fs::exists(path));  // nothing visible before commit
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_EQ(entries(dir), 0);
}

TEST(File, AbandonedAtomicFileDoesNotClobber) {
  fs::path dir = scratch("clobber");
  std::string path = (dir / "out.txt").string();
  write_file_atomic(path, std::string_view("original"));
  try {
    AtomicFile f(path);
    f.write("new but failing");
    throw Error("the work failed");  // e.g. an encoder error before commit
  } catch (const Error&) {
  }
  EXPECT_EQ(read_file(path), "original");
  EXPECT_EQ(entries(dir), 1);
}

TEST(File, CommitReplaces) {
  fs::path dir = scratch("replace");
  std::string path = (dir / "out.txt").string();
  write_file_atomic(path, std::string_view("original"));
  {
    AtomicFile f(path);
    f.write("re");
    f.write("placed");
    EXPECT_EQ(read_file(path), "original");
    f.commit();
  }
  EXPECT_EQ(read_file(path), "replaced");
  EXPECT_EQ(entries(dir), 1);
}

TEST(File, FailuresThrowWithThePath) {
  fs::path dir = scratch("fail");
  std::string missing_dir = (dir / "no" / "such" / "x.png").string();
  try {
    write_file_atomic(missing_dir, std::string_view("x"));
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.file(), missing_dir);
  }
  // Committing over a directory fails, and leaves neither the temporary nor a change.
  fs::create_directories(dir / "target");
  fs::create_directories(dir / "target" / "keep");
  {
    AtomicFile f((dir / "target").string());
    f.write("x");
    EXPECT_THROW(f.commit(), Error);
  }
  EXPECT_TRUE(fs::is_directory(dir / "target" / "keep"));
  EXPECT_EQ(entries(dir), 1);
  EXPECT_THROW(read_file((dir / "nothing").string()), Error);
  EXPECT_THROW(read_file(dir.string()), Error);  // a directory
  // The size limit.
  std::string big = (dir / "big").string();
  write_file_atomic(big, std::string(1000, 'x'));
  EXPECT_EQ(read_file(big, 1000).size(), 1000u);
  EXPECT_THROW(read_file(big, 999), Error);
}

TEST(File, PathHelpers) {
  EXPECT_EQ(file_extension("a/b/scene.JSON"), "json");
  EXPECT_EQ(file_extension("a.d/noext"), "");
  EXPECT_EQ(file_extension("x.tar.gz"), "gz");
  EXPECT_EQ(parent_directory("a/b/c.obj"), "a/b/");
  EXPECT_EQ(parent_directory("c.obj"), "");
  EXPECT_EQ(resolve_relative("scenes/s.json", "tex/a.png"), "scenes/tex/a.png");
  EXPECT_EQ(resolve_relative("scenes/s.json", "/abs/a.png"), "/abs/a.png");
  EXPECT_EQ(resolve_relative("s.json", "a.png"), "a.png");
}

}  // namespace
}  // namespace cgpipe
