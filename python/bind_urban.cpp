// ndtslam.urbanization: buildings -> skyplot -> degree of urbanization (eq 13-14) along
// receivers, as `ndtslam skyplot`.
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "ndtslam/urban/buildings_io.hpp"

namespace ndtslam::python {

namespace {

std::vector<Eigen::Vector3d> receiversFrom(const py::handle& h) {
    auto a = asDoubleArray(h);
    if (a && a.ndim() == 1 && a.shape(0) == 3) a = asDoubleArray(a.reshape({1, 3}));
    if (!a || a.ndim() != 2 || a.shape(1) != 3)
        throw py::value_error("positions: expected receivers as an N x 3 array (or one x, y, z) in the ENU frame of origin");
    std::vector<Eigen::Vector3d> out;
    const auto v = a.unchecked<2>();  // any strides
    for (py::ssize_t i = 0; i < a.shape(0); ++i) {
        const Eigen::Vector3d p(v(i, 0), v(i, 1), v(i, 2));
        if (!p.allFinite()) throw py::value_error("positions: row " + std::to_string(i) + " is not finite");
        out.push_back(p);
    }
    if (out.empty()) throw py::value_error("positions: no receivers");
    return out;
}

py::dict urbanizationAlong(const std::string& buildings, const py::handle& positions,
                           const std::optional<std::vector<double>>& origin, const std::string& height_field,
                           const std::optional<double>& default_height, const std::string& crs, double step_deg) {
    if (!(step_deg > 0.0 && step_deg <= 10.0)) throw py::value_error("step_deg: must be in (0, 10]");
    std::optional<io::Geodetic> o;
    if (origin) {
        if (origin->size() != 3) throw py::value_error("origin: expected lat, lon, h");
        o = io::Geodetic{(*origin)[0], (*origin)[1], (*origin)[2]};
    }
    urban::BuildingReadOptions bo;
    bo.height_field = height_field;
    bo.default_height = default_height;
    bo.crs = crs;
    urban::SkyplotConfig sc;
    sc.azimuth_step_deg = step_deg;
    std::vector<Eigen::Vector3d> rx = receiversFrom(positions);
    io::Geodetic used{};
    std::vector<std::string> warnings;
    urban::RouteSkyplot r;
    {
        py::gil_scoped_release unlocked;
        const std::vector<urban::Building> b =
            onFile(buildings, [&] { return urban::readBuildings(buildings, bo, o, &used, &warnings); });
        for (Eigen::Vector3d& p : rx) p.z() += used.h;  // roofs are absolute, receivers relative to the origin
        r = urban::routeSkyplot(urban::BuildingIndex(b), rx, sc);
    }
    py::dict d;
    d["mean_mask_deg"] = py::array_t<double>(py::ssize_t(r.mean_mask.size()), r.mean_mask.data());
    d["urbanization_deg"] = py::array_t<double>(py::ssize_t(r.urbanization.size()), r.urbanization.data());
    d["classes"] = r.classes;
    d["mean_urbanization_deg"] = r.mean_urbanization;
    d["mean_class"] = r.mean_class;
    d["origin"] = py::make_tuple(used.lat, used.lon, used.h);
    d["warnings"] = warnings;
    return d;
}

}  // namespace

void bindUrban(py::module_& m) {
    m.def("urbanization", &urbanizationAlong, py::arg("buildings"), py::arg("positions"), py::arg("origin") = py::none(),
          py::arg("height_field") = "height", py::arg("default_height") = py::none(), py::arg("crs") = "",
          py::arg("step_deg") = 1.0,
          R"(The skyplot (eq 13) and degree of urbanization (eq 14) along receivers, as `ndtslam skyplot`.

buildings: any OGR vector format with heights, or CityJSON; positions: N x 3 receivers (m) in
the ENU frame of origin (lat, lon, h; default the first building vertex at h 0). Returns a
dict: mean_mask_deg (per azimuth step over the route), urbanization_deg and classes per
receiver, mean_urbanization_deg, mean_class, origin, warnings.)");
}

}  // namespace ndtslam::python
