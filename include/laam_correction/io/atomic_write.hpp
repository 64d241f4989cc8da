// Writing output files so that a failure never leaves a partial one: each file is written under a
// temporary name next to it (<path>.tmp.<pid>) and renamed into place only when complete.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace laam {

/// Writes atomically (temporary file, then rename) so that a failure never leaves a partial file;
/// throws IoError ("cannot write", "write failed for" or "cannot move the finished file to" + path).
void writeFileAtomically(const std::string& path, const std::string& contents);

/// Writes every (path, contents) to a temporary name first and renames them only when all were
/// written, so an error leaves none of them (throws IoError with the path).
void writeFilesAtomically(const std::vector<std::pair<std::string, std::string>>& files);

}  // namespace laam
