#include "ndtslam/io/reliability_csv.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "ndtslam/core/error.hpp"
#include "ndtslam/io/files.hpp"

namespace ndtslam::io {

namespace {

// A column: its name and how a row's field reads and writes as a number.
struct Column {
    const char* name;
    double (*get)(const ReliabilityRow&);
    void (*set)(ReliabilityRow&, double);
};

// A column named as the field it reads and writes.
// clang-format off
#define NDTSLAM_COLUMN(field, type)                                        \
    Column{#field, [](const ReliabilityRow& r) { return double(r.field); }, \
           [](ReliabilityRow& r, double v) { r.field = static_cast<type>(v); }}
// clang-format on

const std::vector<Column>& columns() {
    static const std::vector<Column> c = {NDTSLAM_COLUMN(t, double),
                                          NDTSLAM_COLUMN(U_delta, double),
                                          NDTSLAM_COLUMN(U_t, double),
                                          NDTSLAM_COLUMN(U_N, double),
                                          NDTSLAM_COLUMN(U, double),
                                          NDTSLAM_COLUMN(reliability_m, double),
                                          NDTSLAM_COLUMN(radius95_m, double),
                                          NDTSLAM_COLUMN(iterations, int),
                                          NDTSLAM_COLUMN(converged, bool),
                                          NDTSLAM_COLUMN(nvtl, double),
                                          NDTSLAM_COLUMN(matched_fraction, double),
                                          NDTSLAM_COLUMN(points, double),
                                          NDTSLAM_COLUMN(degenerate, int),
                                          NDTSLAM_COLUMN(ratio_t, double),
                                          NDTSLAM_COLUMN(ratio_r, double),
                                          NDTSLAM_COLUMN(distance_m, double),
                                          NDTSLAM_COLUMN(moving_objects, double),
                                          NDTSLAM_COLUMN(moving_mean, double),
                                          NDTSLAM_COLUMN(reliable, bool),
                                          NDTSLAM_COLUMN(inlier_fraction, double),
                                          NDTSLAM_COLUMN(median_residual_m, double),
                                          NDTSLAM_COLUMN(keyframe, bool)};
    return c;
}
#undef NDTSLAM_COLUMN

bool number(const std::string& s, double& out) {
    char* end = nullptr;
    out = std::strtod(s.c_str(), &end);
    return end != s.c_str() && std::isfinite(out);
}

// Column index in `header` of each of columns() (-1: absent).
std::vector<int> lookUp(const std::vector<std::string>& header, std::vector<std::string>* missing) {
    std::vector<int> at(columns().size(), -1);
    for (std::size_t c = 0; c < columns().size(); ++c) {
        for (std::size_t h = 0; h < header.size(); ++h)
            if (header[h] == columns()[c].name) at[c] = int(h);
        if (at[c] < 0 && missing) missing->push_back(columns()[c].name);
    }
    return at;
}

}  // namespace

const std::vector<std::string>& reliabilityColumns() {
    static const std::vector<std::string> names = [] {
        std::vector<std::string> n;
        for (const Column& c : columns()) n.push_back(c.name);
        return n;
    }();
    return names;
}

int reliabilityColumn(const std::string& name) {
    const auto& n = reliabilityColumns();
    for (std::size_t i = 0; i < n.size(); ++i)
        if (n[i] == name) return int(i) + 1;
    throw Error("reliability.csv", "has no column '" + name + "'");
}

std::string formatReliabilityCsv(const std::vector<ReliabilityRow>& rows) {
    std::ostringstream out;
    const auto& cols = columns();
    for (std::size_t c = 0; c < cols.size(); ++c) out << (c ? "," : "") << cols[c].name;
    out << '\n' << std::setprecision(9);
    for (const ReliabilityRow& r : rows) {
        for (std::size_t c = 0; c < cols.size(); ++c) out << (c ? "," : "") << cols[c].get(r);
        out << '\n';
    }
    return out.str();
}

std::vector<ReliabilityRow> readReliabilityCsv(const std::string& path,
                                               std::vector<std::string>* missing) {
    std::ifstream f(path);
    if (!f) throw Error(path, "cannot open reliability file");
    std::vector<ReliabilityRow> rows;
    std::vector<int> at;
    std::string line;
    for (int no = 1; std::getline(f, line); ++no) {
        if (line.empty() || line[0] == '#') continue;
        const std::vector<std::string> fields = splitCsvLine(line);
        double v = 0.0;
        if (at.empty()) {
            const bool header = fields.empty() || !number(fields[0], v);
            const bool pair = !header || (fields.size() == 2 && fields[1] == "radius_m");
            at = lookUp(pair ? std::vector<std::string>{"t", "reliability_m"} : fields, missing);
            if (at[0] < 0) throw Error(path, "has no column 't'");
            if (header) continue;
        }
        ReliabilityRow r;
        for (std::size_t c = 0; c < at.size(); ++c) {
            if (at[c] < 0) continue;
            // An empty field (a value not computed) keeps the default.
            if (std::size_t(at[c]) >= fields.size() || fields[std::size_t(at[c])].empty()) continue;
            if (!number(fields[std::size_t(at[c])], v))
                throw Error(path + ":" + std::to_string(no),
                            std::string("column '") + columns()[c].name + "' is not a number");
            columns()[c].set(r, v);
        }
        if (std::size_t(at[0]) >= fields.size() || fields[std::size_t(at[0])].empty())
            throw Error(path + ":" + std::to_string(no), "has no time");
        if (!rows.empty() && !(r.t > rows.back().t))
            throw Error(path + ":" + std::to_string(no), "time does not increase");
        rows.push_back(r);
    }
    if (rows.empty()) throw Error(path, "no reliability rows");
    return rows;
}

}  // namespace ndtslam::io
