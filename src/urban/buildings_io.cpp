// Building models through GDAL/OGR; the only file that includes GDAL headers.
#include "ndtslam/urban/buildings_io.hpp"

#include <GeographicLib/LocalCartesian.hpp>
#include <gdal.h>
#include <ogr_api.h>
#include <ogr_spatialref.h>
#include <ogrsf_frmts.h>

#include <cmath>
#include <filesystem>
#include <memory>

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

}  // namespace

std::vector<Building> readBuildings(const std::string& path, const BuildingReadOptions& opt,
                                    const std::optional<io::Geodetic>& origin,
                                    io::Geodetic* used_origin, std::vector<std::string>* warnings) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw Error(path, "no such file");
    GDALAllRegister();
    CPLPushErrorHandler(CPLQuietErrorHandler);
    std::unique_ptr<GDALDataset, DatasetCloser> ds(
        static_cast<GDALDataset*>(GDALOpenEx(path.c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY, nullptr, nullptr, nullptr)));
    CPLPopErrorHandler();
    if (!ds) throw Error(path, "not a vector format GDAL/OGR can read");
    OGRSpatialReference wgs84;
    wgs84.importFromEPSG(4326);
    wgs84.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);  // lon, lat
    OGRSpatialReference forced;
    if (!opt.crs.empty()) {
        if (forced.SetFromUserInput(opt.crs.c_str()) != OGRERR_NONE)
            throw Error("--crs", "unknown coordinate system '" + opt.crs + "'");
        forced.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    }
    std::unique_ptr<GeographicLib::LocalCartesian> enu;
    if (origin) {
        enu.reset(new GeographicLib::LocalCartesian(origin->lat, origin->lon, origin->h));
        if (used_origin) *used_origin = *origin;
    }
    std::vector<Building> out;
    std::size_t features = 0, defaulted = 0;
    for (OGRLayer* layer : ds->GetLayers()) {
        const OGRSpatialReference* src = !opt.crs.empty() ? &forced : layer->GetSpatialRef();
        std::unique_ptr<OGRSpatialReference> src_copy;
        std::unique_ptr<OGRCoordinateTransformation> ct;
        if (src) {
            src_copy.reset(src->Clone());
            src_copy->SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
            ct.reset(OGRCreateCoordinateTransformation(src_copy.get(), &wgs84));
            if (!ct) throw Error(path, "cannot transform its coordinate system to WGS84");
        }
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
            double height = 0.0;
            bool has_h = false;
            if (!opt.height_from_z) {
                height = attribute(f.get(), opt.height_field, has_h);
                if (!has_h) {
                    bool has_levels = false;
                    const double levels = attribute(f.get(), "building:levels", has_levels);
                    if (has_levels) height = 3.0 * levels, has_h = true;
                }
                if (!has_h) {
                    if (!opt.default_height)
                        throw Error(path, "feature " + std::to_string(f->GetFID()) + " has no '" +
                                              opt.height_field + "' or building:levels (use --height-field or --default-height)");
                    height = *opt.default_height;
                    ++defaulted;
                }
                if (!std::isfinite(height) || height < 0.0)
                    throw Error(path, "feature " + std::to_string(f->GetFID()) + " has an invalid height");
            }
            // Each outer ring with its holes is one building (a tower on its podium stays two).
            for (std::size_t oi = 0; oi < outers.size(); ++oi) {
                const std::size_t end = oi + 1 < outers.size() ? outers[oi + 1] : rings.size();
                Building b;
                b.id = std::to_string(f->GetFID());
                double zmax = -1e300;
                for (std::size_t r = outers[oi]; r < end; ++r) {
                    if (rings[r].size() < 3) throw Error(path, "feature " + b.id + " has a ring of fewer than 3 points");
                    std::vector<Eigen::Vector2d> ring2;
                    for (Eigen::Vector3d p : rings[r]) {
                        double x = p.x(), y = p.y(), z = p.z();
                        if (ct && !ct->Transform(1, &x, &y, &z))
                            throw Error(path, "feature " + b.id + ": coordinate transformation failed");
                        if (!std::isfinite(x) || !std::isfinite(y) || std::abs(y) > 90.0)
                            throw Error(path, "feature " + b.id + " has invalid coordinates");
                        if (!enu) {
                            const io::Geodetic g{y, x, 0.0};
                            enu.reset(new GeographicLib::LocalCartesian(g.lat, g.lon, g.h));
                            if (used_origin) *used_origin = g;
                        }
                        double e = 0, n = 0, u = 0;
                        enu->Forward(y, x, 0.0, e, n, u);
                        ring2.emplace_back(e, n);
                        zmax = std::max(zmax, p.z());
                    }
                    b.rings.push_back(std::move(ring2));
                }
                b.top = opt.height_from_z ? zmax : ground + height;
                out.push_back(std::move(b));
            }
        }
    }
    if (features == 0) throw Error(path, "contains no features (empty layer)");
    if (out.empty()) throw Error(path, "contains no building footprints (polygons or closed lines)");
    if (defaulted && warnings)
        warnings->push_back(path + ": " + std::to_string(defaulted) + " buildings without a height got --default-height");
    return out;
}

}  // namespace ndtslam::urban
