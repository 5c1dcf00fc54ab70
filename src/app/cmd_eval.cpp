// `ndtslam eval`: errors of an estimated trajectory against ground truth (paper section 4).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "commands.hpp"
#include "ndtslam/core/error.hpp"
#include "ndtslam/io/rosbag_io.hpp"
#include "ndtslam/eval/metrics.hpp"
#include "ndtslam/core/se3.hpp"
#include "ndtslam/io/gnss_io.hpp"
#include "ndtslam/io/trajectory_io.hpp"
#include "ndtslam/io/files.hpp"
#include "ndtslam/io/reliability_csv.hpp"

namespace ndtslam::app {

namespace {

struct EvalOptions {
    std::string estimate, gt, out;
    std::string est_format = "tum", gt_format;  // gt_format "": decided from the file
    std::string gt_calib, gt_times, est_calib, est_times;
    std::string align = "initial";
    std::string at = "gt";
    double max_dt = eval::EvalConfig{}.max_dt;
    std::string gt_columns = "time=0,lat=1,lon=2,h=3";
    std::string origin, extrinsic, reliability, gt_topic;
    std::vector<std::string> compare;
    bool quiet = false;
};

std::string fmt(double v, int prec = 2) {
    std::ostringstream ss;
    ss << std::fixed << std::setprecision(prec) << v;
    return ss.str();
}

// `--compare RUN...`: one table across finished eval folders (their summary.json).
int runCompare(const std::vector<std::string>& runs) {
    std::vector<std::pair<std::string, std::string>> summaries;
    for (const std::string& run : runs) {
        const std::string path = run + "/summary.json";
        std::ifstream f(path);
        if (!f) throw Error(path, "no summary.json (not an eval output folder?)");
        std::stringstream text;
        text << f.rdbuf();
        summaries.emplace_back(run, text.str());
    }
    std::cout << eval::compareTable(summaries);
    return 0;
}

// Radii per epoch: `ndtslam run`'s reliability.csv (reliability_m, and radius95_m when the
// file has it) or any "t,radius_m" CSV.
struct ReliabilityInput {
    std::vector<double> t, reliability, radius95;
};

ReliabilityInput readReliability(const std::string& path) {
    std::vector<std::string> missing;
    const std::vector<io::ReliabilityRow> rows = io::readReliabilityCsv(path, &missing);
    const bool has95 = std::find(missing.begin(), missing.end(), "radius95_m") == missing.end();
    ReliabilityInput in;
    for (const io::ReliabilityRow& r : rows) {
        in.t.push_back(r.t);
        in.reliability.push_back(r.reliability_m);
        if (has95) in.radius95.push_back(r.radius95_m);
    }
    return in;
}

io::Trajectory load(const std::string& path, const std::string& format, const std::string& calib,
                    const std::string& times, const std::string& option,
                    const EvalOptions* gnss = nullptr, bool* attitude = nullptr) {
    if (attitude) *attitude = true;
    auto gnssOrigin = [&]() {
        std::optional<io::Geodetic> origin;
        if (!gnss->origin.empty()) {
            const std::vector<double> o = parseNumberList("--origin", gnss->origin, 3);
            if (std::abs(o[0]) > 90.0) throw Error("--origin", "latitude out of range");
            origin = io::Geodetic{o[0], o[1], o[2]};
        }
        return origin;
    };
    if (gnss && io::looksLikeBag(path)) {
        // A bag: NavSatFix fixes (to ENU like a GNSS log) or nav_msgs/Odometry poses as given.
        const io::BagGroundTruth gt = io::readBagGroundTruth(path, gnss->gt_topic);
        if (gt.type == "nav_msgs/Odometry") return gt.poses;
        if (attitude) *attitude = false;  // NavSatFix: positions only
        return io::gnssToEnu(gt.fixes, gnssOrigin());
    }
    if (gnss && !gnss->gt_topic.empty()) throw Error("--gt-topic", "applies to ROS bags only; " + path + " is not one");
    if (format == "tum") return io::readTum(path);
    if (format == "kitti") return io::readKittiPoses(path, calib, times);
    if (format == "gnss-csv" && gnss) {
        const io::GnssColumns cols = io::parseGnssColumns(gnss->gt_columns);
        std::error_code ec;
        if (!std::filesystem::exists(path, ec)) throw Error(path, "no such file");
        if (attitude) *attitude = cols.roll >= 0 && cols.pitch >= 0 && cols.heading >= 0;
        return io::gnssToEnu(io::readGnssLog(path, cols), gnssOrigin());
    }
    throw Error(option, "unknown format '" + format + "' (expected tum, kitti" +
                            std::string(gnss ? ", gnss-csv)" : ")"));
}


// KITTI poses given as --gt: lines of 12 numbers. Their calib.txt (poses into the LiDAR frame)
// and times.txt are found beside them or in KITTI's layout unless given, so that a KITTI
// folder needs no flags.
bool looksLikeKittiPoses(const std::string& path) {
    std::ifstream f(path);
    std::string line;
    while (std::getline(f, line)) {
        if (line.empty() || line[0] == '#') continue;
        std::vector<double> v;
        return io::parseNumberLine(line, v) && v.size() == 12;
    }
    return false;
}

EvalOptions resolveGroundTruth(EvalOptions o) {
    if (o.gt_format.empty())
        o.gt_format = !io::looksLikeBag(o.gt) && looksLikeKittiPoses(o.gt) ? "kitti" : "tum";
    if (o.gt_format != "kitti") return o;
    // Beside the poses, or KITTI's own layout: dataset/poses/NN.txt, dataset/sequences/NN/.
    const std::filesystem::path gt(o.gt);
    const std::filesystem::path dirs[] = {
        gt.parent_path(), gt.parent_path().parent_path() / "sequences" / gt.stem()};
    std::error_code ec;
    for (const std::filesystem::path& dir : dirs) {
        if (o.gt_calib.empty() && std::filesystem::exists(dir / "calib.txt", ec))
            o.gt_calib = (dir / "calib.txt").string();
        if (o.gt_times.empty() && std::filesystem::exists(dir / "times.txt", ec))
            o.gt_times = (dir / "times.txt").string();
    }
    return o;
}

// The paper's Tables 2-7 (rows mean and std, its metrics as columns; its "2D" is lateral +
// longitudinal and its gradient the error over the duration, so the gradient's std is the
// error's std over the duration), then ours: the Euclidean errors and the 95 % radius.
struct TableText {
    std::string md, csv;
};

TableText tableText(const eval::EvalResult& r, const std::optional<eval::ReliabilityStats>& rel,
                    const std::optional<eval::ReliabilityStats>& rel95) {
    struct Column {
        const char* name;
        double mean, std;
    };
    const double d = r.duration_s > 0.0 ? r.duration_s : NAN;
    const std::vector<Column> paper = {
        {"Lateral (m)", r.lateral.mean, r.lateral.std},
        {"Longitudinal (m)", r.longitudinal.mean, r.longitudinal.std},
        {"Altitude (m)", r.altitude.mean, r.altitude.std},
        {"Reliability C_p sqrt(U) (m)", rel ? rel->radius.mean : NAN, rel ? rel->radius.std : NAN},
        {"2D: lateral + longitudinal (m)", r.paper_2d.mean, r.paper_2d.std},
        {"2D gradient (m/s)", r.paper_gradient_2d, r.paper_2d.std / d},
        {"3D: lateral + longitudinal + altitude (m)", r.paper_3d.mean, r.paper_3d.std},
        {"3D gradient (m/s)", r.paper_gradient_3d, r.paper_3d.std / d}};
    const std::vector<Column> ours = {
        {"2D, Euclidean horizontal (m)", r.horizontal.mean, r.horizontal.std},
        {"2D gradient, Euclidean (m/s)", r.gradient_2d, r.horizontal.std / d},
        {"3D, Euclidean (m, eq 15)", r.error_3d.mean, r.error_3d.std},
        {"3D gradient, Euclidean (m/s)", r.gradient_3d, r.error_3d.std / d},
        {"Reliability coverage of the 3D error", rel ? rel->coverage : NAN, NAN},
        {"Radius95 (m)", rel95 ? rel95->radius.mean : NAN, rel95 ? rel95->radius.std : NAN},
        {"Radius95 coverage of the 3D error (target 0.95)", rel95 ? rel95->coverage : NAN, NAN}};
    auto cell = [](double v) { return std::isnan(v) ? std::string("n/a") : fmt(v, 3); };
    std::ostringstream md, csv;
    csv << "metric,mean,std\n";
    for (const auto* cols : {&paper, &ours}) {
        md << (cols == &paper ? "The paper's table:\n\n|" : "\nndtslam's further metrics:\n\n|");
        for (const Column& c : *cols) md << " | " << c.name;
        md << " |\n|---";
        for (std::size_t i = 0; i < cols->size(); ++i) md << "|---:";
        md << "|\n| Mean";
        for (const Column& c : *cols) md << " | " << cell(c.mean);
        md << " |\n| Std";
        for (const Column& c : *cols) md << " | " << (std::isnan(c.std) ? "" : cell(c.std));
        md << " |\n";
        for (const Column& c : *cols)
            csv << '"' << c.name << "\"," << c.mean << ',' << (std::isnan(c.std) ? "" : std::to_string(c.std)) << '\n';
    }
    return {md.str(), csv.str()};
}

// The evaluation's settings from the options; checks them before anything is read.
eval::EvalConfig evalConfig(const EvalOptions& o) {
    if (o.estimate.empty()) throw Error("--estimate", "is required (or use --compare RUN...)");
    if (o.gt.empty()) throw Error("--gt", "is required");
    if (o.out.empty()) throw Error("--out", "is required");
    eval::EvalConfig cfg;
    cfg.alignment = eval::alignmentFromString(o.align);
    if (o.at == "gt")
        cfg.at = eval::AssociateAt::GroundTruth;
    else if (o.at == "estimate")
        cfg.at = eval::AssociateAt::Estimate;
    else
        throw Error("--at", "expected gt or estimate, got '" + o.at + "'");
    if (!(o.max_dt > 0.0)) throw Error("--max-dt", "must be positive seconds");
    cfg.max_dt = o.max_dt;
    if (!o.origin.empty()) {
        if (o.gt_format != "gnss-csv" && !io::looksLikeBag(o.gt))
            throw Error("--origin", "applies to --gt-format gnss-csv and NavSatFix bags only");
        parseNumberList("--origin", o.origin, 3);  // fail before reading anything
    }
    return cfg;
}

std::string errorsCsv(const eval::EvalResult& r) {
    std::ostringstream csv;
    csv << "t,lateral_m,longitudinal_m,altitude_m,horizontal_m,error_3d_m,heading_deg,"
           "est_e,est_n,est_u,gt_e,gt_n,gt_u,rpe_trans_m,rpe_rot_deg\n"
        << std::setprecision(15);
    for (const eval::EpochError& e : r.epochs)
        csv << e.t << ',' << e.lateral << ',' << e.longitudinal << ',' << e.altitude << ',' << e.horizontal << ','
            << e.error_3d << ',' << e.heading * 180.0 / M_PI << ',' << e.p_est.x() << ',' << e.p_est.y() << ','
            << e.p_est.z() << ',' << e.p_gt.x() << ',' << e.p_gt.y() << ',' << e.p_gt.z() << ',' << e.rpe_trans
            << ',' << e.rpe_rot * 180.0 / M_PI << '\n';
    return csv.str();
}

using ojson = nlohmann::ordered_json;

ojson summaryJson(const EvalOptions& o, const eval::EvalConfig& cfg, const eval::EvalResult& r,
                  const eval::BoundStats& bounds) {
    ojson j = {{"epochs", r.epochs.size()}, {"duration_s", r.duration_s}, {"alignment", o.align},
               {"gt_format", o.gt_format}};
    if (!o.gt_calib.empty()) j["gt_calib"] = o.gt_calib;
    if (!o.gt_times.empty()) j["gt_times"] = o.gt_times;
    j["gt_attitude"] = cfg.gt_attitude;
    for (const std::string& text : {eval::metricsJson(r), eval::reliabilityJson(bounds)}) {
        const ojson part = ojson::parse(text);
        for (const auto& [key, value] : part.items()) j[key] = value;
    }
    return j;
}

int runEval(const EvalOptions& options) {
    const EvalOptions o = resolveGroundTruth(options);
    if (!o.compare.empty()) return runCompare(o.compare);
    eval::EvalConfig cfg = evalConfig(o);
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    if (!o.extrinsic.empty()) {
        const std::vector<double> e = parseNumberList("--extrinsic", o.extrinsic, 6);
        X = poseFromXYZRPY(e[0], e[1], e[2], deg2rad(e[3]), deg2rad(e[4]), deg2rad(e[5]));
    }
    ReliabilityInput rin;
    if (!o.reliability.empty()) rin = readReliability(o.reliability);
    io::Trajectory est = load(o.estimate, o.est_format, o.est_calib, o.est_times, "--est-format");
    const io::Trajectory gt = load(o.gt, o.gt_format, o.gt_calib, o.gt_times, "--gt-format", &o, &cfg.gt_attitude);
    for (auto& p : est) p.T = p.T * X;  // pose of the ground-truth body, as the GT reports it
    const eval::EvalResult r = eval::evaluate(est, gt, cfg);
    const eval::BoundStats bounds = eval::boundStats(r.epochs, rin.t, rin.reliability, rin.radius95, cfg.max_dt);
    const TableText t = tableText(r, bounds.paper_bound, bounds.radius95);
    std::ostringstream md;
    md << t.md << "\nEpochs: " << r.epochs.size() << ", duration " << fmt(r.duration_s, 1) << " s, alignment "
       << o.align << ", ATE RMSE " << fmt(r.ate_rmse_m, 3) << " m\n";
    io::writeFilesAtomically(o.out, {{"errors.csv", errorsCsv(r)},
                                     {"table.md", md.str()},
                                     {"table.csv", t.csv},
                                     {"summary.json", summaryJson(o, cfg, r, bounds).dump(2) + "\n"}});
    if (!o.quiet) std::cout << md.str();
    return 0;
}

}  // namespace

Action addEvalCommand(CLI::App& app) {
    auto o = std::make_shared<EvalOptions>();
    CLI::App* sub = app.add_subcommand("eval", "Errors of a trajectory against ground truth (ENU)");
    sub->add_option("--estimate", o->estimate, "estimated trajectory");
    sub->add_option("--gt", o->gt, "ground-truth trajectory, GNSS log or ROS1 bag");
    sub->add_option("--gt-topic", o->gt_topic,
                    "bag: NavSatFix or nav_msgs/Odometry topic (default: the only such topic)");
    sub->add_option("--out", o->out, "output folder (errors.csv, table.md/csv, summary.json)");
    sub->add_option("--compare", o->compare, "print one table across eval output folders");
    sub->add_option("--est-format", o->est_format, "tum|kitti (default tum)");
    sub->add_option("--gt-format", o->gt_format,
                    "tum|kitti|gnss-csv (default: kitti when its lines hold 12 numbers, else tum)");
    sub->add_option("--gt-columns", o->gt_columns,
                    "gnss-csv fields, 0-based: time=0,lat=1,lon=2,h=3[,roll=,pitch=,heading=]; "
                    "lat=3-5 = degrees minutes seconds");
    sub->add_option("--origin", o->origin, "ENU origin lat,lon,h (default: first GT fix)");
    sub->add_option("--extrinsic", o->extrinsic,
                    "pose of the GT body in the LiDAR frame x,y,z,roll,pitch,yaw (m, deg)");
    sub->add_option("--reliability", o->reliability,
                    "run's reliability.csv (or CSV t,radius_m): coverage of the 3D error");
    sub->add_option("--gt-calib", o->gt_calib,
                    "KITTI calib.txt: GT poses into the LiDAR frame (default: the one beside --gt)");
    sub->add_option("--gt-times", o->gt_times,
                    "KITTI times.txt for the GT poses (default: the one beside --gt, else 10 Hz)");
    sub->add_option("--est-calib", o->est_calib, "KITTI calib.txt for the estimate");
    sub->add_option("--est-times", o->est_times, "KITTI times.txt for the estimate");
    sub->add_option("--align", o->align, "initial (paper) | se3 (Umeyama) | none");
    sub->add_option("--at", o->at, "compare at gt epochs (paper) or estimate epochs");
    sub->add_flag("--quiet", o->quiet, "no table on stdout (table.md has it)");
    sub->add_option("--max-dt", o->max_dt, "max gap (s) to interpolate across")->capture_default_str();
    return [o] { return runEval(*o); };
}

}  // namespace ndtslam::app
