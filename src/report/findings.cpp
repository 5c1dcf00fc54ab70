// Across scenarios: the paper's Figures 14-15 and its section 5 findings, each checked on our
// paper-mode runs (never forced).
#include <algorithm>
#include <cmath>
#include <fstream>

#include "common.hpp"

namespace ndtslam::report::detail {

namespace {

double gradient(const json& scenarios, const char* name) {
    return paperModeNumber(scenarios, name, "paper_gradient_3d");
}

json finding(const std::string& claim, bool known, bool ok, const std::string& evidence) {
    return {{"finding", claim},
            {"reproduced", known ? json(ok) : json(nullptr)},
            {"evidence", evidence}};
}

json errorGrowsWithTraffic(const json& sc) {
    bool ok = true, known = true;
    std::string ev;
    for (const Level& l : levels()) {
        const double n = paperModeNumber(sc, l.normal, "paper_3d", "mean");
        const double d = paperModeNumber(sc, l.dense, "paper_3d", "mean");
        known = known && !std::isnan(n) && !std::isnan(d);
        ok = ok && d > n;
        ev += std::string(l.label) + ": " + num(n, 2) + " m normal, " + num(d, 2) + " m dense; ";
    }
    return finding("The mean 3D error grows with traffic at every urbanization level", known, ok,
                   ev);
}

json denseUrbanGradient(const json& sc) {
    auto mean = [&](const Level& l) {
        return 0.5 * (gradient(sc, l.normal) + gradient(sc, l.dense));
    };
    const double sp = mean(levels()[0]), su = mean(levels()[1]), de = mean(levels()[2]);
    const bool ok = de > 2.0 * std::max(sp, su) && std::abs(sp - su) < 0.5 * std::max(sp, su);
    return finding(
        "The 3D error gradient in dense urban is much larger (over 2x) than in sparse and "
        "sub-urban, which are "
        "similar (within 50 %)",
        !std::isnan(sp + su + de), ok,
        "mean gradient sparse " + num(sp) + ", sub-urban " + num(su) + ", dense urban " + num(de) +
            " m/s");
}

json altitudeDominates(const json& sc) {
    bool ok = true, known = true;
    std::string ev;
    for (const char* n : {levels()[2].normal, levels()[2].dense}) {
        const double a = paperModeNumber(sc, n, "altitude", "mean");
        const double la = paperModeNumber(sc, n, "lateral", "mean");
        const double lo = paperModeNumber(sc, n, "longitudinal", "mean");
        known = known && !std::isnan(a + la + lo);
        ok = ok && a > la && a > lo;
        ev += std::string(n) + ": altitude " + num(a, 2) + ", lateral " + num(la, 2) +
              ", longitudinal " + num(lo, 2) + " m; ";
    }
    return finding("Altitude dominates the error in dense urban", known, ok, ev);
}

json reliabilityFollowsTraffic(const json& sc) {
    bool ok = true, known = true;
    std::string ev;
    for (const Level& l : levels()) {
        const double n = paperModeNumber(sc, l.normal, "coverage"),
                     d = paperModeNumber(sc, l.dense, "coverage");
        known = known && !std::isnan(n + d);
        ok = ok && n > 0.5 && d < 0.5;
        ev += std::string(l.label) + ": C_p sqrt(U) covers the 3D error in " + num(100 * n, 0) +
              " % (normal), " + num(100 * d, 0) + " % (dense) of epochs; ";
    }
    return finding(
        "The reliability C_p sqrt(U) over-estimates the error in normal traffic (covers it in most "
        "epochs) and "
        "under-estimates it in dense traffic",
        known, ok, ev);
}

std::string publishedCell(const Published& p, const char* exp) {
    const double v = publishedMean(p, exp, "gradient_3d_m_per_s");
    return std::isnan(v) ? "" : num(v);
}

}  // namespace

json findings(const json& scenarios) {
    return json::array({errorGrowsWithTraffic(scenarios), denseUrbanGradient(scenarios),
                        altitudeDominates(scenarios), reliabilityFollowsTraffic(scenarios)});
}

std::string findingsTable(const json& findings) {
    std::string h = "<table><tr><th>finding</th><th>reproduced?</th><th>evidence</th></tr>\n";
    for (const json& f : findings) {
        const std::string r = f["reproduced"].is_null()     ? "not checked"
                              : f["reproduced"].get<bool>() ? "yes"
                                                            : "no";
        h += "<tr><td>" + esc(f["finding"].get<std::string>()) + "</td><td class='" +
             (r == "yes" ? "yes" : "no") + "'>" + r + "</td><td>" +
             esc(f["evidence"].get<std::string>()) + "</td></tr>\n";
    }
    return h + "</table>\n";
}

std::string crossSection(const json& sc, const Published& published, Plotter& plots) {
    const std::string G = plots.scratch() + "/gradients.csv";
    {
        std::ofstream f(G);
        for (const Level& l : levels())
            f << '"' << l.label << "\"," << gradient(sc, l.normal) << ',' << gradient(sc, l.dense)
              << ',' << publishedMean(published, l.pub_normal, "gradient_3d_m_per_s") << ','
              << publishedMean(published, l.pub_dense, "gradient_3d_m_per_s") << '\n';
    }
    std::string h =
        "<h2>Across scenarios (Figures 14-15)</h2>\n<p>3D error gradient (paper's definition: "
        "lateral + "
        "longitudinal + altitude, growth per second) in paper mode, ours beside the published "
        "values.</p>\n";
    h += plots.figure("By traffic (Figure 14)", "fig14",
                      "set xrange [-0.3:1.6]\nset xtics ('normal' 0, 'dense' 1)\nset ylabel '3D "
                      "gradient (m/s)'\nplot '" +
                          G +
                          "' using (0):2:(1):($3-$2):($0+1) with vectors nohead lw 2 lc variable "
                          "title 'ours (solid)', '" +
                          G +
                          "' using (0):4:(1):($5-$4):($0+1) with vectors nohead lw 2 dt 2 lc "
                          "variable title 'paper "
                          "(dashed)', '" +
                          G + "' using (1):3:1 with labels left offset 1,0 notitle\n");
    h += plots.figure("By urbanization (Figure 15)", "fig15",
                      "set style data histogram\nset style histogram cluster gap 1\nset style fill "
                      "solid 0.8 border -1\n"
                      "set ylabel '3D gradient (m/s)'\nplot '" +
                          G +
                          "' using 2:xtic(1) title 'ours, normal', '' using 3 "
                          "title 'ours, dense', '' using 4 title 'paper, normal', '' using 5 title "
                          "'paper, dense'\n");
    h += "<table><tr><th>urbanization</th><th>ours normal</th><th>ours dense</th><th>paper "
         "normal</th><th>paper "
         "dense</th></tr>\n";
    for (const Level& l : levels())
        h += std::string("<tr><td>") + l.label + "</td><td>" + num(gradient(sc, l.normal)) +
             "</td><td>" + num(gradient(sc, l.dense)) + "</td><td>" +
             publishedCell(published, l.pub_normal) + "</td><td>" +
             publishedCell(published, l.pub_dense) + "</td></tr>\n";
    return h + "</table>\n";
}

}  // namespace ndtslam::report::detail
