#pragma once
#include <string>
#include <utility>
#include <vector>

namespace ndtslam::io {

// Writes all files (name, content) into `dir` or none: each goes to a temporary name first,
// then all are renamed. Creates `dir` if needed. Throws Error naming the path on failure.
void writeFilesAtomically(const std::string& dir,
                          const std::vector<std::pair<std::string, std::string>>& files);

// The comma-separated fields of one CSV line (no quoting; empty fields kept, a trailing one
// not).
std::vector<std::string> splitCsvLine(const std::string& line);

}  // namespace ndtslam::io
