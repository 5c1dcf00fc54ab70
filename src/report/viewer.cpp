// view.html: the viewer page with three.js and the run's data embedded.
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "ndtslam/core/error.hpp"
#include "ndtslam/core/statistics.hpp"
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

// The colour ramp spans the 2nd to 98th percentile of the heights: a few high points (a crane,
// a tree top) do not wash out the street.
std::pair<float, float> heightRange(const std::vector<Eigen::Vector3f>& map, float origin_z) {
    if (map.empty()) return {0.0f, 1.0f};
    std::vector<double> heights;
    heights.reserve(map.size());
    for (const Eigen::Vector3f& q : map) heights.push_back(double(q.z() - origin_z));
    std::sort(heights.begin(), heights.end());
    return {float(quantileOfSorted(heights, 0.02)), float(quantileOfSorted(heights, 0.98))};
}

// The map in square tiles of kTileM, each point as three uint16 within its tile's box: half
// the bytes of float32 to embed, decode and upload, at under 4 mm across a tile. The page
// gives each tile's Points object the box's offset and scale.
constexpr double kTileM = 256.0;

nlohmann::json mapTiles(const std::vector<Eigen::Vector3f>& map, const Eigen::Vector3d& origin, std::string& b64) {
    std::map<std::pair<long, long>, std::vector<Eigen::Vector3d>> tiles;
    for (const Eigen::Vector3f& q : map) {
        const Eigen::Vector3d r = q.cast<double>() - origin;
        tiles[{long(std::floor(r.x() / kTileM)), long(std::floor(r.y() / kTileM))}].push_back(r);
    }
    nlohmann::json out = nlohmann::json::array();
    std::vector<std::uint16_t> packed;
    packed.reserve(3 * map.size());
    for (const auto& [key, points] : tiles) {
        Eigen::AlignedBox3d box;
        for (const Eigen::Vector3d& r : points) box.extend(r);
        const Eigen::Vector3d scale = box.sizes().cwiseMax(1e-3);
        for (const Eigen::Vector3d& r : points)
            for (int c = 0; c < 3; ++c)
                packed.push_back(std::uint16_t(std::lround((r[c] - box.min()[c]) / scale[c] * 65535.0)));
        out.push_back({{"offset", {box.min().x(), box.min().y(), box.min().z()}},
                       {"scale", {scale.x(), scale.y(), scale.z()}},
                       {"points", points.size()}});
    }
    b64 = base64(reinterpret_cast<const unsigned char*>(packed.data()), packed.size() * sizeof(std::uint16_t));
    return out;
}

nlohmann::json dataJson(const ViewerData& d, const std::string& title) {
    using nlohmann::json;
    const Eigen::Vector3d origin = d.poses.front().position;  // the page's frame: the start at 0
    json poses = json::array();
    for (const ViewerPose& p : d.poses)
        poses.push_back({p.t, p.position.x(), p.position.y(), p.position.z(), p.radius95_m, p.reliable, p.degenerate,
                         p.error_3d_m ? json(*p.error_3d_m) : json(nullptr), p.keyframe});
    json truth = json::array(), loops = json::array();
    for (const Eigen::Vector3d& g : d.truth) truth.push_back({g.x(), g.y(), g.z()});
    for (const auto& [a, b] : d.loops) loops.push_back({{a.x(), a.y(), a.z()}, {b.x(), b.y(), b.z()}});
    const auto [z0, z1] = heightRange(d.map, float(origin.z()));
    std::string b64;
    json tiles = mapTiles(d.map, origin, b64);
    return {{"title", title}, {"origin", {origin.x(), origin.y(), origin.z()}}, {"poses", poses}, {"truth", truth},
            {"loops", loops}, {"notes", d.notes}, {"map_points", d.map.size()}, {"map_z_range", {z0, z1}},
            {"map_tiles", tiles}, {"map_b64", b64}};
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
  performance.mark('three');
  const {start} = await import(url(await text('viewer-page')));
  await start(THREE, OrbitControls);
} catch (e) { fail(e && e.stack ? e.stack : e); }
)js";

constexpr const char* kLegend =
    "poses: 3D error, green 0 to red the largest (without an eval: green reliable, red not); "
    "white ring: keyframe; big orange: degenerate; big red: not reliable; "
    "magenta: loop closure; cyan: 95 % radius; white line: ground truth";

constexpr const char* kStyle = R"css(
body { margin: 0; overflow: hidden; background: #101418; font: 13px sans-serif; color: #dde; }
#panel { position: absolute; top: 8px; left: 8px; background: rgba(0,0,0,0.6); padding: 6px 8px; }
#panel button { margin-right: 4px; }
#status, #info { white-space: pre-wrap; margin-top: 4px; }
#legend { max-width: 360px; margin-top: 4px; color: #aab; }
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
         "<button id=\"view-follow\">follow the car</button>\n<div id=\"legend\">" << kLegend
      << "</div><div id=\"status\">loading</div><div id=\"info\">"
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
