#include "output.hpp"

#include "ndtslam/io/sequence.hpp"
#include "ndtslam/sim/simulate.hpp"

namespace ndtslam::app {

std::unique_ptr<io::ScanSequence> openScans(const std::string& input, const std::string& topic) {
    if (topic.empty() && sim::isReplayFolder(input)) return sim::openReplay(input);
    return io::openScans(input, topic);
}

}  // namespace ndtslam::app
