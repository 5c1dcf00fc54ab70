// Fitting the uncertainty models: hand-derived values and runs built so that the right
// coefficients are known.
#include <gtest/gtest.h>

#include <cmath>

#include "ndtslam/core/error.hpp"
#include "ndtslam/uncertainty/calibration.hpp"

using namespace ndtslam::uncertainty;

namespace {

// A run whose error is k x sqrt(U) at every epoch, U's time and iteration terms zero.
CalibrationRun proportional(double k, const std::string& group, double moving = 0.0) {
    CalibrationRun r;
    r.name = "run-" + group;
    r.group = group;
    for (int i = 1; i <= 20; ++i) {
        const double root_u = 0.1 * i;
        r.sqrt_u.push_back(root_u);
        r.err.push_back(k * root_u);
        r.dist.push_back(10.0 * i);
        r.moving.push_back(moving);
        r.r95.push_back(0.0);
        r.u_t.push_back(0.0);
        r.u_n.push_back(0.0);
        r.rot.push_back(NAN);
    }
    return r;
}

}  // namespace

TEST(Calibration, QuantileInterpolatesBetweenOrderStatistics) {
    EXPECT_DOUBLE_EQ(quantile({4, 1, 3, 2}, 0.5), 2.5);
    EXPECT_DOUBLE_EQ(quantile({4, 1, 3, 2}, 0.0), 1.0);
    EXPECT_DOUBLE_EQ(quantile({4, 1, 3, 2}, 1.0), 4.0);
    EXPECT_DOUBLE_EQ(quantile({10, 20}, 0.25), 12.5);
}

TEST(Calibration, ChiSquareQuantileMatchesTheTable) {
    // Chi-square with 3 degrees of freedom: 0.5 -> 2.366, 0.95 -> 7.815, 0.99 -> 11.345.
    EXPECT_NEAR(chi2Quantile3(0.5), 2.366, 1e-3);
    EXPECT_NEAR(chi2Quantile3(0.95), 7.815, 1e-3);
    EXPECT_NEAR(chi2Quantile3(0.99), 11.345, 1e-3);
}

// err = 2 sqrt(U) everywhere: C_p is 2 at any target, and the runs' own C_t and C_N stay.
TEST(Calibration, PaperFitRecoversAKnownCp) {
    const PaperFit f = fitPaper({proportional(2.0, "a"), proportional(2.0, "b")}, 0.95);
    EXPECT_NEAR(f.cp, 2.0, 1e-12);
    EXPECT_DOUBLE_EQ(f.f_t, 1.0);
    EXPECT_DOUBLE_EQ(f.f_n, 1.0);
    EXPECT_TRUE(std::isnan(f.c_r));
    EXPECT_EQ(f.rot_epochs, 0u);
}

// Needs per metre: (error - floor) / distance, with the traffic factor divided out.
TEST(Calibration, DriftNeedsAndTheTrafficGain) {
    CalibrationRun r = proportional(1.0, "a", 2.0);  // err = 0.1 i, dist = 10 i
    std::vector<double> need;
    driftNeeds(r, 0.05, 0.0, need);
    ASSERT_EQ(need.size(), 20u);
    EXPECT_NEAR(need[0], (0.1 - 0.05) / 10.0, 1e-15);
    need.clear();
    driftNeeds(r, 0.0, 0.5, need);
    EXPECT_NEAR(need[3], 0.4 / (40.0 * std::exp(1.0)), 1e-15);
    // Two scenarios whose drift per metre differs by e^1 and whose moving means differ by 2:
    // exp(gain x 2) = e at gain 0.5 makes their needs alike.
    CalibrationRun calm = proportional(1.0, "calm", 0.0);
    CalibrationRun busy = proportional(std::exp(1.0), "busy", 2.0);
    EXPECT_NEAR(fitTrafficGain({calm, busy}, 0.0, 0.95), 0.5, 1e-9);
    EXPECT_DOUBLE_EQ(fitTrafficGain({calm}, 0.0, 0.95), 0.0);  // one group: nothing to fit
}

// What calibrate takes from run.json: the paper's constants (nested, or at the top level in
// runs written before the nested layout), the graph radius's scale, none for a drift radius.
TEST(Calibration, RunSettingsFromRunJson) {
    CalibrationRun r;
    applyRunSettings(R"({"config": {"odometry": {"paper": {"C_t": 2, "C_N": 0.5}}, "radius95_scale": 0.3}})",
                                  "run.json", r);
    EXPECT_EQ(r.run_ct, 2.0);
    EXPECT_EQ(r.run_cn, 0.5);
    EXPECT_EQ(r.run_scale, 0.3);
    applyRunSettings(R"({"config": {"C_t": 3, "radius95_per_m": 0.008}})", "run.json", r);
    EXPECT_EQ(r.run_ct, 3.0);
    EXPECT_EQ(r.run_cn, 0.01);  // the paper's default
    EXPECT_EQ(r.run_scale, 0.0);
    applyRunSettings("{}", "run.json", r);
    EXPECT_EQ(r.run_scale, 1.0);
    for (const char* bad : {"[1, 2]", "{not json", R"({"config": {"odometry": {"paper": {"C_t": "x"}}}})",
                            R"({"config": {"radius95_scale": -1}})", R"({"config": {"radius95_per_m": "fast"}})"}) {
        try {
            applyRunSettings(bad, "dir/run.json", r);
            ADD_FAILURE() << bad;
        } catch (const ndtslam::Error& e) {
            EXPECT_EQ(e.where(), "dir/run.json") << bad;
        }
    }
}
