// Sensor presets and the guess of the sensor from a scan.
#include <gtest/gtest.h>

#include <cmath>

#include "ndtslam/core/error.hpp"
#include "ndtslam/core/se3.hpp"
#include "ndtslam/io/point_cloud_io.hpp"
#include "ndtslam/odometry/sensor.hpp"
#include "test_util.hpp"

using namespace ndtslam;

namespace {

// A spinning sensor's scan of a 20 m cylinder: `rings` lasers evenly from lowest to highest
// elevation, 1000 firings a revolution.
PointCloud ringScan(int rings, double lowest_deg, double highest_deg, bool with_rings) {
    PointCloud c;
    for (int k = 0; k < rings; ++k) {
        const double e = deg2rad(lowest_deg + (highest_deg - lowest_deg) * k / (rings - 1));
        for (int a = 0; a < 1000; ++a) {
            const double az = 2.0 * kPi * a / 1000.0;
            c.points.emplace_back(float(20.0 * std::cos(az)), float(20.0 * std::sin(az)),
                                  float(20.0 * std::tan(e)));
            if (with_rings) c.ring.push_back(std::uint16_t(k));
        }
    }
    return c;
}

TEST(Sensor, KittiScanIsTheHdl64eAndKittisLayoutAddsItsCorrection) {
    const PointCloud scan = io::readPointCloud(test::dataPath("kitti00/seq/velodyne/000020.bin"));
    const odometry::SensorGuess in_kitti = odometry::guessSensor(scan, true);
    ASSERT_TRUE(in_kitti.found) << in_kitti.evidence;
    EXPECT_EQ(in_kitti.preset.name, "kitti");
    EXPECT_DOUBLE_EQ(in_kitti.preset.vertical_correction_deg, 0.22);
    EXPECT_EQ(in_kitti.preset.deskew_azimuth, -1);  // Velodyne heads spin clockwise
    const odometry::SensorGuess elsewhere = odometry::guessSensor(scan, false);
    EXPECT_EQ(elsewhere.preset.name, "hdl64e");
    EXPECT_DOUBLE_EQ(elsewhere.preset.vertical_correction_deg, 0.0);
}

TEST(Sensor, ElevationsAndRingCountsTellTheSensorsApart) {
    EXPECT_EQ(odometry::guessSensor(ringScan(32, -30.67, 10.67, false), false).preset.name, "hdl32e");
    EXPECT_EQ(odometry::guessSensor(ringScan(16, -15.0, 15.0, false), false).preset.name, "vlp16");
    EXPECT_EQ(odometry::guessSensor(ringScan(16, -15.0, 15.0, true), false).preset.name, "vlp16");
    // 64 rings over +-16.6 deg: the elevations alone are near the VLP-16's, the rings are not.
    EXPECT_EQ(odometry::guessSensor(ringScan(64, -16.6, 16.6, true), false).preset.name, "os1-64");
    // Nothing known spans -5 .. +5 deg; a handful of points tells nothing.
    const odometry::SensorGuess unknown = odometry::guessSensor(ringScan(8, -5, 5, false), false);
    EXPECT_FALSE(unknown.found);
    EXPECT_NE(unknown.evidence.find("no known sensor"), std::string::npos) << unknown.evidence;
    PointCloud few;
    few.points.emplace_back(10.0f, 0.0f, 0.0f);
    EXPECT_FALSE(odometry::guessSensor(few, false).found);
}

TEST(Sensor, PresetsLeaveWhatTheUserSetAlone) {
    odometry::OdometryConfig c;
    c.deskew_azimuth = 1;
    c.vertical_correction_deg = 0.5;
    odometry::applySensorPreset(odometry::sensorPreset("kitti"), {true, false, false}, c);
    EXPECT_EQ(c.deskew_azimuth, 1);  // the user's ccw stays
    EXPECT_DOUBLE_EQ(c.vertical_correction_deg, 0.22);
    EXPECT_DOUBLE_EQ(c.max_range, 120.0);
    EXPECT_THROW(odometry::sensorPreset("hdl128"), Error);
}

}  // namespace
