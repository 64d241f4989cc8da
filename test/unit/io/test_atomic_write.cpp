// Atomic output files: complete or absent, never partial, and the error texts callers print.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "laam_correction/io/atomic_write.hpp"
#include "laam_correction/io/cloud_io.hpp"

using namespace laam;
namespace fs = std::filesystem;

namespace {
std::string freshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("laam_atomic_write_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}
std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const IoError& e) {
    return e.what();
  }
  return "(no IoError)";
}
bool noTemporaries(const std::string& dir) {
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().string().find(".tmp.") != std::string::npos) return false;
  return true;
}
}  // namespace

TEST(AtomicWrite, OneFileReplacesTheOldOne) {
  const std::string d = freshDir("one");
  writeFileAtomically(d + "/a.txt", "old");
  writeFileAtomically(d + "/a.txt", std::string("new\0bytes", 9));
  EXPECT_EQ(slurp(d + "/a.txt"), std::string("new\0bytes", 9));
  EXPECT_TRUE(noTemporaries(d));
}

TEST(AtomicWrite, ErrorTextsNameThePath) {
  const std::string d = freshDir("errors");
  EXPECT_EQ(errorOf([&] { writeFileAtomically(d + "/missing/x.json", "{}"); }),
            "cannot write " + d + "/missing/x.json");
  EXPECT_EQ(errorOf([&] {
              writeFilesAtomically({{d + "/a.txt", "1"}, {d + "/missing/b.txt", "2"}});
            }),
            "cannot write " + d + "/missing/b.txt");
  // A directory in the way: written, but cannot be renamed into place.
  fs::create_directories(d + "/dir");
  EXPECT_EQ(errorOf([&] { writeFileAtomically(d + "/dir", "x"); }), "cannot move the finished file to " + d + "/dir");
  EXPECT_EQ(errorOf([&] {
              writeFilesAtomically({{d + "/b.txt", "1"}, {d + "/dir", "2"}});
            }),
            "cannot move the finished file to " + d + "/dir");
  EXPECT_FALSE(fs::exists(d + "/a.txt"));
  EXPECT_TRUE(fs::is_directory(d + "/dir"));
  EXPECT_TRUE(noTemporaries(d));
}

TEST(AtomicWrite, AWriterGivenATemporaryPath) {
  const std::string d = freshDir("with");
  std::string seen;
  writeFileAtomicallyWith(d + "/scan.pcd", [&](const std::string& tmp) {
    seen = tmp;
    EXPECT_FALSE(fs::exists(d + "/scan.pcd"));  // nothing under the final name while writing
    std::ofstream(tmp) << "points";
  });
  EXPECT_NE(seen, d + "/scan.pcd");
  EXPECT_EQ(seen.rfind(d + "/scan.pcd.tmp.", 0), 0u);
  EXPECT_EQ(slurp(d + "/scan.pcd"), "points");
  EXPECT_TRUE(noTemporaries(d));
  // A writer that fails half-way: the old file stays, the temporary goes, the error passes on.
  EXPECT_THROW(writeFileAtomicallyWith(d + "/scan.pcd",
                                       [&](const std::string& tmp) {
                                         std::ofstream(tmp) << "half";
                                         throw std::runtime_error("disk full");
                                       }),
               std::runtime_error);
  EXPECT_EQ(slurp(d + "/scan.pcd"), "points");
  EXPECT_TRUE(noTemporaries(d));
  // A writer that wrote nothing: there is nothing to flush, an IoError names the path.
  EXPECT_EQ(errorOf([&] {
              writeFileAtomicallyWith(d + "/none.pcd", [](const std::string&) {});
            }).rfind("cannot flush to disk " + d + "/none.pcd", 0),
            0u);
}
