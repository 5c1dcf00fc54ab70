#include "ndtslam/sim/lidar.hpp"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <string>

#include "ndtslam/core/error.hpp"
#include "ndtslam/core/se3.hpp"
#include "ndtslam/sim/sensor_model.hpp"

namespace ndtslam::sim {

namespace {

// A vehicle of one type in its own frame (x forward, z up, origin on the ground): boxes for
// body and cabin are enough for a LiDAR at 10-100 m.
Mesh vehicleMesh(const VehicleType& t, int index) {
    Mesh m;
    const double L = t.length, W = t.width, H = t.height;
    switch (index) {
        case 0:  // car: body and a narrower cabin set back
            m.addCar(Eigen::Vector3d::Zero(), 0.0, L, W, H);
            break;
        case 2:  // truck: cab and cargo box
            m.addBox({L / 2 - 1.1, 0, 0.4 + 1.3}, {2.2, W, 2.6});
            m.addBox({-1.2, 0, 0.9 + (H - 0.9) / 2}, {L - 2.4, W, H - 0.9});
            break;
        default:  // van, double-decker bus
            m.addBox({0, 0, 0.3 + (H - 0.3) / 2}, {L, W, H - 0.3});
    }
    m.reflectivity = 0.6f;
    return m;
}

void checkDevice(RTCDevice dev, const char* what) {
    const RTCError e = rtcGetDeviceError(dev);
    if (e != RTC_ERROR_NONE) throw Error("embree", std::string(what) + " failed (error " + std::to_string(int(e)) + ")");
}

unsigned attachMesh(RTCDevice dev, RTCScene scene, const Mesh& mesh) {
    RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                          3 * sizeof(float), mesh.vertices.size()));
    auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                               3 * sizeof(unsigned), mesh.triangles.size()));
    checkDevice(dev, "geometry buffer");
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
        for (int c = 0; c < 3; ++c) v[3 * i + std::size_t(c)] = mesh.vertices[i][c];
    for (std::size_t i = 0; i < mesh.triangles.size(); ++i)
        for (int c = 0; c < 3; ++c) idx[3 * i + std::size_t(c)] = unsigned(mesh.triangles[i][c]);
    rtcCommitGeometry(g);
    const unsigned id = rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
    return id;
}

void setTransform(RTCGeometry inst, unsigned step, const Eigen::Isometry3d& T) {
    Eigen::Matrix4f m = T.matrix().cast<float>();
    rtcSetGeometryTransform(inst, step, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, m.data());
}

}  // namespace

struct LidarSimulator::Impl {
    const Scenario& sc;
    RTCDevice device = nullptr;
    RTCScene city = nullptr;
    std::vector<RTCScene> prototypes;
    float reflectivity[3] = {0, 0, 0};  // ground, structures, props
    LaserTable lasers;
    // Per laser, once: cosine and sine of its ray's elevation, of the elevation reported and
    // of its ray's azimuth offset (a firing's azimuth then needs one sine and cosine, not one a
    // laser).
    std::vector<double> cos_ray, sin_ray, cos_reported, sin_reported, cos_offset, sin_offset;

    explicit Impl(const Scenario& s) : sc(s), lasers(laserTable(s.config.lidar, s.config.seed)) {
        for (std::size_t l = 0; l < lasers.ray_elevation.size(); ++l) {
            cos_ray.push_back(std::cos(lasers.ray_elevation[l]));
            sin_ray.push_back(std::sin(lasers.ray_elevation[l]));
            cos_reported.push_back(std::cos(lasers.reported_elevation[l]));
            sin_reported.push_back(std::sin(lasers.reported_elevation[l]));
            cos_offset.push_back(std::cos(lasers.ray_azimuth_offset[l]));
            sin_offset.push_back(std::sin(lasers.ray_azimuth_offset[l]));
        }
        device = rtcNewDevice(nullptr);
        if (!device) throw Error("embree", "cannot create a device");
        city = rtcNewScene(device);
        rtcSetSceneBuildQuality(city, RTC_BUILD_QUALITY_HIGH);
        const Mesh* meshes[3] = {&sc.city.ground, &sc.city.structures, &sc.city.props};
        for (int i = 0; i < 3; ++i) {
            reflectivity[i] = meshes[i]->reflectivity;
            if (meshes[i]->triangles.empty()) {  // keep geometry ids 0, 1, 2 in order
                Mesh dummy;
                dummy.addBox({0, 0, -1000}, {0.01, 0.01, 0.01});
                attachMesh(device, city, dummy);
            } else {
                attachMesh(device, city, *meshes[i]);
            }
        }
        rtcCommitScene(city);
        checkDevice(device, "city scene");
        const auto& types = vehicleTypes();
        for (std::size_t i = 0; i < types.size(); ++i) {
            RTCScene p = rtcNewScene(device);
            attachMesh(device, p, vehicleMesh(types[i], int(i)));
            rtcCommitScene(p);
            prototypes.push_back(p);
        }
        checkDevice(device, "vehicle scenes");
    }
    RTCScene vehicleScene(double t_mid, double period) const;
    // The returns of firing j of scan k (all lasers at one azimuth) into pts and inten, from
    // the city and the sweep's vehicles (vehicleScene, may be nullptr).
    void castFiring(RTCScene vehicles, RTCIntersectContext& ctx, int k, int j, double t_mid, double period,
                    std::vector<Eigen::Vector3f>& pts, std::vector<float>& inten) const;
    void mixPixels(int k, std::vector<Eigen::Vector3f>& pts, const std::vector<float>& inten) const;
    // The range of a hit with what the meshes leave out: the ground's unevenness, and glass,
    // through which a beam returns from the room behind or not at all (-1).
    double surfaceRange(const RTCRayHit& rh, const Eigen::Vector3d& o, const Eigen::Vector3d& dw, double cosi,
                        std::uint64_t h) const;
    ~Impl() {
        for (RTCScene p : prototypes) rtcReleaseScene(p);
        if (city) rtcReleaseScene(city);
        if (device) rtcReleaseDevice(device);
    }
};

LidarSimulator::LidarSimulator(const Scenario& scenario) : impl_(std::make_unique<Impl>(scenario)) {}
LidarSimulator::~LidarSimulator() = default;

double LidarSimulator::castStatic(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    const Eigen::Vector3d dir = d.normalized();
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh{};
    rh.ray.org_x = float(o.x()), rh.ray.org_y = float(o.y()), rh.ray.org_z = float(o.z());
    rh.ray.dir_x = float(dir.x()), rh.ray.dir_y = float(dir.y()), rh.ray.dir_z = float(dir.z());
    rh.ray.tnear = 0.0f;
    rh.ray.tfar = float(impl_->sc.config.lidar.max_range);
    rh.ray.mask = ~0u;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(impl_->city, &ctx, &rh);
    return rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? -1.0 : double(rh.ray.tfar);
}

// The vehicles near the sensor during one sweep, each moving from its pose at the sweep's start
// to its pose at the end (motion blur); nullptr when there are none. The city is cast on its
// own first: an instance of it in this scene would cost every ray a second traversal level.
RTCScene LidarSimulator::Impl::vehicleScene(double t_mid, double period) const {
    const LidarConfig& L = sc.config.lidar;
    RTCScene scene = nullptr;
    const Eigen::Vector3d ego = sc.lidarPose(t_mid).translation();
    for (std::size_t a = 0; a < sc.actors.size(); ++a) {
        if (!sc.actorExists(a, t_mid)) continue;
        const Eigen::Isometry3d T0 = sc.actorPose(a, t_mid - period / 2), T1 = sc.actorPose(a, t_mid + period / 2);
        if ((T0.translation() - ego).norm() > L.max_range + 15.0) continue;
        if (!scene) {
            scene = rtcNewScene(device);
            rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_LOW);
        }
        RTCGeometry inst = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_INSTANCE);
        rtcSetGeometryInstancedScene(inst, prototypes[std::size_t(sc.actors[a].type)]);
        rtcSetGeometryTimeStepCount(inst, 2);
        setTransform(inst, 0, T0);
        setTransform(inst, 1, T1);
        rtcCommitGeometry(inst);
        rtcAttachGeometry(scene, inst);
        rtcReleaseGeometry(inst);
    }
    if (scene) rtcCommitScene(scene);
    checkDevice(device, "scan scene");
    return scene;
}

void LidarSimulator::Impl::castFiring(RTCScene vehicles, RTCIntersectContext& ctx, int k, int j, double t_mid,
                                      double period, std::vector<Eigen::Vector3f>& pts,
                                      std::vector<float>& inten) const {
    const LidarConfig& L = sc.config.lidar;
    const int F = L.firings, NL = L.lasers;
    const double tau = (j + 0.5) / F;  // sweep fraction of this firing
    const double t = L.distortion ? t_mid + (tau - 0.5) * period : t_mid;
    const Eigen::Isometry3d T = sc.lidarPose(t);
    const double phi = kPi - 2.0 * kPi * tau;  // clockwise from -x through +x
    const double cp = std::cos(phi), sp = std::sin(phi);
    const Eigen::Vector3d o = T.translation();
    // All lasers of a firing leave one origin in a vertical fan: one coherent stream for Embree.
    thread_local std::vector<RTCRayHit> rays;
    thread_local std::vector<Eigen::Vector3d> directions;
    rays.assign(std::size_t(NL), RTCRayHit{});
    directions.resize(std::size_t(NL));
    for (int i = 0; i < NL; ++i) {
        const std::size_t l = std::size_t(i);
        const double cos_az = cp * cos_offset[l] - sp * sin_offset[l];  // phi + the offset
        const double sin_az = sp * cos_offset[l] + cp * sin_offset[l];
        const Eigen::Vector3d ds(cos_ray[l] * cos_az, cos_ray[l] * sin_az, sin_ray[l]);
        const Eigen::Vector3d dw = T.linear() * ds;
        directions[l] = dw;
        RTCRayHit& rh = rays[l];
        rh.ray.org_x = float(o.x()), rh.ray.org_y = float(o.y()), rh.ray.org_z = float(o.z());
        rh.ray.dir_x = float(dw.x()), rh.ray.dir_y = float(dw.y()), rh.ray.dir_z = float(dw.z());
        rh.ray.tnear = float(L.min_range);
        rh.ray.tfar = float(L.max_range);
        rh.ray.time = float(L.distortion ? tau : 0.5);
        rh.ray.mask = ~0u;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    }
    // A vehicle's hit replaces the city's only nearer than it (tfar is the city's hit); a ray
    // that hits no vehicle keeps the city's hit, instID[0] invalid.
    rtcIntersect1M(city, &ctx, rays.data(), unsigned(NL), sizeof(RTCRayHit));
    if (vehicles) rtcIntersect1M(vehicles, &ctx, rays.data(), unsigned(NL), sizeof(RTCRayHit));
    for (int i = 0; i < NL; ++i) {
        const std::size_t l = std::size_t(i);
        const RTCRayHit& rh = rays[l];
        const Eigen::Vector3d& dw = directions[l];
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
        const std::size_t idx = std::size_t(j) * std::size_t(NL) + l;
        const std::uint64_t h = hash64(sc.config.seed, std::uint64_t(k), idx);
        const bool city_hit = rh.hit.instID[0] == RTC_INVALID_GEOMETRY_ID;
        const float refl = city_hit ? reflectivity[std::min(2u, rh.hit.geomID)] : 0.6f;
        const Eigen::Vector3d n(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
        const double cosi = n.norm() > 0 ? std::abs(n.normalized().dot(dw)) : 1.0;
        const double hit = surfaceRange(rh, o, dw, cosi, h);
        if (hit < 0.0 || hashUniform(h) < L.dropout ||
            !returnDetected(L, refl, cosi, hit, hashUniform(hash64(h, 3))))
            continue;
        // Gaussian range noise from two more hashes (Box-Muller).
        const double u1 = 1.0 - hashUniform(hash64(h, 1)), u2 = hashUniform(hash64(h, 2));
        const double range = hit + rangeSigma(L, hit, cosi) * std::sqrt(-2.0 * std::log(u1)) *
                                       std::cos(2.0 * kPi * u2);
        if (range < L.min_range || range > L.max_range) continue;
        pts[idx] = (range * Eigen::Vector3d(cos_reported[l] * cp, cos_reported[l] * sp, sin_reported[l]))
                       .cast<float>();
        inten[idx] = float(refl * (0.4 + 0.6 * cosi));
    }
}

double LidarSimulator::Impl::surfaceRange(const RTCRayHit& rh, const Eigen::Vector3d& o, const Eigen::Vector3d& dw,
                                          double cosi, std::uint64_t h) const {
    double hit = double(rh.ray.tfar);
    if (rh.hit.instID[0] != RTC_INVALID_GEOMETRY_ID) return hit;  // a vehicle
    const Eigen::Vector3d p = o + hit * dw;
    if (rh.hit.geomID == 0)  // the ground, with its unevenness
        return hit - std::clamp(sc.city.groundRoughness(p.x(), p.y()) / std::max(cosi, 0.02), -0.5, 0.5);
    const auto& faces = sc.city.building_faces;
    if (rh.hit.geomID != 1 || rh.hit.primID >= faces.size() || !faces[rh.hit.primID]) return hit;
    if (!sc.city.onPane(p, Eigen::Vector3d(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z))) return hit;
    // Glass reflects a beam away from the sensor half the time; otherwise it returns from just
    // behind the pane, 0.05-0.3 m in (blinds, curtains, the frame's reveal). Of three rules
    // (every beam lost; returns 0.3-3 m in; 0.05-0.3 m in) this one gives the residential
    // street KITTI's planar and scattered cell shares (docs/simulator.md).
    if (hashUniform(hash64(h, 5)) < 0.5) return -1.0;
    return hit + (0.05 + 0.25 * hashUniform(hash64(h, 6))) / std::max(cosi, 0.2);
}

// Mixed pixels along each laser's ring (sensor_model.hpp): the points keep their direction.
void LidarSimulator::Impl::mixPixels(int k, std::vector<Eigen::Vector3f>& pts,
                                     const std::vector<float>& inten) const {
    const LidarConfig& L = sc.config.lidar;
    if (!L.mixed_pixels) return;
    const std::size_t F = std::size_t(L.firings), NL = std::size_t(L.lasers);
    std::vector<double> ranges(F);
    for (std::size_t i = 0; i < NL; ++i) {
        for (std::size_t j = 0; j < F; ++j)
            ranges[j] = inten[j * NL + i] < 0.0f ? 0.0 : double(pts[j * NL + i].norm());
        const std::vector<double> before = ranges;
        mixEdges(ranges, L.beam_divergence, 2.0 * kPi / double(F), 0.3, [&](std::size_t j) {
            return hashUniform(hash64(hash64(sc.config.seed, std::uint64_t(k), j * NL + i), 4));
        });
        for (std::size_t j = 0; j < F; ++j)
            if (ranges[j] != before[j])
                pts[j * NL + i] *= float(ranges[j] / before[j]);
    }
}

PointCloud LidarSimulator::scan(int k, std::vector<float>* times) const {
    const LidarConfig& L = impl_->sc.config.lidar;
    const double period = 1.0 / L.rate_hz, t_mid = impl_->sc.scanTime(k);
    RTCScene vehicles = impl_->vehicleScene(t_mid, period);
    const int F = L.firings, NL = L.lasers;
    std::vector<Eigen::Vector3f> pts(std::size_t(F) * std::size_t(NL));
    std::vector<float> inten(pts.size(), -1.0f);  // < 0: no return
    tbb::parallel_for(tbb::blocked_range<int>(0, F, 32), [&](const tbb::blocked_range<int>& r) {
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
        for (int j = r.begin(); j != r.end(); ++j) impl_->castFiring(vehicles, ctx, k, j, t_mid, period, pts, inten);
    });
    if (vehicles) rtcReleaseScene(vehicles);
    impl_->mixPixels(k, pts, inten);

    PointCloud cloud;
    cloud.reserve(pts.size(), true);
    if (times) times->clear();
    for (std::size_t idx = 0; idx < pts.size(); ++idx) {
        if (inten[idx] < 0.0f) continue;
        cloud.points.push_back(pts[idx]);
        cloud.intensity.push_back(inten[idx]);
        if (times) times->push_back(float((double(idx / std::size_t(NL)) + 0.5) / F));
    }
    return cloud;
}

PointCloud LidarSimulator::timedScan(int k) const {
    const LidarConfig& L = impl_->sc.config.lidar;
    const double period = 1.0 / L.rate_hz;
    std::vector<float> fraction;
    PointCloud cloud = scan(k, &fraction);
    cloud.time.resize(fraction.size());
    for (std::size_t i = 0; i < fraction.size(); ++i)
        cloud.time[i] = L.distortion ? float((double(fraction[i]) - 0.5) * period) : 0.0f;
    return cloud;
}

}  // namespace ndtslam::sim
