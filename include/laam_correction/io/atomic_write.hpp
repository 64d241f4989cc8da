// Writing output files so that a failure never leaves a partial one: each file is written under a
// temporary name next to it (<path>.tmp.<pid>) and renamed into place only when complete. The
// temporary is fsync'ed before the rename and the folder after it, so a power loss right after a
// write leaves the old file or the new one, complete, never an empty or partial one.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace laam {

/// Writes atomically (temporary file, then rename) so that a failure never leaves a partial file;
/// throws IoError ("cannot write", "write failed for", "cannot flush to disk" or "cannot move the
/// finished file to" + path).
void writeFileAtomically(const std::string& path, const std::string& contents);

/// Writes every (path, contents) to a temporary name first and renames them only when all were
/// written, so an error leaves none of them (throws IoError with the path).
void writeFilesAtomically(const std::vector<std::pair<std::string, std::string>>& files);

/// The same for a writer that can only write to a path (PCL, the STL writer): `write` is called
/// with the temporary's path and throws on failure (the temporary is then removed and the
/// exception passed on); the finished temporary is fsync'ed and renamed to `path`.
void writeFileAtomicallyWith(const std::string& path, const std::function<void(const std::string& tmp_path)>& write);

}  // namespace laam
