// Building models through GDAL/OGR; the only file that includes GDAL headers.
#include "ndtslam/urban/buildings_io.hpp"

#include <GeographicLib/LocalCartesian.hpp>
#include <gdal.h>
#include <ogr_api.h>
#include <ogr_spatialref.h>
#include <ogrsf_frmts.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>

#include "ndtslam/core/error.hpp"

namespace ndtslam::urban {

namespace {

struct DatasetCloser {
    void operator()(GDALDataset* d) const { GDALClose(d); }
};

double attribute(OGRFeature* f, const std::string& name, bool& found) {
    found = false;
    if (name.empty()) return 0.0;
    const int i = f->GetFieldIndex(name.c_str());
    if (i < 0 || !f->IsFieldSetAndNotNull(i)) return 0.0;
    found = true;
    return f->GetFieldAsDouble(i);
}

// Rings (with Z) of a footprint geometry: polygon, multipolygon, closed line string.
void collectRings(const OGRGeometry* g, std::vector<std::vector<Eigen::Vector3d>>& out,
                  std::vector<std::size_t>& outer_starts) {
    if (!g) return;
    const OGRwkbGeometryType t = wkbFlatten(g->getGeometryType());
    auto ring = [&](const OGRLineString* ls) {
        std::vector<Eigen::Vector3d> r;
        for (int i = 0; i < ls->getNumPoints(); ++i) r.emplace_back(ls->getX(i), ls->getY(i), ls->getZ(i));
        if (r.size() > 1 && (r.front() - r.back()).head<2>().norm() < 1e-12) r.pop_back();
        return r;
    };
    if (t == wkbPolygon) {
        const auto* p = g->toPolygon();
        if (!p->getExteriorRing()) return;
        outer_starts.push_back(out.size());
        out.push_back(ring(p->getExteriorRing()));
        for (int i = 0; i < p->getNumInteriorRings(); ++i) out.push_back(ring(p->getInteriorRing(i)));
    } else if (t == wkbMultiPolygon || t == wkbGeometryCollection || t == wkbMultiLineString) {
        const auto* c = g->toGeometryCollection();
        for (int i = 0; i < c->getNumGeometries(); ++i) collectRings(c->getGeometryRef(i), out, outer_starts);
    } else if (t == wkbLineString) {
        const auto* ls = g->toLineString();
        if (ls->getNumPoints() >= 4 && ls->get_IsClosed()) {
            outer_starts.push_back(out.size());
            out.push_back(ring(ls));
        }
    }
}

// Source CRS -> WGS84 -> local ENU about the origin (the first point when none is given).
// Errors name the file and the `item` ("building", "feature") with its id.
class Projector {
public:
    Projector(const std::string& path, std::string item, const OGRSpatialReference* src,
              const std::optional<io::Geodetic>& origin, io::Geodetic* used)
        : path_(path), item_(std::move(item)), used_(used) {
        wgs84_.importFromEPSG(4326);
        wgs84_.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);  // lon, lat
        setSource(src);
        if (origin) {
            enu_.reset(new GeographicLib::LocalCartesian(origin->lat, origin->lon, origin->h));
            if (used_) *used_ = *origin;
        }
    }
    // The coordinate system of the points that follow (none: they are lon/lat already).
    void setSource(const OGRSpatialReference* src) {
        ct_.reset();
        src_.reset();
        if (!src) return;
        src_.reset(src->Clone());
        src_->SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
        ct_.reset(OGRCreateCoordinateTransformation(src_.get(), &wgs84_));
        if (!ct_) throw Error(path_, "cannot transform its coordinate system to WGS84 (try --crs)");
    }
    Eigen::Vector2d operator()(double x, double y, const std::string& id, double z = 0.0) {
        if (ct_ && !ct_->Transform(1, &x, &y, &z))
            throw Error(path_, item_ + " " + id + ": coordinate transformation failed");
        if (!std::isfinite(x) || !std::isfinite(y) || std::abs(y) > 90.0)
            throw Error(path_, item_ + " " + id + " has invalid coordinates (wrong --crs?)");
        if (!enu_) {
            enu_.reset(new GeographicLib::LocalCartesian(y, x, 0.0));
            if (used_) *used_ = io::Geodetic{y, x, 0.0};
        }
        double e = 0, n = 0, u = 0;
        enu_->Forward(y, x, 0.0, e, n, u);
        return Eigen::Vector2d(e, n);
    }

private:
    std::string path_, item_;
    io::Geodetic* used_;
    OGRSpatialReference wgs84_;
    std::unique_ptr<OGRSpatialReference> src_;
    std::unique_ptr<OGRCoordinateTransformation> ct_;
    std::unique_ptr<GeographicLib::LocalCartesian> enu_;
};

double ringArea(const std::vector<Eigen::Vector3d>& r) {
    double a = 0.0;
    for (std::size_t i = 0; i < r.size(); ++i) {
        const auto& p = r[i];
        const auto& q = r[(i + 1) % r.size()];
        a += p.x() * q.y() - q.x() * p.y();
    }
    return 0.5 * std::abs(a);
}

// Convex hull (monotone chain) of 2D points, for footprints without a ground surface.
std::vector<Eigen::Vector3d> hull(std::vector<Eigen::Vector3d> p) {
    std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) {
        return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
    });
    if (p.size() < 3) return p;
    auto cross = [](const Eigen::Vector3d& o, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
        return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
    };
    std::vector<Eigen::Vector3d> h(2 * p.size());
    std::size_t k = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
        h[k++] = p[i];
    }
    for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
        while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
        h[k++] = p[i - 1];
    }
    h.resize(k - 1);
    return h;
}

// Collects the rings of a CityJSON geometry's boundaries at any nesting depth.
void cityRings(const nlohmann::json& b, std::vector<std::vector<int>>& rings) {
    if (!b.is_array() || b.empty()) return;
    if (b[0].is_number_integer()) {
        std::vector<int> r;
        for (const auto& v : b) r.push_back(v.get<int>());
        rings.push_back(std::move(r));
        return;
    }
    for (const auto& c : b) cityRings(c, rings);
}

// CRS: --crs, else metadata.referenceSystem (1.x) or metadata.crs.epsg (0.x).
std::string cityJsonCrs(const nlohmann::json& j, const BuildingReadOptions& opt, const std::string& path) {
    std::string crs = opt.crs;
    if (crs.empty() && j.contains("metadata")) {
        const auto& m = j["metadata"];
        if (m.contains("referenceSystem") && m["referenceSystem"].is_string()) {
            const std::string rs = m["referenceSystem"].get<std::string>();
            crs = "EPSG:" + rs.substr(rs.find_last_of(":/") + 1);
        } else if (m.contains("crs") && m["crs"].contains("epsg")) {
            crs = "EPSG:" + std::to_string(m["crs"]["epsg"].get<int>());
        }
    }
    if (crs.empty()) throw Error(path, "names no coordinate system: give --crs EPSG:NNNN");
    return crs;
}

// The most detailed geometry of a city object that has boundaries (null when none has).
const nlohmann::json* mostDetailedGeometry(const nlohmann::json& obj, const std::string& path) {
    const nlohmann::json* best = nullptr;
    double best_lod = -1e300;
    for (const auto& g : obj["geometry"]) {
        if (!g.is_object() || !g.contains("boundaries")) continue;
        double lod = 0;
        if (g.contains("lod") && g["lod"].is_string()) {
            const std::string text = g["lod"].get<std::string>();
            char* end = nullptr;
            lod = std::strtod(text.c_str(), &end);
            if (end == text.c_str()) throw Error(path, "geometry lod '" + text + "' is not a number");
        } else if (g.contains("lod")) {
            lod = g["lod"].get<double>();
        }
        if (lod > best_lod) best_lod = lod, best = &g;
    }
    return best;
}

// Footprint: the largest surface lying at the building's lowest height (the ground surface of
// LoD1/LoD2 solids); else the convex hull of all vertices.
std::vector<Eigen::Vector3d> footprint(const std::vector<std::vector<Eigen::Vector3d>>& surfaces, double zmin) {
    const std::vector<Eigen::Vector3d>* foot = nullptr;
    double area = 0.0;
    std::vector<Eigen::Vector3d> all;
    for (const auto& r : surfaces) {
        all.insert(all.end(), r.begin(), r.end());
        if (r.size() < 3) continue;
        bool ground = true;
        for (const auto& p : r) ground = ground && p.z() < zmin + 0.05;
        if (ground && ringArea(r) > area) area = ringArea(r), foot = &r;
    }
    return foot ? *foot : hull(all);
}

std::vector<Building> readCityJson(const std::string& path, const nlohmann::json& j,
                                   const BuildingReadOptions& opt,
                                   const std::optional<io::Geodetic>& origin, io::Geodetic* used) {
    OGRSpatialReference srs;
    const std::string crs = cityJsonCrs(j, opt, path);
    if (srs.SetFromUserInput(crs.c_str()) != OGRERR_NONE)
        throw Error(path, "unknown coordinate system " + crs + " (give --crs EPSG:NNNN)");
    Projector project(path, "building", &srs, origin, used);
    Eigen::Vector3d scale(1, 1, 1), translate(0, 0, 0);
    if (j.contains("transform")) {
        for (int a = 0; a < 3; ++a) {
            scale[a] = j.at("transform").at("scale").at(std::size_t(a)).get<double>();
            translate[a] = j.at("transform").at("translate").at(std::size_t(a)).get<double>();
        }
    }
    const auto& V = j.at("vertices");
    auto vertex = [&](int i) {
        if (i < 0 || std::size_t(i) >= V.size()) throw Error(path, "vertex index " + std::to_string(i) + " out of range");
        const auto& v = V.at(std::size_t(i));
        const Eigen::Vector3d p(v.at(0).get<double>() * scale.x() + translate.x(),
                                v.at(1).get<double>() * scale.y() + translate.y(),
                                v.at(2).get<double>() * scale.z() + translate.z());
        if (!p.allFinite()) throw Error(path, "vertex " + std::to_string(i) + " is not finite after the transform");
        return p;
    };
    std::vector<Building> out;
    for (const auto& [id, obj] : j.at("CityObjects").items()) {
        const std::string type = obj.value("type", "");
        if (type != "Building" && type != "BuildingPart") continue;
        if (!obj.contains("geometry") || obj["geometry"].empty()) continue;  // its parts carry it
        const nlohmann::json* best = mostDetailedGeometry(obj, path);
        if (!best) continue;
        std::vector<std::vector<int>> rings;
        cityRings(best->at("boundaries"), rings);
        double zmin = 1e300, zmax = -1e300;
        std::vector<std::vector<Eigen::Vector3d>> surfaces;
        for (const auto& r : rings) {
            std::vector<Eigen::Vector3d> ring;
            for (int i : r) {
                ring.push_back(vertex(i));
                zmin = std::min(zmin, ring.back().z()), zmax = std::max(zmax, ring.back().z());
            }
            surfaces.push_back(std::move(ring));
        }
        const std::vector<Eigen::Vector3d> fp = footprint(surfaces, zmin);
        if (fp.size() < 3) continue;
        Building b;
        b.id = id;
        std::vector<Eigen::Vector2d> ring2;
        for (const auto& p : fp) ring2.push_back(project(p.x(), p.y(), id));
        b.rings.push_back(std::move(ring2));
        b.top = zmax;  // the model's roof height, in its vertical datum (e.g. NAP)
        out.push_back(std::move(b));
    }
    if (out.empty()) throw Error(path, "contains no buildings with geometry");
    return out;
}

// CityJSON (not read by OGR): a .json / .cityjson object with CityObjects and vertices
// ("CityModel" in CityJSON 0.1-0.2). None for other files.
std::optional<std::vector<Building>> readCityJsonFile(const std::string& path, const BuildingReadOptions& opt,
                                                      const std::optional<io::Geodetic>& origin,
                                                      io::Geodetic* used_origin) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (ext != ".json" && ext != ".cityjson") return std::nullopt;
    std::ifstream in(path);
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    if (ext == ".cityjson" && j.is_discarded()) throw Error(path, "not valid JSON");
    if (j.is_discarded() || !j.is_object() || !j.contains("CityObjects") || !j.contains("vertices"))
        return std::nullopt;
    try {
        return readCityJson(path, j, opt, origin, used_origin);
    } catch (const nlohmann::json::exception& e) {
        throw Error(path, std::string("malformed CityJSON: ") + e.what());
    }
}

// A feature's height above its ground: the height field, else building:levels x 3 m, else the
// default (counted in `defaulted`).
double featureHeight(OGRFeature* f, const BuildingReadOptions& opt, const std::string& path,
                     std::size_t& defaulted) {
    bool has_h = false;
    double height = attribute(f, opt.height_field, has_h);
    if (!has_h) {
        bool has_levels = false;
        const double levels = attribute(f, "building:levels", has_levels);
        if (has_levels) height = 3.0 * levels, has_h = true;
    }
    if (!has_h) {
        if (!opt.default_height)
            throw Error(path, "feature " + std::to_string(f->GetFID()) + " has no '" + opt.height_field +
                                  "' or building:levels (use --height-field or --default-height)");
        height = *opt.default_height;
        ++defaulted;
    }
    if (!std::isfinite(height) || height < 0.0)
        throw Error(path, "feature " + std::to_string(f->GetFID()) + " has an invalid height");
    return height;
}

// Each outer ring with its holes is one building (a tower on its podium stays two).
void featureBuildings(long fid, const std::vector<std::vector<Eigen::Vector3d>>& rings,
                      const std::vector<std::size_t>& outers, double ground, double height,
                      const BuildingReadOptions& opt, const std::string& path, Projector& project,
                      std::vector<Building>& out) {
    for (std::size_t oi = 0; oi < outers.size(); ++oi) {
        const std::size_t end = oi + 1 < outers.size() ? outers[oi + 1] : rings.size();
        Building b;
        b.id = std::to_string(fid);
        double zmax = -1e300;
        for (std::size_t r = outers[oi]; r < end; ++r) {
            if (rings[r].size() < 3) throw Error(path, "feature " + b.id + " has a ring of fewer than 3 points");
            std::vector<Eigen::Vector2d> ring2;
            for (const Eigen::Vector3d& p : rings[r]) {
                ring2.push_back(project(p.x(), p.y(), b.id, p.z()));
                zmax = std::max(zmax, p.z());
            }
            b.rings.push_back(std::move(ring2));
        }
        b.top = opt.height_from_z ? zmax : ground + height;
        out.push_back(std::move(b));
    }
}

}  // namespace

std::vector<Building> readBuildings(const std::string& path, const BuildingReadOptions& opt,
                                    const std::optional<io::Geodetic>& origin,
                                    io::Geodetic* used_origin, std::vector<std::string>* warnings) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw Error(path, "no such file");
    // GDAL/PROJ print their own diagnostics; ours is the one Error line.
    struct QuietGdal {
        QuietGdal() { CPLPushErrorHandler(CPLQuietErrorHandler); }
        ~QuietGdal() { CPLPopErrorHandler(); }
    } quiet;
    if (auto city = readCityJsonFile(path, opt, origin, used_origin)) return std::move(*city);
    static std::once_flag registered;  // demo and batch read buildings on several threads
    std::call_once(registered, [] { GDALAllRegister(); });
    std::unique_ptr<GDALDataset, DatasetCloser> ds(
        static_cast<GDALDataset*>(GDALOpenEx(path.c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY, nullptr, nullptr, nullptr)));
    if (!ds) throw Error(path, "not a vector format GDAL/OGR can read");
    OGRSpatialReference forced;
    if (!opt.crs.empty()) {
        if (forced.SetFromUserInput(opt.crs.c_str()) != OGRERR_NONE)
            throw Error("--crs", "unknown coordinate system '" + opt.crs + "'");
        forced.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    }
    Projector project(path, "feature", nullptr, origin, used_origin);
    std::vector<Building> out;
    std::size_t features = 0, defaulted = 0;
    for (OGRLayer* layer : ds->GetLayers()) {
        project.setSource(!opt.crs.empty() ? &forced : layer->GetSpatialRef());
        layer->ResetReading();
        for (std::unique_ptr<OGRFeature> f(layer->GetNextFeature()); f; f.reset(layer->GetNextFeature())) {
            ++features;
            std::vector<std::vector<Eigen::Vector3d>> rings;
            std::vector<std::size_t> outers;
            collectRings(f->GetGeometryRef(), rings, outers);
            if (outers.empty()) continue;  // points, open lines: not footprints
            bool has_ground = false;
            double ground = attribute(f.get(), opt.ground_field, has_ground);
            if (!has_ground) ground = opt.ground;
            const double height = opt.height_from_z ? 0.0 : featureHeight(f.get(), opt, path, defaulted);
            featureBuildings(long(f->GetFID()), rings, outers, ground, height, opt, path, project, out);
        }
    }
    if (features == 0) throw Error(path, "contains no features (empty layer)");
    if (out.empty()) throw Error(path, "contains no building footprints (polygons or closed lines)");
    if (defaulted && warnings)
        warnings->push_back(path + ": " + std::to_string(defaulted) + " buildings without a height got --default-height");
    return out;
}

}  // namespace ndtslam::urban
