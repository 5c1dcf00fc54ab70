// The node's parameters; the run configuration through the library's YAML reader, so that
// the keys, defaults and messages are `ndtslam run --config`'s.
#include "node_params.hpp"

#include <ros/param.h>
#include <yaml-cpp/yaml.h>

#include <fstream>
#include <set>
#include <sstream>

#include "ndtslam/core/error.hpp"
#include "ndtslam/core/se3.hpp"
#include "ndtslam/pipeline/config_yaml.hpp"

namespace ndtslam::ros_node {

namespace {

const std::set<std::string>& nodeKeys() {
    static const std::set<std::string> keys = {
        "points_topic", "gnss_topic", "map_frame", "odom_frame", "base_frame", "sensor_frame", "base_to_sensor", "tf_timeout_s", "queue_size", "map_voxel", "map_period_s", "map_max_points",
        "publish_tf", "output_dir", "config", "sensor"};
    return keys;
}

YAML::Node yamlOf(const XmlRpc::XmlRpcValue& v) {
    XmlRpc::XmlRpcValue x = v;  // the accessors are not const
    switch (x.getType()) {
        case XmlRpc::XmlRpcValue::TypeBoolean: return YAML::Node(static_cast<bool>(x));
        case XmlRpc::XmlRpcValue::TypeInt: return YAML::Node(static_cast<int>(x));
        case XmlRpc::XmlRpcValue::TypeDouble: return YAML::Node(static_cast<double>(x));
        case XmlRpc::XmlRpcValue::TypeString: return YAML::Node(static_cast<std::string>(x));
        case XmlRpc::XmlRpcValue::TypeArray: {
            YAML::Node list(YAML::NodeType::Sequence);
            for (int i = 0; i < x.size(); ++i) list.push_back(yamlOf(x[i]));
            return list;
        }
        case XmlRpc::XmlRpcValue::TypeStruct: {
            YAML::Node map(YAML::NodeType::Map);
            for (auto it = x.begin(); it != x.end(); ++it) map[it->first] = yamlOf(it->second);
            return map;
        }
        default: throw Error("ROS parameter", "has a type the run configuration has no use for");
    }
}

// `over`'s keys set into `base`, nested maps merged.
void overlay(YAML::Node base, const YAML::Node& over) {
    for (const auto& kv : over) {
        const std::string key = kv.first.as<std::string>();
        if (kv.second.IsMap() && base[key] && base[key].IsMap()) overlay(base[key], kv.second);
        else base[key] = kv.second;
    }
}

template <class T>
T param(const XmlRpc::XmlRpcValue& all, const std::string& key, T fallback) {
    XmlRpc::XmlRpcValue x = all;
    if (x.getType() != XmlRpc::XmlRpcValue::TypeStruct || !x.hasMember(key)) return fallback;
    try {
        return yamlOf(x[key]).as<T>();
    } catch (const YAML::Exception&) {
        throw Error("~" + key, "has the wrong type");
    }
}

void readRunConfig(const XmlRpc::XmlRpcValue& all, const std::string& ns, NodeParams& p) {
    YAML::Node config(YAML::NodeType::Map);
    const std::string file = param<std::string>(all, "config", "");
    if (!file.empty()) {
        std::ifstream f(file);
        if (!f) throw Error(file, "cannot read (~config)");
        try {
            config = YAML::Load(f);
        } catch (const YAML::Exception& e) {
            throw Error(file, std::string("is not YAML: ") + e.what());
        }
        if (!config.IsMap()) config = YAML::Node(YAML::NodeType::Map);
    }
    YAML::Node params = all.getType() == XmlRpc::XmlRpcValue::TypeStruct ? yamlOf(all) : YAML::Node();
    YAML::Node run_keys(YAML::NodeType::Map);
    for (const auto& kv : params) {
        const std::string key = kv.first.as<std::string>();
        if (!nodeKeys().count(key)) run_keys[key] = kv.second;
    }
    overlay(config, run_keys);
    std::ostringstream text;
    text << config;
    pipeline::LoadedConfig loaded = pipeline::configFromYaml(text.str() == "{}" ? "" : text.str(),
                                                             file.empty() ? "ROS parameters " + ns : file);
    pipeline::resolveThreads(loaded);
    pipeline::validateConfig(loaded.config, file);
    p.options.slam = loaded.config;
    p.options.user = pipeline::keysSetByConfig(loaded);
}

Eigen::Isometry3d extrinsicOf(const std::string& text) {
    std::vector<double> v;
    std::stringstream s(text);
    for (std::string item; std::getline(s, item, ',');) {
        try {
            v.push_back(std::stod(item));
        } catch (const std::exception&) {
            throw Error("~base_to_sensor", "expected x,y,z,roll,pitch,yaw (m, deg), got '" + text + "'");
        }
    }
    if (v.size() != 6) throw Error("~base_to_sensor", "expected 6 numbers x,y,z,roll,pitch,yaw, got '" + text + "'");
    return poseFromXYZRPY(v[0], v[1], v[2], deg2rad(v[3]), deg2rad(v[4]), deg2rad(v[5]));
}

}  // namespace

NodeParams readNodeParams(const ros::NodeHandle& pnh) {
    NodeParams p;
    XmlRpc::XmlRpcValue all;
    if (!ros::param::get(pnh.getNamespace(), all)) all = XmlRpc::XmlRpcValue();
    p.points_topic = param(all, "points_topic", p.points_topic);
    p.gnss_topic = param(all, "gnss_topic", p.gnss_topic);
    p.map_frame = param(all, "map_frame", p.map_frame);
    p.odom_frame = param(all, "odom_frame", p.odom_frame);
    p.base_frame = param(all, "base_frame", p.base_frame);
    p.sensor_frame = param(all, "sensor_frame", p.sensor_frame);
    const std::string extrinsic = param<std::string>(all, "base_to_sensor", "");
    p.extrinsic_given = !extrinsic.empty();
    if (p.extrinsic_given) p.T_base_sensor = extrinsicOf(extrinsic);
    p.tf_timeout_s = param(all, "tf_timeout_s", p.tf_timeout_s);
    if (!(p.tf_timeout_s >= 0.0)) throw Error("~tf_timeout_s", "must be >= 0 s");
    p.queue_size = param(all, "queue_size", p.queue_size);
    if (p.queue_size < 1) throw Error("~queue_size", "must be at least 1");
    p.map_voxel = param(all, "map_voxel", p.map_voxel);
    if (!(p.map_voxel > 0.0)) throw Error("~map_voxel", "must be positive metres");
    p.map_period_s = param(all, "map_period_s", p.map_period_s);
    p.map_max_points = param(all, "map_max_points", p.map_max_points);
    if (p.map_max_points < 1) throw Error("~map_max_points", "must be at least 1");
    p.publish_tf = param(all, "publish_tf", p.publish_tf);
    p.output_dir = param(all, "output_dir", p.output_dir);
    p.options.sensor = param<std::string>(all, "sensor", "auto");
    readRunConfig(all, pnh.getNamespace(), p);
    return p;
}

}  // namespace ndtslam::ros_node
