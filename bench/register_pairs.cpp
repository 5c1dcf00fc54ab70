// bench/register_pairs KITTI_FOLDER [--schedule 8,4,2,1] [--stride N] [--first F] [--csv FILE]
// Registration from identity on real KITTI pairs (source frame i, target frame i + k), against
// the ground truth: how many land within 10 cm / 0.5 deg per frame gap, their time, and the
// verdict's precision and recall (also on pairs given deliberately wrong guesses).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "ndtslam/core/se3.hpp"
#include "ndtslam/io/point_cloud_io.hpp"
#include "ndtslam/io/trajectory_io.hpp"
#include "ndtslam/uncertainty/verdict.hpp"

using namespace ndtslam;

namespace {

struct Options {
    std::string folder, csv;
    uncertainty::MatchConfig match;
    int first = 15;  // frames 0-14: their ground truth disagrees with the scans
    int source_step = 3;
    std::vector<int> gaps = {1, 2, 3, 4, 6, 10, 20, 30};
};

struct Tally {
    int pairs = 0, correct = 0, called_reliable = 0, true_positive = 0, false_reliable = 0;
    double time_s = 0.0, verify_s = 0.0;
};

Options parse(int argc, char** argv) {
    Options o;
    o.folder = argv[1];
    for (int a = 2; a + 1 < argc; a += 2) {
        const std::string k = argv[a], v = argv[a + 1];
        if (k == "--schedule") {
            o.match.resolutions.clear();
            std::size_t p = 0;
            while (p < v.size()) {
                std::size_t q = v.find(',', p);
                if (q == std::string::npos) q = v.size();
                o.match.resolutions.push_back(std::stod(v.substr(p, q - p)));
                p = q + 1;
            }
        } else if (k == "--stride") o.match.coarse_stride = std::stoi(v);
        else if (k == "--epsilon") o.match.ndt.transformation_epsilon = std::stod(v);
        else if (k == "--neighbors") o.match.ndt.neighbors = ndt::neighborSearchFromString(v);
        else if (k == "--first") o.first = std::stoi(v);
        else if (k == "--step") o.source_step = std::stoi(v);
        else if (k == "--csv") o.csv = v;
        else if (k == "--verify") o.match.verify = v != "0";
    }
    return o;
}

std::string frameFile(const std::string& folder, int i) {
    char name[32];
    std::snprintf(name, sizeof name, "/velodyne/%06d.bin", i);
    return folder + name;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: register_pairs KITTI_FOLDER [--schedule R,..] [--stride N]"
                             " [--first F] [--step S] [--verify 0|1] [--csv FILE]\n");
        return 2;
    }
    const Options o = parse(argc, argv);
    const io::Trajectory gt =
        io::readKittiPoses(o.folder + "/poses.txt", o.folder + "/calib.txt");
    const int n = int(gt.size());
    std::map<int, PointCloud> clouds;
    auto cloud = [&](int i) -> const PointCloud& {
        auto it = clouds.find(i);
        if (it == clouds.end())
            it = clouds.emplace(i, voxelDownsample(io::readPointCloud(frameFile(o.folder, i)),
                                                   0.2)).first;
        return it->second;
    };
    std::FILE* csv = o.csv.empty() ? nullptr : std::fopen(o.csv.c_str(), "w");
    if (csv)
        std::fprintf(csv, "source,target,start,distance_m,error_m,error_deg,converged,reliable,"
                          "matched,residual_m,second_start_m,second_start_deg,inliers,median_m,cond,reasons\n");
    std::map<std::string, Tally> tallies;
    // Wrong guesses: the true motion composed with an error of 2-10 m and 10-90 deg.
    const std::vector<std::pair<double, double>> wrong = {{2, 10}, {5, 30}, {10, 90}, {3, 45}};
    for (int i = o.first; i < n; i += o.source_step) {
        for (int k : o.gaps) {
            if (i + k >= n) continue;
            const Eigen::Isometry3d truth = gt[i + k].T.inverse() * gt[i].T;
            for (int w = -1; w < int(wrong.size()); ++w) {
                if (w >= 0 && k > 4) continue;
                Eigen::Isometry3d guess = Eigen::Isometry3d::Identity();
                if (w >= 0)
                    guess = truth * poseFromXYZRPY(wrong[w].first * 0.8, wrong[w].first * 0.6, 0,
                                                   0, 0, deg2rad(wrong[w].second));
                const uncertainty::Match m =
                    uncertainty::matchClouds(cloud(i), cloud(i + k), guess, o.match);
                const double et = translationError(m.result.T_target_source, truth);
                const double er = rad2deg(rotationError(m.result.T_target_source, truth));
                const bool ok = et <= 0.10 && er <= 0.5;
                const std::string key = w < 0 ? "gap " + std::to_string(k) : "wrong guess";
                Tally& t = tallies[key];
                ++t.pairs;
                t.correct += ok;
                t.called_reliable += m.verdict.reliable;
                t.true_positive += ok && m.verdict.reliable;
                t.false_reliable += !ok && m.verdict.reliable;
                t.time_s += m.result.time_s;
                t.verify_s += m.verify_time_s;
                if (csv)
                    std::fprintf(csv, "%d,%d,%d,%.3f,%.4f,%.4f,%d,%d,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.5f,%s\n", i,
                                 i + k, w, truth.translation().norm(), et, er,
                                 int(m.result.converged), int(m.verdict.reliable),
                                 m.result.matched_fraction, m.result.mean_residual_m,
                                 m.verdict.second_start_m, m.verdict.second_start_deg,
                                 m.result.inlier_fraction, m.result.median_residual_m,
                                 m.verdict.conditioning,
                                 m.verdict.reasonText().c_str());
            }
        }
    }
    if (csv) std::fclose(csv);
    std::printf("%-12s %6s %8s %9s %9s %9s %10s %10s\n", "pairs", "n", "correct", "reliable",
                "precision", "recall", "ms/match", "ms/verify");
    for (const auto& [key, t] : tallies)
        std::printf("%-12s %6d %8d %9d %9.3f %9.3f %10.2f %10.2f\n", key.c_str(), t.pairs, t.correct,
                    t.called_reliable,
                    t.called_reliable ? double(t.true_positive) / t.called_reliable : 1.0,
                    t.correct ? double(t.true_positive) / t.correct : 1.0,
                    1e3 * t.time_s / std::max(1, t.pairs), 1e3 * t.verify_s / std::max(1, t.pairs));
    return 0;
}
