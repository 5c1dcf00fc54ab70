#include "common.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "ndtslam/core/error.hpp"
#include "ndtslam/io/files.hpp"

namespace ndtslam::report {

double jsonNumber(const nlohmann::ordered_json& j, const std::string& key, const std::string& sub) {
    if (!j.is_object() || !j.contains(key)) return NAN;
    const auto& v =
        sub.empty() ? j[key] : (j[key].is_object() && j[key].contains(sub) ? j[key][sub] : nullptr);
    return v.is_number() ? v.get<double>() : NAN;
}

namespace detail {

std::string slurp(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw Error(path, "missing (a step of the demo did not finish)");
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

json parseJsonFile(const std::string& path) {
    try {
        return json::parse(slurp(path));
    } catch (const json::exception& e) {
        throw Error(path, std::string("not valid JSON: ") + e.what());
    }
}

json readJson(const std::string& path) {
    json j = parseJsonFile(path);
    if (!j.is_object()) throw Error(path, "not a JSON object");
    return j;
}

std::string esc(const std::string& s) {
    std::string o;
    for (char c : s) {
        if (c == '<')
            o += "&lt;";
        else if (c == '>')
            o += "&gt;";
        else if (c == '&')
            o += "&amp;";
        else
            o += c;
    }
    return o;
}

std::string num(double v, int prec) {
    if (std::isnan(v)) return "n/a";
    char b[64];
    std::snprintf(b, sizeof(b), "%.*f", prec, v);
    return b;
}

std::string num(const json& v, int prec) {
    return v.is_number() ? num(v.get<double>(), prec) : "n/a";
}

Published readPublished(const std::string& path) {
    Published out;
    std::ifstream f(path);
    if (!f) throw Error(path, "cannot open the paper's published tables");
    std::string line;
    std::vector<std::string> header;
    while (std::getline(f, line)) {
        const std::vector<std::string> c = io::splitCsvLine(line);
        if (header.empty()) {
            header = c;
            continue;
        }
        if (c.size() != header.size() || c.size() < 7) continue;
        for (std::size_t i = 6; i < c.size(); ++i)
            out[c[0]][c[5]][header[i]] = std::atof(c[i].c_str());
    }
    return out;
}

double publishedMean(const Published& p, const std::string& exp, const std::string& column) {
    const auto e = p.find(exp);
    if (e == p.end() || !e->second.count("mean")) return NAN;
    const auto& m = e->second.at("mean");
    return m.count(column) ? m.at(column) : NAN;
}

std::string stripSvgHeader(const std::string& s) {
    const std::size_t at = s.find("<svg");
    return at == std::string::npos ? "" : s.substr(at);
}

Plotter::Plotter(std::string scratch, std::vector<std::string>& warnings)
    : scratch_(std::move(scratch)), warnings_(warnings) {
    enabled_ = std::system("gnuplot --version > /dev/null 2>&1") == 0;
    if (!enabled_)
        warnings_.push_back("gnuplot not found: report.html has tables only (install gnuplot-nox)");
}

std::string Plotter::plot(const std::string& name, const std::string& script) {
    if (!enabled_) return "";
    const std::string gp = scratch_ + "/" + name + ".gp", svg = scratch_ + "/" + name + ".svg";
    {
        std::ofstream f(gp);
        f << "set terminal svg size 760,340 fixed font 'sans,11' background rgb 'white'\n"
          << "set output '" << svg << "'\nset datafile separator ','\nset key outside right top\n"
          << "set grid\n"
          << script;
    }
    const std::string cmd = "gnuplot '" + gp + "' > '" + scratch_ + "/" + name + ".log' 2>&1";
    if (std::system(cmd.c_str()) != 0) {
        warnings_.push_back("gnuplot failed on plot " + name + " (see " + scratch_ + ")");
        return "";
    }
    return stripSvgHeader(slurp(svg));
}

std::string Plotter::file(const std::string& name) const {
    std::ifstream f(scratch_ + "/" + name + ".svg", std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

std::string Plotter::figure(const std::string& title, const std::string& name,
                            const std::string& script) {
    if (!enabled_) return "";
    return "<div class='fig'><p>" + title + "</p>" + plot(name, script) + "</div>\n";
}

const std::vector<Level>& levels() {
    static const std::vector<Level> l = {
        {"sparse", "exp1-sparse-normal", "exp2-sparse-dense", "exp1", "exp2"},
        {"sub-urban", "exp5-suburban-normal", "exp6-suburban-dense", "exp5", "exp6"},
        {"dense urban", "exp3-dense-normal", "exp4-dense-dense", "exp3", "exp4"}};
    return l;
}

const std::vector<PaperRow>& paperRows() {
    static const std::vector<PaperRow> rows = {
        {"Lateral (m)", "lateral_m", "lateral", "mean", 2},
        {"Longitudinal (m)", "longitudinal_m", "longitudinal", "mean", 2},
        {"Altitude (m)", "altitude_m", "altitude", "mean", 2},
        {"Reliability C<sub>p</sub>&radic;U (m)", "reliability_m", "reliability", "mean", 2},
        {"2D, paper: lat + long (m)", "paper_2d_m", "paper_2d", "mean", 2},
        {"2D gradient, paper (m/s)", "gradient_2d_m_per_s", "paper_gradient_2d", "", 3},
        {"3D, paper: lat + long + alt (m)", "paper_3d_m", "paper_3d", "mean", 2},
        {"3D gradient, paper (m/s)", "gradient_3d_m_per_s", "paper_gradient_3d", "", 3},
        {"3D Euclidean (m)", "", "error_3d", "mean", 2},
        {"Coverage of the 3D error by C<sub>p</sub>&radic;U", "", "coverage", "", 2},
        {"Coverage by the 95 % radius", "", "coverage_95", "", 2},
        {"ATE RMSE (m)", "", "ate_rmse_m", "", 2},
    };
    return rows;
}

double oursValue(const json& eval, const PaperRow& r, bool sd) {
    if (!sd) return jsonNumber(eval, r.key, r.sub);
    if (r.sub == "mean") return jsonNumber(eval, r.key, "std");
    return r.pub_key.empty() ? NAN : jsonNumber(eval, r.key + "_std");
}

double publishedValue(const Published& p, const std::string& exp, const PaperRow& r, const char* stat) {
    if (r.pub_key.empty() || !p.count(exp) || !p.at(exp).count(stat)) return NAN;
    const auto& m = p.at(exp).at(stat);
    return m.count(r.pub_key) ? m.at(r.pub_key) : NAN;
}

std::string meanStdText(double mean, double sd, int prec, const std::string& sep) {
    if (std::isnan(mean)) return "n/a";
    return num(mean, prec) + (std::isnan(sd) ? "" : sep + num(sd, prec));
}

double paperModeNumber(const json& scenarios, const std::string& name, const std::string& key,
                       const std::string& sub) {
    for (const json& e : scenarios)
        if (e["name"] == name) return jsonNumber(e["paper_mode"], key, sub);
    return NAN;
}

}  // namespace detail
}  // namespace ndtslam::report
