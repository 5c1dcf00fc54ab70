#pragma once
// `ndtslam batch`: the manifest of drives, each drive's identity, and the fleet's tables.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace ndtslam::app {

// One drive of the manifest, paths made absolute (relative ones are relative to the manifest).
struct Entry {
    int index = 0;
    std::string name, input, topic;
    long start = -1, count = -1;
    std::string gt, gt_format, gt_topic, gt_columns, gt_calib, gt_times, align;
    std::string buildings, ground_field, skyplot_trajectory, origin;
    std::string mode, config_yaml;  // config overrides as YAML text ("" = none)
    std::string canonical;          // the entry as given, for the hash
};

// Every entry, checked (fields, paths, the run config) before any work: Error naming the
// manifest, the entry and the field.
std::vector<Entry> readManifest(const std::string& path);

// A hash of the entry, its inputs' names, sizes and times, and the program's build: a drive
// is redone when any of them changes.
std::string entryHash(const Entry& e, const std::string& build);

// DIR/batch.json and DIR/batch.md from the finished entries (the paper's table per drive,
// means by urbanization and traffic class, failures); returns batch.json.
nlohmann::ordered_json aggregate(const std::vector<Entry>& entries, const std::string& out,
                                 const std::string& manifest);

}  // namespace ndtslam::app
