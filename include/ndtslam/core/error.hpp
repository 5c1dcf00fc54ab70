#pragma once
#include <stdexcept>
#include <string>

namespace ndtslam {

// The one exception type of the library. `where` names the file (or option) at fault,
// `what()` is the full one-line message "where: problem" that the CLI prints.
class Error : public std::runtime_error {
public:
    Error(const std::string& where, const std::string& problem)
        : std::runtime_error(where.empty() ? problem : where + ": " + problem),
          where_(where),
          problem_(problem) {}
    const std::string& where() const { return where_; }
    const std::string& problem() const { return problem_; }

private:
    std::string where_;
    std::string problem_;
};

}  // namespace ndtslam
