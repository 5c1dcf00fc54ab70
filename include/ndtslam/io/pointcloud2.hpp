#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "ndtslam/core/point_cloud.hpp"

namespace ndtslam::io {

// The layout of a sensor_msgs/PointCloud2, without ROS: decoding is plain C++ so that it can
// be tested on hand-made buffers and reused by any reader.
struct PointField2 {
    std::string name;
    std::uint32_t offset = 0;
    std::uint8_t datatype = 0;  // sensor_msgs/PointField: INT8=1 UINT8 INT16 UINT16 INT32 UINT32 FLOAT32 FLOAT64=8
    std::uint32_t count = 1;
};

struct PointCloud2View {
    std::uint32_t height = 0, width = 0, point_step = 0, row_step = 0;
    bool is_bigendian = false;
    std::vector<PointField2> fields;
    const std::uint8_t* data = nullptr;
    std::size_t data_size = 0;
};

struct PointCloud2Info {
    std::size_t points_in_message = 0;  // height x width
    std::size_t dropped_nonfinite = 0;  // NaN padding of organized clouds, invalid returns
    std::string intensity_field, time_field;  // empty when absent (or time unusable)
    std::string ring_field;  // empty when absent
    std::string time_note;  // why a time field was ignored, if it was
};

// The view of a sensor_msgs::PointCloud2 (any type with its fields: a bag's or a subscriber's
// message), without copying the data.
template <class Msg>
PointCloud2View viewOf(const Msg& msg) {
    PointCloud2View v;
    v.height = msg.height;
    v.width = msg.width;
    v.point_step = msg.point_step;
    v.row_step = msg.row_step;
    v.is_bigendian = msg.is_bigendian != 0;
    for (const auto& f : msg.fields) v.fields.push_back({f.name, f.offset, f.datatype, f.count});
    v.data = msg.data.data();
    v.data_size = msg.data.size();
    return v;
}

// x, y, z (any numeric type) are required; intensity from "intensity", "i" or "reflectivity";
// per-point time from "time", "t", "timestamp", "time_stamp", "offset_time" or "ts", stored
// as seconds relative to `stamp` (the header's time): float32 and small float64 values are
// seconds relative to the stamp (Velodyne, Hesai relative), float64 values above 1e6 are
// absolute seconds (Hesai), integer values are nanoseconds (Ouster `t`, Livox `offset_time`).
// A time field that is constant over the scan, spans more than 0.25 s (one sweep) or lies
// further than that from the stamp is ignored (time_note says why). A ring field ("ring",
// "channel", "laser_id" or "line") is kept per point.
// Throws Error naming `where` for a layout that does not fit the data.
PointCloud decodePointCloud2(const PointCloud2View& msg, double stamp, const std::string& where,
                             PointCloud2Info* info = nullptr);

}  // namespace ndtslam::io
