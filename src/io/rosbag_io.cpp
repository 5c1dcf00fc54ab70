// Reading ROS1 bags through librosbag_storage (Debian's ROS packages). Every ROS exception
// becomes an Error naming the bag.
#include "ndtslam/io/rosbag_io.hpp"

#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/NavSatFix.h>
#include <sensor_msgs/PointCloud2.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <set>

#include "ndtslam/core/error.hpp"
#include "ndtslam/io/navsatfix.hpp"
#include "ndtslam/io/pointcloud2.hpp"
#include "rosbag_guard.hpp"

// The header stamp of any stamped message without deserializing the rest: std_msgs/Header
// is serialized first (seq, stamp.sec, stamp.nsec). MD5 "*" makes rosbag accept any type.
namespace ndtslam::io::detail {
struct StampOnly {
    std::uint32_t seq = 0, sec = 0, nsec = 0;
};
}  // namespace ndtslam::io::detail

namespace ros::message_traits {
template <>
struct MD5Sum<ndtslam::io::detail::StampOnly> {
    static const char* value() { return "*"; }
    static const char* value(const ndtslam::io::detail::StampOnly&) { return "*"; }
};
template <>
struct DataType<ndtslam::io::detail::StampOnly> {
    static const char* value() { return "*"; }
    static const char* value(const ndtslam::io::detail::StampOnly&) { return "*"; }
};
template <>
struct Definition<ndtslam::io::detail::StampOnly> {
    static const char* value() { return ""; }
    static const char* value(const ndtslam::io::detail::StampOnly&) { return ""; }
};
}  // namespace ros::message_traits

namespace ros::serialization {
template <>
struct Serializer<ndtslam::io::detail::StampOnly> {
    template <typename Stream>
    static void read(Stream& s, ndtslam::io::detail::StampOnly& m) {
        s.next(m.seq);
        s.next(m.sec);
        s.next(m.nsec);
    }
};
}  // namespace ros::serialization

namespace ndtslam::io {

using detail::guarded;

namespace {

constexpr const char* kCloudType = "sensor_msgs/PointCloud2";

// The record structure of a v2.0 bag, walked before rosbag sees the file: rosbag allocates
// whatever a record header declares (fuzzing found a 90-byte file asking for 2.3 GB). Every
// top-level record must fit in the file, and a chunk may not claim to expand beyond 200 times
// its compressed size (16 MB at least, 1 GB at most).
void checkBagStructure(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    f.seekg(0, std::ios::end);
    const std::uint64_t size = std::uint64_t(f.tellg());
    std::uint64_t pos = 13;  // "#ROSBAG V2.0\n"
    auto u32 = [&](std::uint64_t at, std::uint32_t& v) {
        f.seekg(std::streamoff(at));
        unsigned char b[4];
        if (!f.read(reinterpret_cast<char*>(b), 4)) return false;
        v = std::uint32_t(b[0]) | std::uint32_t(b[1]) << 8 | std::uint32_t(b[2]) << 16 | std::uint32_t(b[3]) << 24;
        return true;
    };
    auto bad = [&](const std::string& what) {
        throw Error(path, "not a readable ROS bag: record at byte " + std::to_string(pos) + " " + what);
    };
    int records = 0;
    while (pos < size) {
        std::uint32_t hl = 0, dl = 0;
        if (pos + 4 > size || !u32(pos, hl)) bad("is cut off (truncated bag?)");
        if (pos + 4 + std::uint64_t(hl) + 4 > size) bad("declares a " + std::to_string(hl) + "-byte header beyond the end of the file (truncated?)");
        std::string header(hl, '\0');
        f.seekg(std::streamoff(pos + 4));
        f.read(header.data(), std::streamsize(hl));
        if (!u32(pos + 4 + hl, dl)) bad("is cut off");
        if (pos + 8 + std::uint64_t(hl) + dl > size) bad("declares " + std::to_string(dl) + " bytes of data beyond the end of the file (truncated?)");
        // Fields: uint32 length, then "name=value".
        int op = -1;
        std::uint64_t chunk_size = 0;
        for (std::size_t at = 0; at + 4 <= header.size();) {
            const auto* b = reinterpret_cast<const unsigned char*>(header.data() + at);
            const std::uint32_t fl = std::uint32_t(b[0]) | std::uint32_t(b[1]) << 8 | std::uint32_t(b[2]) << 16 | std::uint32_t(b[3]) << 24;
            if (at + 4 + std::uint64_t(fl) > header.size()) bad("has a header field beyond its header");
            const std::string field = header.substr(at + 4, fl);
            const auto eq = field.find('=');
            if (eq != std::string::npos) {
                const std::string name = field.substr(0, eq), value = field.substr(eq + 1);
                if (name == "op" && value.size() == 1) op = static_cast<unsigned char>(value[0]);
                if (name == "size" && value.size() == 4) {
                    const auto* v = reinterpret_cast<const unsigned char*>(value.data());
                    chunk_size = std::uint32_t(v[0]) | std::uint32_t(v[1]) << 8 | std::uint32_t(v[2]) << 16 | std::uint32_t(v[3]) << 24;
                }
            }
            at += 4 + fl;
        }
        if (op == 0x05 && (chunk_size > (1ull << 30) || chunk_size > std::max<std::uint64_t>(16ull << 20, 200ull * dl)))
            bad("is a chunk of " + std::to_string(dl) + " bytes claiming to expand to " + std::to_string(chunk_size));
        pos += 8 + std::uint64_t(hl) + dl;
        ++records;
    }
    if (records == 0) throw Error(path, "not a readable ROS bag: no records after the version line");
}

void openBag(rosbag::Bag& bag, const std::string& path) {
    if (!looksLikeBag(path)) {
        FILE* f = std::fopen(path.c_str(), "rb");
        if (!f) throw Error(path, "cannot open");
        std::fclose(f);
        throw Error(path, "not a ROS1 bag (no '#ROSBAG V2.0' header)");
    }
    checkBagStructure(path);
    bag.open(path, rosbag::bagmode::Read);
}

std::string listTopics(rosbag::Bag& bag) {
    rosbag::View all(bag);
    std::set<std::string> names;
    for (const rosbag::ConnectionInfo* c : all.getConnections()) names.insert(c->topic + " (" + c->datatype + ")");
    std::string s;
    for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
    return s.empty() ? "none" : s;
}

std::string typeOf(rosbag::Bag& bag, const std::string& path, const std::string& topic) {
    rosbag::View v(bag, rosbag::TopicQuery(topic));
    const auto conns = v.getConnections();
    if (conns.empty()) throw Error(path, "has no topic '" + topic + "'; topics: " + listTopics(bag));
    return conns.front()->datatype;
}

void expectType(rosbag::Bag& bag, const std::string& path, const std::string& topic, const std::string& type) {
    const std::string t = typeOf(bag, path, topic);
    if (t != type) throw Error(path, "topic '" + topic + "' has type " + t + ", expected " + type);
}

double stampOr(const ros::Time& stamp, const ros::Time& received) {
    return stamp.isZero() ? received.toSec() : stamp.toSec();
}

class BagSequence : public ScanSequence {
public:
    BagSequence(const std::string& path, const BagScanOptions& o) : path_(path) {
        openBag(bag_, path);
        topic_ = o.topic;
        if (topic_.empty()) {
            rosbag::View all(bag_);
            std::set<std::string> clouds;
            for (const rosbag::ConnectionInfo* c : all.getConnections())
                if (c->datatype == kCloudType) clouds.insert(c->topic);
            if (clouds.empty()) throw Error(path, "has no sensor_msgs/PointCloud2 topic; topics: " + listTopics(bag_));
            if (clouds.size() > 1) {
                std::string s;
                for (const auto& c : clouds) s += (s.empty() ? "" : ", ") + c;
                throw Error(path, "has several PointCloud2 topics, choose one with --topic: " + s);
            }
            topic_ = *clouds.begin();
        }
        expectType(bag_, path, topic_, kCloudType);
        view_ = std::make_unique<rosbag::View>(bag_, rosbag::TopicQuery(topic_));
        // MessageInstance is not assignable: sort indices into the bag's order.
        std::vector<rosbag::MessageInstance> in_bag;
        std::vector<std::pair<double, std::size_t>> all;
        for (const rosbag::MessageInstance& m : *view_) {
            const auto s = m.instantiate<detail::StampOnly>();
            if (!s) throw Error(path, "message on '" + topic_ + "' has no header");
            all.push_back({stampOr(ros::Time(s->sec, s->nsec), m.getTime()), in_bag.size()});
            in_bag.push_back(m);
        }
        if (all.empty()) throw Error(path, "topic '" + topic_ + "' holds no messages");
        // Receive order may differ from stamp order (several drivers, bag merges).
        std::stable_sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
        for (std::size_t k = 1; k < all.size(); ++k)
            if (!(all[k].first > all[k - 1].first))
                throw Error(path, "two scans on '" + topic_ + "' have the same stamp " + std::to_string(all[k].first));
        for (const auto& [t, k] : all) {
            times_.push_back(t);
            messages_.push_back(in_bag[k]);
        }
    }
    std::size_t size() const override { return messages_.size(); }
    double time(std::size_t i) const override { return times_[i]; }
    std::string name(std::size_t i) const override {
        return path_ + ":" + topic_ + "#" + std::to_string(i);
    }
    PointCloud load(std::size_t i) const override { return decode(i, nullptr); }

    // The first scan tells which per-point fields the topic carries; a time field that cannot
    // be used is said once, in the warnings, rather than per scan.
    void describeFields() {
        PointCloud2Info info;
        decode(0, &info);
        if (!info.time_note.empty())
            warnings.push_back(path_ + ": " + info.time_note +
                               " (scans are deskewed as if they had no times)");
        time_field = info.time_field;
        ring_field = info.ring_field;
    }

private:
    PointCloud decode(std::size_t i, PointCloud2Info* info) const {
        return guarded(name(i), [&] {
            const auto msg = messages_[i].instantiate<sensor_msgs::PointCloud2>();
            if (!msg) throw Error(name(i), "is not a sensor_msgs/PointCloud2");
            return decodePointCloud2(viewOf(*msg), times_[i], name(i), info);
        });
    }

    std::string path_, topic_;
    mutable rosbag::Bag bag_;
    std::unique_ptr<rosbag::View> view_;
    std::vector<rosbag::MessageInstance> messages_;
    std::vector<double> times_;
};

}  // namespace

bool rosbagSupported() { return true; }

std::vector<BagTopic> bagTopics(const std::string& path) {
    return guarded(path, [&] {
        rosbag::Bag bag;
        openBag(bag, path);
        rosbag::View all(bag);
        std::map<std::string, BagTopic> topics;
        for (const rosbag::ConnectionInfo* c : all.getConnections()) {
            BagTopic& t = topics[c->topic];
            t.name = c->topic;
            t.type = c->datatype;
        }
        for (auto& [name, t] : topics) {
            rosbag::View v(bag, rosbag::TopicQuery(name));
            t.messages = v.size();
            if (t.messages > 0) {
                t.t0 = v.getBeginTime().toSec();
                t.t1 = v.getEndTime().toSec();
            }
        }
        std::vector<BagTopic> out;
        for (auto& [name, t] : topics) out.push_back(t);
        return out;
    });
}

std::unique_ptr<ScanSequence> openBagSequence(const std::string& path, const BagScanOptions& options) {
    return guarded(path, [&] {
        auto seq = std::make_unique<BagSequence>(path, options);
        seq->describeFields();
        return std::unique_ptr<ScanSequence>(std::move(seq));
    });
}

namespace {
std::vector<GnssFix> fixesFrom(rosbag::Bag& bag, const std::string& path, const std::string& topic) {
    expectType(bag, path, topic, "sensor_msgs/NavSatFix");
    rosbag::View v(bag, rosbag::TopicQuery(topic));
    std::vector<GnssFix> fixes;
    for (const rosbag::MessageInstance& m : v) {
        const auto f = m.instantiate<sensor_msgs::NavSatFix>();
        if (!f) throw Error(path, "message on '" + topic + "' is not a sensor_msgs/NavSatFix");
        if (const auto g = gnssFixOf(*f, stampOr(f->header.stamp, m.getTime()))) fixes.push_back(*g);
    }
    std::stable_sort(fixes.begin(), fixes.end(), [](const GnssFix& a, const GnssFix& b) { return a.t < b.t; });
    if (fixes.empty()) throw Error(path, "topic '" + topic + "' holds no valid fixes");
    return fixes;
}

Trajectory posesFrom(rosbag::Bag& bag, const std::string& path, const std::string& topic) {
    expectType(bag, path, topic, "nav_msgs/Odometry");
    rosbag::View v(bag, rosbag::TopicQuery(topic));
    Trajectory tr;
    for (const rosbag::MessageInstance& m : v) {
        const auto o = m.instantiate<nav_msgs::Odometry>();
        if (!o) throw Error(path, "message on '" + topic + "' is not a nav_msgs/Odometry");
        const auto& p = o->pose.pose.position;
        const auto& q = o->pose.pose.orientation;
        Eigen::Quaterniond qq(q.w, q.x, q.y, q.z);
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || !(qq.norm() > 0.5))
            throw Error(path, "topic '" + topic + "' has a pose with NaN or a zero quaternion");
        StampedPose s;
        s.t = stampOr(o->header.stamp, m.getTime());
        s.T.linear() = qq.normalized().toRotationMatrix();
        s.T.translation() = Eigen::Vector3d(p.x, p.y, p.z);
        tr.push_back(s);
    }
    std::stable_sort(tr.begin(), tr.end(), [](const StampedPose& a, const StampedPose& b) { return a.t < b.t; });
    if (tr.empty()) throw Error(path, "topic '" + topic + "' holds no messages");
    checkMonotonic(path + ":" + topic, tr);
    return tr;
}

}  // namespace

std::vector<GnssFix> readBagNavSatFix(const std::string& path, const std::string& topic) {
    return guarded(path, [&] {
        rosbag::Bag bag;
        openBag(bag, path);
        return fixesFrom(bag, path, topic);
    });
}

Trajectory readBagOdometry(const std::string& path, const std::string& topic) {
    return guarded(path, [&] {
        rosbag::Bag bag;
        openBag(bag, path);
        return posesFrom(bag, path, topic);
    });
}

BagGroundTruth readBagGroundTruth(const std::string& path, const std::string& topic) {
    return guarded(path, [&] {
        rosbag::Bag bag;  // opened once: a drive's bag holds the clouds too
        openBag(bag, path);
        BagGroundTruth gt;
        gt.topic = topic;
        if (gt.topic.empty()) {
            std::set<std::string> found;
            rosbag::View all(bag);
            for (const rosbag::ConnectionInfo* c : all.getConnections())
                if (c->datatype == "sensor_msgs/NavSatFix" || c->datatype == "nav_msgs/Odometry") found.insert(c->topic);
            if (found.size() != 1) {
                std::string list;
                for (const auto& f : found) list += (list.empty() ? "" : ", ") + f;
                throw Error(path, found.empty() ? "has no NavSatFix or Odometry topic for ground truth"
                                                : "has several ground-truth topics, choose one with --gt-topic: " + list);
            }
            gt.topic = *found.begin();
        }
        gt.type = typeOf(bag, path, gt.topic);
        if (gt.type == "sensor_msgs/NavSatFix") gt.fixes = fixesFrom(bag, path, gt.topic);
        else if (gt.type == "nav_msgs/Odometry") gt.poses = posesFrom(bag, path, gt.topic);
        else
            throw Error(path, "topic '" + gt.topic + "' has type " + gt.type +
                                  ", expected sensor_msgs/NavSatFix or nav_msgs/Odometry");
        return gt;
    });
}

}  // namespace ndtslam::io
