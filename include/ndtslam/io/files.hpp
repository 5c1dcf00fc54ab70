#pragma once
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace ndtslam::io {

// Writes all files (name, content) into `dir` or none: each goes to a temporary name first,
// then all are renamed. Creates `dir` if needed. Throws Error naming the path on failure.
void writeFilesAtomically(const std::string& dir,
                          const std::vector<std::pair<std::string, std::string>>& files);

// One file at `path` the same way (its folder created if needed); Error when `path` names a
// folder.
void writeFileAtomically(const std::string& path, const std::string& content);

// The comma-separated fields of one CSV line (no quoting; empty fields kept, a trailing one
// not).
std::vector<std::string> splitCsvLine(const std::string& line);

// Named columns of a CSV file with a header line, each value a finite number; `optional`
// columns may be missing (left out of the result). Throws Error naming the file, and the line
// for a short row or a value that is not a finite number.
std::map<std::string, std::vector<double>> readCsvColumns(const std::string& path,
                                                          const std::vector<std::string>& names,
                                                          const std::vector<std::string>& optional = {});

}  // namespace ndtslam::io
