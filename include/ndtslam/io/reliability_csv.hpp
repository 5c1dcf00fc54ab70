#pragma once
// reliability.csv, one row per scan of a run: the paper's uncertainty terms (eq 4-7), the 95 %
// radius, the match's statistics and its verdict. One writer and one reader for every user.
#include <string>
#include <vector>

namespace ndtslam::io {

struct ReliabilityRow {
    double t = 0.0;
    double U_delta = 0.0, U_t = 0.0, U_N = 0.0, U = 0.0;  // eq 4-7
    double reliability_m = 0.0;                           // eq 10's C_p sqrt(U)
    double radius95_m = 0.0;                              // 95 % horizontal radius (0: none)
    int iterations = 0;
    bool converged = false;
    double nvtl = 0.0, matched_fraction = 0.0;
    double points = 0.0;
    int degenerate = 0;  // 0 well constrained, 1 weak direction(s), 2 skipped (too few points)
    double ratio_t = 1.0, ratio_r = 1.0;
    double distance_m = 0.0;  // travelled up to the scan
    double moving_objects = 0.0, moving_mean = 0.0;
    bool reliable = true;
    double inlier_fraction = 0.0, median_residual_m = 0.0;
    bool keyframe = false;  // a node of the pose graph (its scan is in the map)
};

// The header's columns in order (the names of ReliabilityRow's fields).
const std::vector<std::string>& reliabilityColumns();
// 1-based position of a column (for gnuplot's `using`); throws for an unknown name.
int reliabilityColumn(const std::string& name);

// The whole file: header and rows.
std::string formatReliabilityCsv(const std::vector<ReliabilityRow>& rows);

// Reads a reliability file. Columns are found by name; a column missing from the header keeps
// the field's default and is listed in `missing`. A file without a header, or with the header
// "t,radius_m", is a two-column list of times and radii (reliability_m). Times must increase
// strictly. Throws Error naming the file and line.
std::vector<ReliabilityRow> readReliabilityCsv(const std::string& path,
                                               std::vector<std::string>* missing = nullptr);

}  // namespace ndtslam::io
