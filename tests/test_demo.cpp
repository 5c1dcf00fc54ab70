// `ndtslam simulate`, `run` on a simulation and `ndtslam demo --quick` end to end, as a user runs them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "test_util.hpp"

using namespace ndtslam::test;

namespace {

std::size_t count(const std::string& s, const std::string& needle) {
    std::size_t n = 0;
    for (std::size_t at = s.find(needle); at != std::string::npos; at = s.find(needle, at + 1)) ++n;
    return n;
}

}  // namespace

TEST(Simulate, BadOptionsExitTwoWithOneLineAndLeaveNoOutput) {
    TempDir d;
    std::filesystem::create_directories(d.file("mine"));
    writeFile(d.file("mine/notes.txt"), "precious");
    struct Case {
        std::string args, needle;
    };
    const std::vector<Case> cases = {
        {"simulate --scenario exp9-nowhere --out " + d.file("a"), "unknown scenario 'exp9-nowhere'"},
        {"simulate --scenario exp5-suburban-normal --duration -3 --out " + d.file("a"), "--duration"},
        {"simulate --out " + d.file("a"), "--scenario"},
        {"simulate --scenario exp5-suburban-normal --duration 0.2 --out " + d.file("mine"), "not a simulation folder"},
        {"simulate --scenario exp5-suburban-normal --bogus", "bogus"},
    };
    for (const Case& c : cases) {
        const CommandResult r = runCommand(c.args);
        EXPECT_EQ(r.exit_code, 2) << c.args;
        EXPECT_NE(r.err.find(c.needle), std::string::npos) << c.args << " -> " << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    }
    EXPECT_FALSE(std::filesystem::exists(d.file("a")));
    EXPECT_EQ(listFiles(d.file("mine")).size(), 1u);
    EXPECT_EQ(readFile(d.file("mine/notes.txt")), "precious");
}

// A replayed simulation through `run` and `eval`: the user's path from simulate to errors.
TEST(Simulate, RunOnAReplayedSimulationTracksTheGroundTruth) {
    TempDir d;
    ASSERT_EQ(runCommand("simulate --scenario exp5-suburban-normal --duration 6 --no-scans --quiet --out " + d.file("sim")).exit_code, 0);
    const CommandResult info = runCommand("info " + d.file("sim"));
    ASSERT_EQ(info.exit_code, 0) << info.err;
    EXPECT_NE(info.out.find("60"), std::string::npos) << info.out;  // 60 scans
    const CommandResult run = runCommand("run " + d.file("sim") + " --deskew cw --quiet --out " + d.file("run"));
    ASSERT_EQ(run.exit_code, 0) << run.err;
    const CommandResult ev = runCommand("eval --estimate " + d.file("run/trajectory.tum") + " --gt " + d.file("sim/gt.tum") +
                                        " --out " + d.file("eval"));
    ASSERT_EQ(ev.exit_code, 0) << ev.err;
    const nlohmann::json j = nlohmann::json::parse(readFile(d.file("eval/summary.json")));
    EXPECT_EQ(j["epochs"].get<int>(), 60);
    EXPECT_LT(j["error_3d"]["max"].get<double>(), 0.5);  // 6 s of default-mode odometry
}

// Paper mode standing almost still (exp2's start: the scan-to-scan match returns its guess for
// dozens of scans) must keep every rotation in SO(3). Before poses were re-orthonormalised, a
// 1e-5 scale crept in from scan 145 on, fed back through the constant-velocity guess, wrote
// non-unit quaternions, and a 395 s drive ended in a NaN pose in Ceres.
TEST(Simulate, PaperModeStallKeepsRotationsOrthonormal) {
    TempDir d;
    ASSERT_EQ(runCommand("simulate --scenario exp2-sparse-dense --duration 17 --no-scans --quiet --out " + d.file("sim")).exit_code, 0);
    const CommandResult run = runCommand("run " + d.file("sim") + " --mode paper --no-loops --quiet --out " + d.file("run"));
    ASSERT_EQ(run.exit_code, 0) << run.err;
    for (const char* f : {"run/odometry.tum", "run/trajectory.tum"}) {
        std::istringstream in(readFile(d.file(f)));
        std::string line;
        int n = 0;
        double worst = 0.0;
        while (std::getline(in, line)) {
            std::istringstream ls(line);
            double t, x, y, z, qx, qy, qz, qw;
            ASSERT_TRUE(bool(ls >> t >> x >> y >> z >> qx >> qy >> qz >> qw)) << line;
            worst = std::max(worst, std::abs(std::sqrt(qx * qx + qy * qy + qz * qz + qw * qw) - 1.0));
            ++n;
        }
        EXPECT_EQ(n, 170) << f;
        EXPECT_LT(worst, 2e-9) << f;  // 9 printed decimals
    }
}

TEST(Demo, QuickRunWritesTheReportAndSummary) {
    TempDir d;
    const CommandResult r = runCommand("demo --quick --quiet --out " + d.file("demo"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json s = nlohmann::json::parse(readFile(d.file("demo/summary.json")));
    ASSERT_EQ(s["scenarios"].size(), 6u);
    for (const auto& e : s["scenarios"]) {
        const std::string name = e["name"].get<std::string>();
        const std::string dir = d.file("demo/scenarios/" + name);
        const auto fileJson = [&](const std::string& f) { return nlohmann::json::parse(readFile(dir + "/" + f)); };
        const nlohmann::json scenario = fileJson("sim/scenario.json"), sky = fileJson("skyplot/summary.json");
        // Each figure of the entry is the one its own step wrote: urbanization from the skyplot
        // (eq 13-14), traffic from the drive's per-scan vehicle counts, errors from eval.
        EXPECT_EQ(e["urbanization_deg"], sky["urbanization_deg"]) << name;
        const auto& vehicles = scenario["vehicles_per_scan"];
        ASSERT_EQ(vehicles.size(), 200u) << name;  // 20 s at 10 Hz
        double sum = 0;
        for (const auto& v : vehicles) sum += v.get<double>();
        EXPECT_NEAR(e["mean_vehicles"].get<double>(), sum / 200.0, 1e-12) << name;
        EXPECT_EQ(e["detected_vehicles"], fileJson("run-default/run.json")["traffic_mean_vehicles"]) << name;
        EXPECT_NEAR(e["ms_per_scan"]["paper"].get<double>(),
                    1000.0 / fileJson("run-paper/run.json")["scans_per_s"].get<double>(), 1e-9) << name;
        EXPECT_EQ(e["paper_mode"], fileJson("eval-paper/summary.json")) << name;
        EXPECT_EQ(e["default_mode"], fileJson("eval-default/summary.json")) << name;
        const std::string cls = name.find("sparse") != std::string::npos ? "sparse"
                                : name.find("suburban") != std::string::npos ? "sub-urban" : "dense-urban";
        EXPECT_EQ(e["class"], cls) << name;
        const bool dense = name.size() > 6 && name.compare(name.size() - 6, 6, "-dense") == 0;
        EXPECT_EQ(e["traffic_class"], dense ? "dense" : "normal") << name;
        EXPECT_NEAR(e["duration_s"].get<double>(), 20.0, 1e-9);
        // Errors against exact ground truth: our default mode stays within a few metres in 20 s.
        EXPECT_LT(e["default_mode"]["error_3d"]["mean"].get<double>(), 3.0) << name;
    }
    EXPECT_EQ(s["findings"].size(), 4u);
    EXPECT_TRUE(s["real_sequence"].is_object());
    // Paper mode vs default mode: one row a drive, the numbers those of the drive's own eval
    // folders (eval-paper/, eval-default/ beside its runs), read here from disk.
    ASSERT_EQ(s["paper_vs_default"].size(), 7u);
    // The paper's published "3D" means, Tables 2-7 (exp1 ... exp6), none for KITTI.
    const std::map<std::string, double> published = {
        {"exp1-sparse-normal", 9.69}, {"exp2-sparse-dense", 11.99}, {"exp3-dense-normal", 14.85},
        {"exp4-dense-dense", 23.22}, {"exp5-suburban-normal", 1.58}, {"exp6-suburban-dense", 1.91}};
    for (const auto& row : s["paper_vs_default"]) {
        const std::string name = row["name"].get<std::string>();
        const std::string dir = d.file(name == "kitti00" ? "demo/real/kitti00" : "demo/scenarios/" + name);
        const nlohmann::json ep = nlohmann::json::parse(readFile(dir + "/eval-paper/summary.json"));
        const nlohmann::json ed = nlohmann::json::parse(readFile(dir + "/eval-default/summary.json"));
        const double p3 = ep["paper_3d"]["mean"].get<double>(), d3 = ed["paper_3d"]["mean"].get<double>();
        const double de = ed["error_3d"]["mean"].get<double>();
        EXPECT_DOUBLE_EQ(row["paper_mode_paper_3d_m"].get<double>(), p3) << name;
        EXPECT_DOUBLE_EQ(row["default_mode_paper_3d_m"].get<double>(), d3) << name;
        EXPECT_DOUBLE_EQ(row["paper_over_default"].get<double>(), p3 / d3) << name;
        EXPECT_DOUBLE_EQ(row["default_mode_error_3d_m"].get<double>(), de) << name;
        EXPECT_DOUBLE_EQ(row["coverage_default_mode"].get<double>(), ed["coverage_95"].get<double>()) << name;
        EXPECT_DOUBLE_EQ(row["coverage_default_mode_cp_sqrt_u"].get<double>(), ed["coverage"].get<double>()) << name;
        // Over / under-estimation: each bound's mean over the same drive's mean 3D error.
        EXPECT_DOUBLE_EQ(row["bound_over_error_default_mode"].get<double>(), ed["radius95"]["mean"].get<double>() / de)
            << name;
        EXPECT_DOUBLE_EQ(row["bound_over_error_default_mode_cp_sqrt_u"].get<double>(),
                         ed["reliability"]["mean"].get<double>() / de) << name;
        EXPECT_DOUBLE_EQ(row["bound_over_error_paper_mode"].get<double>(),
                         ep["reliability"]["mean"].get<double>() / ep["error_3d"]["mean"].get<double>()) << name;
        EXPECT_GT(row["ms_per_scan_default"].get<double>(), 0.0) << name;
        if (published.count(name)) EXPECT_DOUBLE_EQ(row["published_paper_3d_m"].get<double>(), published.at(name));
        else EXPECT_TRUE(row["published_paper_3d_m"].is_null()) << name;
    }
    const std::string html = readFile(d.file("demo/report.html"));
    EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
    EXPECT_NE(html.find("<h2 id='paper-vs-default'>Paper mode vs default mode</h2>"), std::string::npos);
    for (const char* name : {"exp1-sparse-normal", "exp4-dense-dense", "exp6-suburban-dense", "kitti00"})
        EXPECT_NE(html.find(std::string("<h2 id='") + name + "'>"), std::string::npos) << name;
    if (std::system("gnuplot --version > /dev/null 2>&1") == 0) {
        EXPECT_GE(count(html, "<svg"), 6u * 6u + 5u + 2u);  // per scenario 6 plots, KITTI 5, Figures 14-15
    }
    EXPECT_EQ(html.find("src=\"http"), std::string::npos);  // self-contained
    // A 3D view per drive, linked from its section (the viewer's own test is View.page).
    for (const char* view : {"scenarios/exp1-sparse-normal/view/view.html", "real/kitti00/view/view.html"}) {
        EXPECT_NE(html.find(std::string("<a href='") + view + "'>3D view</a>"), std::string::npos) << view;
        EXPECT_NE(readFile(d.file(std::string("demo/") + view)).find("<title>ndtslam view: loading</title>"),
                  std::string::npos) << view;
    }
    // The calibration study: fitted on seed 13's drives, held out on seed 14's, and the other way
    // round; per scenario the held-out coverage of the shipped radius is the drive's own `eval`
    // coverage (one drive a scenario in a quick run).
    ASSERT_TRUE(s["calibration"].is_object());
    ASSERT_EQ(s["calibration"]["splits"].size(), 2u);
    EXPECT_EQ(s["calibration"]["held_out_rows_in_band"]["of"], 12);
    for (const auto& sp : s["calibration"]["splits"]) {
        ASSERT_EQ(sp["held_out"].size(), 6u);
        EXPECT_GT(sp["model"]["radius95_per_m"].get<double>(), 0.0);
        EXPECT_GT(sp["paper_refit"]["C_r"].get<double>(), 0.0);  // eval's per-step rotation errors reach calibrate
        for (const auto& g : sp["held_out"]) {
            const std::string drive = d.file("demo/calibration/" + g["scenario"].get<std::string>() + "-s" +
                                             sp["held_out_seeds"].get<std::string>());
            const nlohmann::json ev = nlohmann::json::parse(readFile(drive + "/eval/summary.json"));
            EXPECT_NEAR(g["coverage"]["run_radius95"].get<double>(), ev["coverage_95"].get<double>(), 1e-12) << drive;
            EXPECT_NEAR(g["coverage"]["cp_sqrt_u_1"].get<double>(), ev["coverage"].get<double>(), 1e-12) << drive;
            // eval's mean error also has the first epoch (error 0, no bound): within 1 %.
            const double ratio = ev["radius95"]["mean"].get<double>() / ev["error_3d"]["mean"].get<double>();
            EXPECT_NEAR(g["bound_over_error"]["run_radius95"].get<double>(), ratio, 0.01 * ratio) << drive;
        }
    }
    EXPECT_NE(html.find("<h2 id='calibration'>"), std::string::npos);
    // The shipped radius in the text is the one the study's runs applied.
    EXPECT_NE(html.find("shipped (0.00792 &times; distance &times; exp(0.215 &times;"), std::string::npos);

    // A second run reuses every step (cached by command line) and gives the same summary.
    const CommandResult again = runCommand("demo --quick --out " + d.file("demo"));
    ASSERT_EQ(again.exit_code, 0) << again.err;
    // 6 scenarios x 6 steps + KITTI's 4 + 7 views, 12 calibration drives x 3, 2 fits, realism's 2.
    EXPECT_EQ(count(again.err, "(cached)"), 87u) << again.err;
    EXPECT_EQ(nlohmann::json::parse(readFile(d.file("demo/summary.json"))), s);

    // In headless Chromium, when it is installed: the page renders to a non-blank image.
    if (std::system("command -v chromium > /dev/null 2>&1") != 0) {
        std::printf("chromium not installed: the screenshot check is left out\n");
        return;
    }
    const std::string png = d.file("shot.png");
    const std::string cmd = "chromium --headless --no-sandbox --disable-gpu --window-size=1200,2400 --screenshot=" + png +
                            " file://" + d.file("demo/report.html") + " > /dev/null 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    // A blank 1200x2400 page compresses to a few kB; tables and plots do not.
    EXPECT_GT(std::filesystem::file_size(png), 60000u);
}

TEST(Demo, MissingDataFolderExitsTwo) {
    TempDir d;
    const CommandResult r = runCommand("demo --quick --data " + d.file("nothing") + " --out " + d.file("demo"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("data folder"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(d.file("demo/report.html")));
}

// The fit against hand-made files: 100 epochs with U = 1, radius 2 m, 4 m travelled and errors
// 0.00 .. 0.99 m: the 95 % quantile of error / sqrt(U) is 0.9405 (linear interpolation), of
// error / radius 0.47025, of (error - 0.05 m floor) / distance (0.9405 - 0.05) / 4 = 0.222625.
TEST(Calibrate, FitsTheQuantileOfTheNeededCoefficient) {
    TempDir d;
    std::filesystem::create_directories(d.file("run"));
    std::filesystem::create_directories(d.file("eval"));
    std::ostringstream rel, err;
    rel << "t,U_delta,U_t,U_N,U,reliability_m,radius95_m,iterations,converged,nvtl,matched_fraction,distance_m\n";
    err << "t,lateral_m,longitudinal_m,altitude_m,horizontal_m,error_3d_m\n";
    for (int i = 0; i < 100; ++i) {
        rel << 0.1 * i << ",0,0,0,1,1,2,1,1,0,1,4\n";
        err << 0.1 * i << ",0,0,0,0," << 0.01 * ((i * 37) % 100) << "\n";  // shuffled order
    }
    writeFile(d.file("run/reliability.csv"), rel.str());
    writeFile(d.file("eval/errors.csv"), err.str());
    const std::string pair = d.file("run") + "," + d.file("eval");
    const CommandResult r = runCommand("calibrate --floor 0.05 --pair " + pair + " --holdout " + pair + ",g1 --holdout " + pair +
                                       ",g1 --out " + d.file("m.yaml"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string yaml = readFile(d.file("m.yaml"));
    EXPECT_NE(yaml.find("C_p: 0.9405\n"), std::string::npos) << yaml;
    EXPECT_NE(yaml.find("radius95_scale: 0.47025\n"), std::string::npos) << yaml;
    EXPECT_NE(yaml.find("radius95_per_m: 0.222625\n"), std::string::npos) << yaml;
    EXPECT_NE(yaml.find("radius95_floor_m: 0.05\n"), std::string::npos) << yaml;
    // Covered after the fit: errors <= 0.9405, i.e. 95 of 100 epochs, for all three models and
    // each run (held out = the same file twice, and pooled; and the two as GROUP g1).
    // (The run's own 2 m radius covers every epoch.)
    EXPECT_EQ(count(r.out, "0.950 | 1.000 | 0.950 | 0.950 |"), 5u) << r.out;
    EXPECT_NE(yaml.find("radius95_moving_gain: 0\n"), std::string::npos) << yaml;  // one run, no traffic
    EXPECT_NE(r.out.find("| all held-out runs | held out, pooled | 200 |"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("| group g1 | held out, pooled | 200 |"), std::string::npos) << r.out;
    // Without --floor the floor is default mode's, 0: per metre 0.9405 / 4. --json has the
    // table's coverages and each bound's mean over the error's mean: sqrt(U) 1 over the mean
    // error 0.495 m, the run's 2 m radius, C_p and the drift model 0.9405 / 0.495 (hand-derived).
    const CommandResult z = runCommand("calibrate --pair " + pair + ",g1 --holdout " + pair + ",g1 --out " +
                                       d.file("z.yaml") + " --json " + d.file("z.json"));
    ASSERT_EQ(z.exit_code, 0) << z.err;
    const std::string yz = readFile(d.file("z.yaml"));
    EXPECT_NE(yz.find("radius95_floor_m: 0\n"), std::string::npos) << yz;
    EXPECT_NE(yz.find("radius95_per_m: 0.235125\n"), std::string::npos) << yz;
    const nlohmann::json jz = nlohmann::json::parse(readFile(d.file("z.json")));
    EXPECT_DOUBLE_EQ(jz["model"]["radius95_per_m"].get<double>(), 0.235125);
    EXPECT_DOUBLE_EQ(jz["model"]["radius95_floor_m"].get<double>(), 0.0);
    ASSERT_EQ(jz["rows"].size(), 4u);  // the run fitted, held out, and group g1 fitted and held out
    for (const auto& row : jz["rows"]) {
        EXPECT_EQ(row["epochs"], 100);
        EXPECT_DOUBLE_EQ(row["coverage"]["cp_sqrt_u_1"].get<double>(), 1.0);
        EXPECT_DOUBLE_EQ(row["coverage"]["cp_sqrt_u_fitted"].get<double>(), 0.95);
        EXPECT_DOUBLE_EQ(row["coverage"]["run_radius95"].get<double>(), 1.0);
        EXPECT_DOUBLE_EQ(row["coverage"]["drift"].get<double>(), 0.95);
        EXPECT_NEAR(row["bound_over_error"]["cp_sqrt_u_1"].get<double>(), 1.0 / 0.495, 1e-9);
        EXPECT_NEAR(row["bound_over_error"]["cp_sqrt_u_fitted"].get<double>(), 0.9405 / 0.495, 1e-9);
        EXPECT_NEAR(row["bound_over_error"]["run_radius95"].get<double>(), 2.0 / 0.495, 1e-9);
        EXPECT_NEAR(row["bound_over_error"]["scaled_graph"].get<double>(), 0.9405 / 0.495, 1e-9);
        EXPECT_NEAR(row["bound_over_error"]["drift"].get<double>(), 0.9405 / 0.495, 1e-9);
    }
    EXPECT_EQ(jz["rows"][3]["name"], "group g1");
    EXPECT_EQ(jz["rows"][3]["set"], "held out, pooled");
    EXPECT_EQ(runCommand("calibrate --pair " + pair + " --out " + d.file("z.yaml") + " --json " + d.file("z.yaml")).exit_code, 2);
    EXPECT_EQ(runCommand("calibrate --pair " + pair + " --out " + d.file("z.yaml") + " --json " + d.path + "/./z.yaml").exit_code, 2);
    // The paper's model refitted whole: 200 epochs, each error of the first file twice, once
    // with U = U_delta 1 and once with U_t 1000 more. The error is unrelated to U_t, so the
    // sharpest C_p sqrt(U) drops U_t (C_t factor 0: any factor >= 1/64 makes half the bounds
    // 4x wider for a C_p at most 11 % smaller) and C_p is 0.9405 again (the 95 % quantile of
    // the doubled errors); C_N (U_N 0) stays the runs'. Each step turned 1 deg: C_r = (pi /
    // 180) / sqrt(chi2_3(0.95) = 7.8147279) = 0.00624338 rad per sqrt(U).
    {
        std::filesystem::create_directories(d.file("run3"));
        std::filesystem::create_directories(d.file("eval3"));
        std::ostringstream rel3, err3;
        rel3 << "t,U_delta,U_t,U_N,U,reliability_m,radius95_m,iterations,converged,nvtl,matched_fraction,distance_m\n";
        err3 << "t,lateral_m,longitudinal_m,altitude_m,horizontal_m,error_3d_m,rpe_rot_deg\n";
        for (int i = 0; i < 200; ++i) {
            const int ut = i % 2 ? 1000 : 0;
            rel3 << 0.1 * i << ",1," << ut << ",0," << 1 + ut << ",1,2,1,1,0,1,4\n";
            err3 << 0.1 * i << ",0,0,0,0," << 0.01 * (((i / 2) * 37) % 100) << ",1\n";
        }
        writeFile(d.file("run3/reliability.csv"), rel3.str());
        writeFile(d.file("eval3/errors.csv"), err3.str());
        const CommandResult p3 = runCommand("calibrate --pair " + d.file("run3") + "," + d.file("eval3") + " --out " +
                                            d.file("p3.yaml") + " --json " + d.file("j/p3.json"));  // another folder
        ASSERT_EQ(p3.exit_code, 0) << p3.err;
        const nlohmann::json jp = nlohmann::json::parse(readFile(d.file("j/p3.json")))["paper_refit"];
        EXPECT_EQ(jp["C_t_factor"].get<double>(), 0.0) << jp;
        EXPECT_EQ(jp["C_N_factor"].get<double>(), 1.0) << jp;
        EXPECT_DOUBLE_EQ(jp["C_N"].get<double>(), 0.01);
        EXPECT_NEAR(jp["C_p"].get<double>(), 0.9405, 1e-12);
        EXPECT_NEAR(jp["C_r"].get<double>(), 0.00624338, 1e-8);
        EXPECT_EQ(jp["rotation_epochs"], 200);
        EXPECT_NE(readFile(d.file("p3.yaml")).find("# The paper's model refitted whole"), std::string::npos);
        // As the runs wrote it (factors 1), C_p sqrt(U) covers 95 % with C_p fitted, wider.
        const nlohmann::json row = nlohmann::json::parse(readFile(d.file("j/p3.json")))["rows"][0];
        EXPECT_DOUBLE_EQ(row["coverage"]["cp_sqrt_u_refit"].get<double>(), 0.95);
        EXPECT_LT(row["bound_over_error"]["cp_sqrt_u_refit"].get<double>(),
                  row["bound_over_error"]["cp_sqrt_u_fitted"].get<double>());
    }
    // The runs' own C_t and C_N come from run.json's config (odometry.paper): C_N is the
    // factor 1 times the run's 0.02.
    writeFile(d.file("run3/run.json"), R"({"config": {"odometry": {"paper": {"C_t": 2.0, "C_N": 0.02}}}})");
    ASSERT_EQ(runCommand("calibrate --quiet --pair " + d.file("run3") + "," + d.file("eval3") + " --out " +
                         d.file("p4.yaml") + " --json " + d.file("p4.json")).exit_code, 0);
    EXPECT_DOUBLE_EQ(nlohmann::json::parse(readFile(d.file("p4.json")))["paper_refit"]["C_N"].get<double>(), 0.02);
    const CommandResult four = runCommand("calibrate --floor 0.05 --pair " + pair + ",g,x --out " + d.file("m4.yaml"));
    EXPECT_EQ(four.exit_code, 2);
    EXPECT_NE(four.err.find("RUN_DIR,EVAL_DIR[,GROUP]"), std::string::npos) << four.err;
    // --model graph keeps the graph's radius in the written model.
    const CommandResult g = runCommand("calibrate --floor 0.05 --pair " + pair + " --model graph --out " + d.file("g.yaml"));
    ASSERT_EQ(g.exit_code, 0) << g.err;
    EXPECT_NE(readFile(d.file("g.yaml")).find("radius95_per_m: 0\n"), std::string::npos);
    // The fitted model is a config `run` accepts.
    const CommandResult cfg = runCommand("run x --config " + d.file("m.yaml") + " --print-config");
    ASSERT_EQ(cfg.exit_code, 0) << cfg.err;
    EXPECT_NE(cfg.out.find("radius95_scale: 0.47025"), std::string::npos) << cfg.out;
    EXPECT_NE(cfg.out.find("radius95_per_m: 0.222625"), std::string::npos) << cfg.out;
    // Without a model, default mode's radius carries the shipped calibration and paper mode's
    // is the graph's as it is, also when a YAML file switches the mode.
    const CommandResult def = runCommand("run x --print-config");
    EXPECT_NE(def.out.find("radius95_scale: 0.00675\n"), std::string::npos) << def.out;
    EXPECT_NE(def.out.find("radius95_per_m: 0.00792\n"), std::string::npos) << def.out;
    EXPECT_NE(def.out.find("radius95_floor_m: 0\n"), std::string::npos) << def.out;
    EXPECT_NE(def.out.find("radius95_moving_gain: 0.215\n"), std::string::npos) << def.out;
    writeFile(d.file("p.yaml"), "mode: paper\n");
    const CommandResult pap = runCommand("run x --config " + d.file("p.yaml") + " --print-config");
    EXPECT_NE(pap.out.find("radius95_scale: 1\n"), std::string::npos) << pap.out;
    const CommandResult pap2 = runCommand("run x --mode paper --print-config");
    EXPECT_NE(pap2.out.find("radius95_scale: 1\n"), std::string::npos) << pap2.out;
    EXPECT_NE(pap2.out.find("radius95_per_m: 0\n"), std::string::npos) << pap2.out;
    // A run that applied a scale already (run.json, as default mode's 0.00675 with radius95_per_m 0): the written
    // scale is for the graph's own radius (2 m / 0.5 = 4 m), 0.47025 x 0.5, so that `run --config`
    // takes it as is.
    writeFile(d.file("run/run.json"), R"({"config": {"radius95_scale": 0.5, "radius95_per_m": 0}})");
    const CommandResult sc = runCommand("calibrate --floor 0.05 --pair " + pair + " --out " + d.file("s.yaml"));
    ASSERT_EQ(sc.exit_code, 0) << sc.err;
    EXPECT_NE(readFile(d.file("s.yaml")).find("radius95_scale: 0.235125\n"), std::string::npos) << readFile(d.file("s.yaml"));
    EXPECT_NE(sc.out.find("1.000 -> 0.950 | 1.000 | 0.950 |"), std::string::npos) << sc.out;
    // A run whose radius is the drift model's (default mode's) has no graph radius to scale:
    // the drift model is still fitted, the scale is not, and --model graph is refused.
    writeFile(d.file("run/run.json"), R"({"config": {"radius95_scale": 1, "radius95_per_m": 0.01}})");
    const CommandResult dr = runCommand("calibrate --floor 0.05 --pair " + pair + " --out " + d.file("s2.yaml"));
    ASSERT_EQ(dr.exit_code, 0) << dr.err;
    const std::string y2 = readFile(d.file("s2.yaml"));
    EXPECT_NE(y2.find("# radius95_scale: not fitted"), std::string::npos) << y2;
    EXPECT_NE(y2.find("radius95_per_m: 0.222625\n"), std::string::npos) << y2;
    EXPECT_NE(dr.out.find("0.950 | 1.000 | - | 0.950 |"), std::string::npos) << dr.out;
    const CommandResult dg = runCommand("calibrate --floor 0.05 --pair " + pair + " --model graph --out " + d.file("s3.yaml"));
    EXPECT_EQ(dg.exit_code, 2);
    EXPECT_NE(dg.err.find("drift model"), std::string::npos) << dg.err;
    EXPECT_FALSE(std::filesystem::exists(d.file("s3.yaml")));
    std::filesystem::remove(d.file("run/run.json"));
    // The traffic gain. A second drive in traffic (1.6 moving vehicles a scan on average)
    // whose errors above the floor are exp(0.25 x 1.6) = e^0.4 times the first's: only gain
    // 0.25 makes the two GROUPs need the same per-metre rate, 0.222625 again. Left to 0 (--gain
    // 0) the rate is the pooled 95 % quantile, which the second drive's tail sets.
    std::filesystem::create_directories(d.file("run2"));
    std::filesystem::create_directories(d.file("eval2"));
    std::ostringstream rel2, err2;
    rel2 << "t,U_delta,U_t,U_N,U,reliability_m,radius95_m,iterations,converged,nvtl,matched_fraction,distance_m,"
            "moving_objects,moving_mean\n";
    err2 << "t,lateral_m,longitudinal_m,altitude_m,horizontal_m,error_3d_m\n";
    for (int i = 0; i < 100; ++i) {
        const double e = 0.01 * ((i * 37) % 100);
        rel2 << 0.1 * i << ",0,0,0,1,1,2,1,1,0,1,4,2,1.6\n";
        err2 << 0.1 * i << ",0,0,0,0," << std::setprecision(12) << (e > 0.05 ? 0.05 + (e - 0.05) * std::exp(0.4) : e) << "\n";
    }
    writeFile(d.file("run2/reliability.csv"), rel2.str());
    writeFile(d.file("eval2/errors.csv"), err2.str());
    const std::string pair2 = d.file("run2") + "," + d.file("eval2");
    const CommandResult gt = runCommand("calibrate --floor 0.05 --pair " + pair + ",calm --pair " + pair2 + ",busy --out " + d.file("t.yaml"));
    ASSERT_EQ(gt.exit_code, 0) << gt.err;
    const std::string yt = readFile(d.file("t.yaml"));
    EXPECT_NE(yt.find("radius95_moving_gain: 0.25\n"), std::string::npos) << yt;
    EXPECT_NE(yt.find("radius95_per_m: 0.222625\n"), std::string::npos) << yt;
    EXPECT_NE(gt.out.find("| group busy | fit, pooled | 100 |"), std::string::npos) << gt.out;
    EXPECT_EQ(count(gt.out, "| 0.950 |\n"), 5u) << gt.out;  // drift coverage: each run and group
    const CommandResult g0 = runCommand("calibrate --floor 0.05 --pair " + pair + ",calm --pair " + pair2 + ",busy --gain 0 --out " +
                                        d.file("t0.yaml"));
    ASSERT_EQ(g0.exit_code, 0) << g0.err;
    EXPECT_NE(readFile(d.file("t0.yaml")).find("radius95_moving_gain: 0\n"), std::string::npos);
    EXPECT_EQ(runCommand("calibrate --floor 0.05 --pair " + pair + " --gain much --out " + d.file("t1.yaml")).exit_code, 2);
    // A file without the needed column: exit 2 naming it.
    writeFile(d.file("eval/errors.csv"), "t,lateral_m\n0,1\n");
    const CommandResult bad = runCommand("calibrate --floor 0.05 --pair " + pair + " --out " + d.file("m2.yaml"));
    EXPECT_EQ(bad.exit_code, 2);
    EXPECT_NE(bad.err.find("has no column 'error_3d_m'"), std::string::npos) << bad.err;
    EXPECT_FALSE(std::filesystem::exists(d.file("m2.yaml")));
}
