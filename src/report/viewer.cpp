// view.html: the viewer page with three.js and the run's data embedded.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "ndtslam/core/error.hpp"
#include "ndtslam/report/viewer.hpp"
#include "viewer_page_js.hpp"

namespace ndtslam::report {

namespace {

// Standard base64 (RFC 4648) of bytes: the embedded scripts and the map's float32 array.
std::string base64(const unsigned char* p, std::size_t n) {
    static const char* digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    out.reserve((n + 2) / 3 * 4);
    for (std::size_t i = 0; i < n; i += 3) {
        const unsigned v = unsigned(p[i]) << 16 | (i + 1 < n ? unsigned(p[i + 1]) << 8 : 0u) | (i + 2 < n ? p[i + 2] : 0u);
        out += digits[v >> 18 & 63];
        out += digits[v >> 12 & 63];
        out += i + 1 < n ? digits[v >> 6 & 63] : '=';
        out += i + 2 < n ? digits[v & 63] : '=';
    }
    return out;
}

std::string base64(const std::string& s) { return base64(reinterpret_cast<const unsigned char*>(s.data()), s.size()); }

std::string slurp(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw Error(path, "missing (three.js for the viewer; rebuild with network access, or set NDTSLAM_THREE_DIR)");
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
}

nlohmann::json dataJson(const ViewerData& d, const std::string& title) {
    using nlohmann::json;
    const Eigen::Vector3d origin = d.poses.front().position;  // float32 map relative to the start
    json poses = json::array();
    for (const ViewerPose& p : d.poses)
        poses.push_back({p.t, p.position.x(), p.position.y(), p.position.z(), p.radius95_m, p.reliable, p.degenerate,
                         p.error_3d_m ? json(*p.error_3d_m) : json(nullptr)});
    json truth = json::array(), loops = json::array();
    for (const Eigen::Vector3d& g : d.truth) truth.push_back({g.x(), g.y(), g.z()});
    for (const auto& [a, b] : d.loops) loops.push_back({{a.x(), a.y(), a.z()}, {b.x(), b.y(), b.z()}});
    std::vector<float> xyz, heights;
    xyz.reserve(3 * d.map.size());
    for (const Eigen::Vector3f& q : d.map) {
        const Eigen::Vector3f r = q - origin.cast<float>();
        xyz.insert(xyz.end(), {r.x(), r.y(), r.z()});
        heights.push_back(r.z());
    }
    // The colour ramp spans the 2nd to 98th percentile of the heights: a few high points
    // (a crane, a tree top) do not wash out the street.
    float z0 = 0.0f, z1 = 1.0f;
    if (!heights.empty()) {
        const auto at = [&](double q) {
            auto it = heights.begin() + std::ptrdiff_t(q * double(heights.size() - 1));
            std::nth_element(heights.begin(), it, heights.end());
            return *it;
        };
        z0 = at(0.02), z1 = at(0.98);
    }
    return {{"title", title}, {"origin", {origin.x(), origin.y(), origin.z()}}, {"poses", poses}, {"truth", truth},
            {"loops", loops}, {"notes", d.notes}, {"map_points", d.map.size()},
            {"map_z_range", {z0, z1}},
            {"map_b64", base64(reinterpret_cast<const unsigned char*>(xyz.data()), xyz.size() * sizeof(float))}};
}

// Loads the embedded sources as modules: three.module.js imports './three.core.js' and
// OrbitControls 'three', both rewritten to the blob URLs of the embedded copies.
constexpr const char* kLoader = R"js(
const fail = (e) => { document.getElementById('status').textContent = 'error: ' + e;
                      document.title = 'ndtslam view: error: ' + e; };
addEventListener('error', (e) => fail(e.message));
addEventListener('unhandledrejection', (e) => fail(e.reason));
// The browser's own base64 decoder (a data: URL), far faster than atob and a loop.
const text = async (id) =>
  (await fetch('data:text/plain;base64,' + document.getElementById(id).textContent)).text();
const url = (src) => URL.createObjectURL(new Blob([src], {type: 'text/javascript'}));
try {
  const core = url(await text('three-core'));
  const three = url((await text('three-module')).replaceAll("'./three.core.js'", JSON.stringify(core)));
  const orbit = url((await text('three-orbit')).replaceAll("'three'", JSON.stringify(three)));
  const THREE = await import(three);
  const {OrbitControls} = await import(orbit);
  const {start} = await import(url(await text('viewer-page')));
  await start(THREE, OrbitControls);
} catch (e) { fail(e && e.stack ? e.stack : e); }
)js";

constexpr const char* kStyle = R"css(
body { margin: 0; overflow: hidden; background: #101418; font: 13px sans-serif; color: #dde; }
#panel { position: absolute; top: 8px; left: 8px; background: rgba(0,0,0,0.6); padding: 6px 8px; }
#panel button { margin-right: 4px; }
#status, #info { white-space: pre-wrap; margin-top: 4px; }
)css";

}  // namespace

std::string viewerHtml(const ViewerData& d, const std::string& three_dir, const std::string& title) {
    if (d.poses.empty()) throw Error("view", "no poses to show");
    std::string json = dataJson(d, title).dump();
    for (std::size_t at = json.find("</"); at != std::string::npos; at = json.find("</", at + 3)) json.replace(at, 2, "<\\/");
    auto blob = [](const char* id, const std::string& source) {
        return "<script type=\"application/octet-stream\" id=\"" + std::string(id) + "\">" + base64(source) + "</script>\n";
    };
    std::string safe_title;
    for (const char c : title) safe_title += c == '<' ? "&lt;" : c == '>' ? "&gt;" : c == '&' ? "&amp;" : std::string(1, c);
    std::ostringstream h;
    h << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>ndtslam view: loading</title>\n<style>" << kStyle
      << "</style></head>\n<body>\n<div id=\"panel\"><b>" << safe_title
      << "</b><br><button id=\"view-orbit\">orbit</button><button id=\"view-top\">top view</button>"
         "<button id=\"view-follow\">follow the car</button>\n<div id=\"status\">loading</div><div id=\"info\">"
         "click a pose for its time, error, radius and verdict</div><div id=\"timing\"></div></div>\n"
      << blob("three-core", slurp(three_dir + "/three.core.js"))
      << blob("three-module", slurp(three_dir + "/three.module.js"))
      << blob("three-orbit", slurp(three_dir + "/OrbitControls.js")) << blob("viewer-page", kViewerPageJs)
      << "<script type=\"application/json\" id=\"data\">" << json << "</script>\n"
      << "<script type=\"module\">" << kLoader << "</script>\n</body></html>\n";
    return h.str();
}

std::string findThreeDir(const std::string& program_path) {
    std::error_code ec;
    auto has = [&](const std::filesystem::path& dir) { return std::filesystem::exists(dir / "three.core.js", ec); };
    if (const char* env = std::getenv("NDTSLAM_THREE_DIR"); env && *env) return has(env) ? env : "";
#ifdef NDTSLAM_THREE_BUILD_DIR
    if (has(NDTSLAM_THREE_BUILD_DIR)) return NDTSLAM_THREE_BUILD_DIR;
#endif
    const std::filesystem::path installed =
        std::filesystem::path(program_path).parent_path() / ".." / "share" / "ndtslam" / "three";
    return has(installed) ? installed.string() : "";
}

}  // namespace ndtslam::report
