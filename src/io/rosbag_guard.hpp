#pragma once
// What the bag reader and writer share: ROS and boost exceptions as one Error naming the bag.
#include <new>
#include <stdexcept>
#include <string>

#include "ndtslam/core/error.hpp"

namespace ndtslam::io::detail {

// Runs f, turning ROS and boost exceptions into one Error naming the bag.
template <typename F>
auto guarded(const std::string& path, F&& f) -> decltype(f()) {
    try {
        return f();
    } catch (const Error&) {
        throw;
    } catch (const std::bad_alloc&) {
        throw Error(path, "not a readable ROS bag (a record declares an impossible size)");
    } catch (const std::exception& e) {
        std::string w = e.what();
        if (w.empty()) w = "unreadable";
        throw Error(path, "not a readable ROS bag: " + w);
    }
}

}  // namespace ndtslam::io::detail
