#include "output.hpp"

#include <sstream>

#include "ndtslam/io/sequence.hpp"
#include "ndtslam/sim/simulate.hpp"

namespace ndtslam::app {

std::unique_ptr<io::ScanSequence> openScans(const std::string& input, const std::string& topic) {
    if (topic.empty() && sim::isReplayFolder(input)) return sim::openReplay(input);
    return io::openScans(input, topic);
}

std::vector<std::string> splitFields(const std::string& line) {
    std::vector<std::string> out;
    std::stringstream ss(line);
    std::string field;
    while (std::getline(ss, field, ',')) out.push_back(field);
    return out;
}

}  // namespace ndtslam::app
