// Writing ROS1 bags (the simulator's --bag) through librosbag_storage: PointCloud2 scans with
// per-point times and NavSatFix fixes, staged in a .partial file and renamed when closed.
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <sensor_msgs/NavSatFix.h>
#include <sensor_msgs/PointCloud2.h>

#include <cstdio>
#include <cstring>

#include "ndtslam/io/rosbag_io.hpp"
#include "rosbag_guard.hpp"

namespace ndtslam::io {

using detail::guarded;

struct BagWriter::Impl {
    rosbag::Bag bag;
    std::string staged;
    bool open = false;
    std::uint32_t seq = 0;
};

BagWriter::BagWriter(const std::string& path) : impl_(std::make_unique<Impl>()), path_(path) {
    impl_->staged = path + ".partial";
    guarded(path, [&] {
        impl_->bag.open(impl_->staged, rosbag::bagmode::Write);
        impl_->bag.setCompression(rosbag::compression::LZ4);
        impl_->open = true;
        return 0;
    });
}

BagWriter::~BagWriter() {
    if (!impl_->open) return;
    try {
        impl_->bag.close();
    } catch (...) {
    }
    std::remove(impl_->staged.c_str());
}

void BagWriter::writeCloud(const std::string& topic, double stamp, const PointCloud& c,
                           const std::string& frame_id) {
    sensor_msgs::PointCloud2 m;
    m.header.stamp = ros::Time(stamp);
    m.header.seq = impl_->seq++;
    m.header.frame_id = frame_id;
    m.height = 1;
    m.width = std::uint32_t(c.size());
    const bool with_t = c.hasTime();
    const char* names[] = {"x", "y", "z", "intensity", "time"};
    const int nf = with_t ? 5 : 4;
    for (int f = 0; f < nf; ++f) {
        sensor_msgs::PointField pf;
        pf.name = names[f];
        pf.offset = std::uint32_t(4 * f);
        pf.datatype = sensor_msgs::PointField::FLOAT32;
        pf.count = 1;
        m.fields.push_back(pf);
    }
    m.is_bigendian = false;
    m.point_step = std::uint32_t(4 * nf);
    m.row_step = m.point_step * m.width;
    m.is_dense = true;
    m.data.resize(std::size_t(m.row_step));
    for (std::size_t k = 0; k < c.size(); ++k) {
        const float v[5] = {c.points[k].x(), c.points[k].y(), c.points[k].z(),
                            c.hasIntensity() ? c.intensity[k] : 0.0f, with_t ? c.time[k] : 0.0f};
        std::memcpy(m.data.data() + k * m.point_step, v, m.point_step);
    }
    guarded(path_, [&] {
        impl_->bag.write(topic, m.header.stamp, m);
        return 0;
    });
}

void BagWriter::writeFix(const std::string& topic, const GnssFix& g) {
    sensor_msgs::NavSatFix m;
    m.header.stamp = ros::Time(g.t);
    m.header.frame_id = "gnss";
    m.status.status = sensor_msgs::NavSatStatus::STATUS_FIX;
    m.status.service = sensor_msgs::NavSatStatus::SERVICE_GPS;
    m.latitude = g.lat;
    m.longitude = g.lon;
    m.altitude = g.h;
    if (g.sd_e && g.sd_n && g.sd_u) {
        m.position_covariance = {*g.sd_e * *g.sd_e, 0, 0, 0, *g.sd_n * *g.sd_n, 0, 0, 0,
                                 *g.sd_u * *g.sd_u};
        m.position_covariance_type = sensor_msgs::NavSatFix::COVARIANCE_TYPE_DIAGONAL_KNOWN;
    }
    guarded(path_, [&] {
        impl_->bag.write(topic, m.header.stamp, m);
        return 0;
    });
}

void BagWriter::writeOdometry(const std::string& topic, double stamp, const Eigen::Isometry3d& pose,
                              const std::string& frame_id, const std::string& child_frame_id) {
    nav_msgs::Odometry m;
    m.header.stamp = ros::Time(stamp);
    m.header.frame_id = frame_id;
    m.child_frame_id = child_frame_id;
    const Eigen::Quaterniond q(pose.linear());
    m.pose.pose.position.x = pose.translation().x();
    m.pose.pose.position.y = pose.translation().y();
    m.pose.pose.position.z = pose.translation().z();
    m.pose.pose.orientation.x = q.x();
    m.pose.pose.orientation.y = q.y();
    m.pose.pose.orientation.z = q.z();
    m.pose.pose.orientation.w = q.w();
    guarded(path_, [&] {
        impl_->bag.write(topic, m.header.stamp, m);
        return 0;
    });
}

void BagWriter::close() {
    guarded(path_, [&] {
        impl_->bag.close();
        impl_->open = false;
        if (std::rename(impl_->staged.c_str(), path_.c_str()) != 0) {
            std::remove(impl_->staged.c_str());
            throw Error(path_, "cannot move into place");
        }
        return 0;
    });
}

}  // namespace ndtslam::io
