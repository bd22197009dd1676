#include "reodesic/io/atomic_file.h"

#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>

#include <fmt/core.h>

#include "reodesic/core/errors.h"

namespace reodesic {
namespace {

namespace fs = std::filesystem;

class AtomicFile : public ::testing::Test {
 protected:
  void SetUp() override {
    std::random_device rd;
    dir_ = fs::temp_directory_path() / fmt::format("reodesic-atomic-test-{:x}{:x}", rd(), rd());
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  static std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }
  long files_in_dir() const { return std::distance(fs::directory_iterator(dir_), fs::directory_iterator{}); }
  fs::path dir_;
};

TEST_F(AtomicFile, WritesTheContent) {
  write_file_atomically(dir_ / "a.txt", [](std::ostream& os) { os << "hello\nworld\n"; });
  EXPECT_EQ(slurp(dir_ / "a.txt"), "hello\nworld\n");
  EXPECT_EQ(files_in_dir(), 1);
}

TEST_F(AtomicFile, BinaryModeKeepsEveryByte) {
  std::string bytes;
  for (int i = 0; i < 256; ++i) bytes.push_back(static_cast<char>(i));
  bytes += "\r\n\n\r";
  write_file_atomically(dir_ / "a.bin", [&](std::ostream& os) { os.write(bytes.data(), static_cast<std::streamsize>(bytes.size())); },
                        true);
  EXPECT_EQ(slurp(dir_ / "a.bin"), bytes);
}

TEST_F(AtomicFile, ReplacesAnExistingFile) {
  { std::ofstream(dir_ / "a.txt") << "a much longer old content that must disappear entirely"; }
  write_file_atomically(dir_ / "a.txt", [](std::ostream& os) { os << "new"; });
  EXPECT_EQ(slurp(dir_ / "a.txt"), "new");
  EXPECT_EQ(files_in_dir(), 1);
}

TEST_F(AtomicFile, FailureInTheWriterLeavesTheOldFileAndNoTemporary) {
  { std::ofstream(dir_ / "a.txt") << "old"; }
  EXPECT_THROW(write_file_atomically(dir_ / "a.txt",
                                     [](std::ostream& os) {
                                       os << "half of the new content";
                                       throw std::runtime_error("disk on fire");
                                     }),
               IOError);
  EXPECT_EQ(slurp(dir_ / "a.txt"), "old");
  EXPECT_EQ(files_in_dir(), 1);
}

TEST_F(AtomicFile, FailureLeavesNoFileWhenThereWasNone) {
  try {
    write_file_atomically(dir_ / "b.txt", [](std::ostream& os) {
      os << "partial";
      throw std::runtime_error("boom");
    });
    FAIL() << "no exception";
  } catch (const IOError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find((dir_ / "b.txt").string()), std::string::npos) << what;
    EXPECT_NE(what.find("boom"), std::string::npos) << what;
  }
  EXPECT_FALSE(fs::exists(dir_ / "b.txt"));
  EXPECT_EQ(files_in_dir(), 0);
}

TEST_F(AtomicFile, RethrowsLibraryErrorsUnchanged) {
  EXPECT_THROW(write_file_atomically(dir_ / "c.txt", [](std::ostream&) { throw InvalidInputError("bad map"); }),
               InvalidInputError);
  EXPECT_EQ(files_in_dir(), 0);
}

TEST_F(AtomicFile, MissingFolderIsAnIOErrorNamingThePath) {
  const fs::path target = dir_ / "no" / "such" / "folder" / "x.txt";
  try {
    write_file_atomically(target, [](std::ostream& os) { os << "x"; });
    FAIL() << "no exception";
  } catch (const IOError& e) {
    EXPECT_NE(std::string(e.what()).find(target.string()), std::string::npos) << e.what();
  }
}

TEST_F(AtomicFile, TargetThatIsAFolderIsAnIOError) {
  fs::create_directories(dir_ / "d");
  { std::ofstream(dir_ / "d" / "keep") << "k"; }
  EXPECT_THROW(write_file_atomically(dir_ / "d", [](std::ostream& os) { os << "x"; }), IOError);
  EXPECT_TRUE(fs::is_directory(dir_ / "d"));
  EXPECT_EQ(files_in_dir(), 1);
}

}  // namespace
}  // namespace reodesic
