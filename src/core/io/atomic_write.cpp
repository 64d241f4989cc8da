#include "laam_correction/io/atomic_write.hpp"

#include <unistd.h>

#include <cstdio>
#include <fstream>

#include "laam_correction/io/cloud_io.hpp"

namespace laam {
namespace {

// Writes every file under a temporary name and renames them all once every one is complete; on
// any failure the temporaries are removed. A file that cannot be opened is "cannot write <path>";
// one that fails while being written is write_failed + path (the single- and the many-file
// versions have always worded that case differently).
void writeAtomically(const std::vector<std::pair<std::string, std::string>>& files, const std::string& write_failed) {
  std::vector<std::string> tmps;
  auto cleanup = [&] {
    for (const auto& t : tmps) std::remove(t.c_str());
  };
  for (const auto& [path, contents] : files) {
    const std::string tmp = path + ".tmp." + std::to_string(::getpid());
    tmps.push_back(tmp);
    std::ofstream out(tmp, std::ios::binary);
    if (!out) {
      cleanup();
      throw IoError("cannot write " + path);
    }
    out << contents;
    out.flush();
    if (!out) {
      cleanup();
      throw IoError(write_failed + path);
    }
  }
  for (std::size_t i = 0; i < files.size(); ++i)
    if (std::rename(tmps[i].c_str(), files[i].first.c_str()) != 0) {
      cleanup();
      throw IoError("cannot move the finished file to " + files[i].first);
    }
}

}  // namespace

void writeFileAtomically(const std::string& path, const std::string& contents) {
  writeAtomically({{path, contents}}, "write failed for ");
}

void writeFilesAtomically(const std::vector<std::pair<std::string, std::string>>& files) {
  writeAtomically(files, "cannot write ");
}

}  // namespace laam
