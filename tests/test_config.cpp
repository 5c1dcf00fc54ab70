// The run configuration: header defaults are default mode, paper mode is the paper's settings,
// the nested YAML reads back what it prints, key by key, and old flat keys name their new key.
#include <gtest/gtest.h>

#include <sstream>

#include "ndtslam/core/error.hpp"
#include "ndtslam/pipeline/config_yaml.hpp"

using namespace ndtslam;

namespace {

std::string errorOf(const std::string& yaml) {
    try {
        pipeline::configFromYaml(yaml, "c.yaml");
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

// `key: value` as nested YAML (a.b.c -> a: {b: {c: value}}).
std::string nested(const std::string& key, const std::string& value) {
    std::string text, close;
    std::size_t from = 0;
    for (std::size_t dot; (dot = key.find('.', from)) != std::string::npos; from = dot + 1) {
        text += key.substr(from, dot - from) + ": {";
        close += "}";
    }
    return text + key.substr(from) + ": " + value + close + "\n";
}

}  // namespace

TEST(Config, PaperPresetIsThePapersPipeline) {
    const graph::SlamConfig p = graph::SlamConfig::paperMode();
    EXPECT_EQ(p.odometry.mode, odometry::Mode::Paper);
    EXPECT_EQ(p.odometry.ndt.neighbors, ndt::NeighborSearch::Radius);  // PCL's NDT
    EXPECT_EQ(p.odometry.resolutions, std::vector<double>{2.0});       // one 2 m level
    EXPECT_DOUBLE_EQ(p.odometry.ndt.transformation_epsilon, 0.01);     // PCL's defaults
    EXPECT_DOUBLE_EQ(p.odometry.ndt.step_size, 0.1);
    EXPECT_FALSE(p.loop.enabled);  // consecutive NDT edges only
    EXPECT_FALSE(p.odometry.ground.enabled);
    EXPECT_FALSE(p.odometry.remove_moving);
    EXPECT_FALSE(p.odometry.remap_degenerate);
    EXPECT_FALSE(p.odometry.deskew_times);
    EXPECT_EQ(p.edge_model, graph::EdgeModel::Paper);  // eq 8-10
    EXPECT_DOUBLE_EQ(p.radius95_per_m, 0.0);           // the graph's radius as it is
    EXPECT_DOUBLE_EQ(p.radius95_scale, 1.0);
}

TEST(Config, HeaderDefaultsAreDefaultMode) {
    const graph::SlamConfig d{};
    EXPECT_EQ(pipeline::configToYaml(d),
              pipeline::configToYaml(graph::SlamConfig::forMode(odometry::Mode::Default)));
    EXPECT_EQ(d.odometry.mode, odometry::Mode::Default);
    EXPECT_TRUE(d.loop.enabled);
    EXPECT_TRUE(d.odometry.ground.enabled);
    EXPECT_GT(d.radius95_per_m, 0.0);  // the calibrated drift model
    // What one-off matching uses is not changed by the odometry's own settings.
    EXPECT_DOUBLE_EQ(ndt::NdtConfig{}.transformation_epsilon, 0.01);
}

TEST(Config, PrintedYamlReadsBackInBothModes) {
    for (const odometry::Mode m : {odometry::Mode::Default, odometry::Mode::Paper}) {
        const std::string printed = pipeline::configToYaml(graph::SlamConfig::forMode(m));
        const pipeline::LoadedConfig back = pipeline::configFromYaml(printed, "printed");
        EXPECT_EQ(pipeline::configToYaml(back.config), printed);
        EXPECT_EQ(back.keys.size(), pipeline::configKeys().size());  // every key, `mode` too
    }
}

// Each key alone, set to its paper-mode value on default mode, changes one printed line, its
// own: reader and writer agree for every key, and no key writes another's field.
TEST(Config, EachKeyReadsIntoItsOwnField) {
    auto lines = [](const std::string& text) {
        std::vector<std::string> out;
        std::stringstream ss(text);
        for (std::string l; std::getline(ss, l);) out.push_back(l);
        return out;
    };
    const std::vector<std::string> base = lines(pipeline::configToYaml(graph::SlamConfig{}));
    int differing = 0;
    for (const pipeline::ConfigKey& k : pipeline::configKeys()) {
        if (k.key == "mode" || k.default_value == k.paper_value) continue;
        ++differing;
        const pipeline::LoadedConfig c =
            pipeline::configFromYaml(nested(k.key, k.paper_value), "one");
        EXPECT_EQ(c.keys, std::set<std::string>{k.key});
        const std::vector<std::string> now = lines(pipeline::configToYaml(c.config));
        ASSERT_EQ(now.size(), base.size()) << k.key;
        std::vector<std::string> changed;
        for (std::size_t i = 0; i < now.size(); ++i)
            if (now[i] != base[i]) changed.push_back(now[i]);
        const std::string leaf = k.key.substr(k.key.rfind('.') + 1);
        ASSERT_EQ(changed.size(), 1u) << k.key;
        EXPECT_EQ(changed[0].substr(changed[0].find_first_not_of(' ')),
                  leaf + ": " + k.paper_value);
    }
    EXPECT_GE(differing, 15);  // the presets differ in many keys
}

TEST(Config, ModeArgumentWinsOverTheFilesMode) {
    const auto c = pipeline::configFromYaml("mode: paper\nodometry: {voxel: 0.3}\n", "c.yaml",
                                            odometry::Mode::Default);
    EXPECT_EQ(c.config.odometry.mode, odometry::Mode::Default);
    EXPECT_TRUE(c.config.loop.enabled);  // default mode's preset, refined by the file
    EXPECT_DOUBLE_EQ(c.config.odometry.voxel, 0.3);
    const auto f = pipeline::configFromYaml("mode: paper\n", "c.yaml");
    EXPECT_FALSE(f.config.loop.enabled);
}

TEST(Config, ErrorsNameTheFileAndTheKey) {
    EXPECT_EQ(errorOf("voxle: 0.3\n"),
              "c.yaml: unknown key 'voxle' (see ndtslam run --print-config)");
    EXPECT_NE(errorOf("odometry: {ndt: {step: 1}}\n").find("unknown key 'odometry.ndt.step'"),
              std::string::npos);
    EXPECT_NE(errorOf("odometry: 3\n").find("key 'odometry': expected a map"), std::string::npos);
    EXPECT_NE(errorOf("odometry: {voxel: abc}\n").find("key 'odometry.voxel': bad value"),
              std::string::npos);
    EXPECT_NE(errorOf("odometry: {deskew_azimuth: up}\n").find("odometry.deskew_azimuth"),
              std::string::npos);
    EXPECT_NE(errorOf("mode: fast\n").find("key 'mode'"), std::string::npos);
    EXPECT_NE(errorOf("- a\n- b\n").find("expected a map"), std::string::npos);
    EXPECT_NE(errorOf("a: [1\n").find("not valid YAML"), std::string::npos);
}

TEST(Config, FlatKeysOfTheEarlierLayoutNameTheirNestedKey) {
    const std::vector<std::pair<std::string, std::string>> moved = {
        {"voxel", "odometry.voxel"},
        {"deskew", "odometry.deskew_azimuth"},
        {"loops", "loop.enabled"},
        {"loop_min_travel", "loop.min_travel"},
        {"ground", "odometry.ground.enabled"},
        {"ground_cell", "odometry.ground.cell"},
        {"ndt_ground_band", "odometry.ground.ndt_ground_band"},
        {"neighbors", "odometry.ndt.neighbors"},
        {"C_p", "odometry.paper.C_p"},
        {"degenerate_ratio_t", "odometry.degenerate.t"},
        {"gnss_max_gap", "gnss.max_gap"}};
    for (const auto& [flat, key] : moved)
        EXPECT_NE(errorOf(flat + ": 1\n").find("key '" + flat + "' is now '" + key + "'"),
                  std::string::npos)
            << flat << ": " << errorOf(flat + ": 1\n");
}

TEST(Config, ValidationNamesTheNestedKey) {
    graph::SlamConfig c;
    c.odometry.ground.cell = 0.0;
    try {
        pipeline::validateConfig(c, "c.yaml");
        FAIL() << "accepted a zero ground cell";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("c.yaml: odometry.ground.cell"), std::string::npos)
            << e.what();
    }
    EXPECT_NO_THROW(pipeline::validateConfig(graph::SlamConfig{}, ""));
    EXPECT_NO_THROW(pipeline::validateConfig(graph::SlamConfig::paperMode(), ""));
}
