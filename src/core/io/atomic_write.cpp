#include "laam_correction/io/atomic_write.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "laam_correction/io/cloud_io.hpp"

namespace laam {
namespace {

std::string tempName(const std::string& path) { return path + ".tmp." + std::to_string(::getpid()); }

// rename() alone is atomic but not durable: after a power loss the new name may point at a file
// whose data never reached the disk. fsync the file before the rename, the folder after it.
bool fsyncPath(const std::string& path, bool directory) {
  const int fd = ::open(path.c_str(), (directory ? O_RDONLY | O_DIRECTORY : O_WRONLY) | O_CLOEXEC);
  if (fd < 0) return false;
  int r;
  do r = ::fsync(fd);
  while (r != 0 && errno == EINTR);
  ::close(fd);
  return r == 0;
}

std::string folderOf(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

// Renames every finished temporary into place, each fsync'ed first, then each folder.
void commit(const std::vector<std::string>& tmps, const std::vector<std::string>& paths,
            const std::function<void()>& cleanup) {
  for (std::size_t i = 0; i < tmps.size(); ++i)
    if (!fsyncPath(tmps[i], false)) {
      cleanup();
      throw IoError("cannot flush to disk " + paths[i] + ": " + std::strerror(errno));
    }
  for (std::size_t i = 0; i < tmps.size(); ++i)
    if (std::rename(tmps[i].c_str(), paths[i].c_str()) != 0) {
      cleanup();
      throw IoError("cannot move the finished file to " + paths[i]);
    }
  for (const auto& path : paths)
    if (!fsyncPath(folderOf(path), true)) throw IoError("cannot flush the folder of " + path + " to disk");
}

// Writes every file under a temporary name and renames them all once every one is complete; on
// any failure the temporaries are removed. A file that cannot be opened is "cannot write <path>";
// one that fails while being written is write_failed + path (the single- and the many-file
// versions have always worded that case differently).
void writeAtomically(const std::vector<std::pair<std::string, std::string>>& files, const std::string& write_failed) {
  std::vector<std::string> tmps, paths;
  auto cleanup = [&] {
    for (const auto& t : tmps) std::remove(t.c_str());
  };
  for (const auto& [path, contents] : files) {
    const std::string tmp = tempName(path);
    tmps.push_back(tmp);
    paths.push_back(path);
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
  commit(tmps, paths, cleanup);
}

}  // namespace

void writeFileAtomically(const std::string& path, const std::string& contents) {
  writeAtomically({{path, contents}}, "write failed for ");
}

void writeFilesAtomically(const std::vector<std::pair<std::string, std::string>>& files) {
  writeAtomically(files, "cannot write ");
}

void writeFileAtomicallyWith(const std::string& path, const std::function<void(const std::string&)>& write) {
  const std::string tmp = tempName(path);
  auto cleanup = [&] { std::remove(tmp.c_str()); };
  try {
    write(tmp);
  } catch (...) {
    cleanup();
    throw;
  }
  commit({tmp}, {path}, cleanup);
}

}  // namespace laam
