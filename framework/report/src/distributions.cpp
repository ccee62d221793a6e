// The report's distributions of a score over the recordings, from run.json's jobs alone: the mean with its
// spread per filter, the cumulative distribution per filter, box plots per recording group (motion, device,
// magnetic perturbation, BROAD group, ...), and the score against a swept parameter.
#include <algorithm>
#include <attitude/core/number_text.hpp>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <set>

#include "report_internal.hpp"

namespace attitude::report {
namespace {

constexpr double kW = 960, kL = 66, kR = 14, kT = 14, kPlotH = 240;

// The values of one metric per filter label (ok jobs that scored something), in job order.
struct Samples {
  std::vector<std::string> labels;
  std::map<std::string, std::vector<std::pair<std::size_t, double>>> by_label;  // (recording index, value)
};

Samples collect(const RunSummary &r, double Scores::*field) {
  Samples s;
  for (const auto &j : r.jobs) {
    if (!j.ok || j.scores.n == 0 || !std::isfinite(j.scores.*field)) continue;
    if (!s.by_label.count(j.filter_label)) s.labels.push_back(j.filter_label);
    s.by_label[j.filter_label].emplace_back(j.recording_index, j.scores.*field);
  }
  return s;
}

double quantile(std::vector<double> v, double p) {  // linear interpolation between order statistics
  std::sort(v.begin(), v.end());
  const double h = p * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (h - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

struct Frame {  // a plot area with its axes
  Ticks x, y;
  double x0 = kL, x1 = kW - kR, y0 = kT, y1 = kT + kPlotH;
  double px(double v) const { return x0 + (v - x.lo) / (x.hi - x.lo) * (x1 - x0); }
  double py(double v) const { return y1 - (v - y.lo) / (y.hi - y.lo) * (y1 - y0); }
};

void draw_y(Svg &svg, const Frame &f, const std::string &title) {
  std::string grid;
  for (double v : f.y.values) {
    grid += "M" + fixed(f.x0, 1) + " " + fixed(f.py(v), 2) + "H" + fixed(f.x1, 1);
    svg.text(f.x0 - 7, f.py(v) + 4, fixed(v, f.y.decimals), "class=\"tk\" text-anchor=\"end\"");
  }
  svg.path(grid, "fill=\"none\" stroke=\"#e6e9ed\" stroke-width=\"1\"");
  const double cy = (f.y0 + f.y1) / 2;
  svg.text(16, cy, title, "class=\"ax\" text-anchor=\"middle\" transform=\"rotate(-90 16 " + fixed(cy, 2) + ")\"");
}

void draw_x(Svg &svg, const Frame &f, const std::string &title) {
  for (double v : f.x.values) {
    svg.line(f.px(v), f.y1, f.px(v), f.y1 + 4, "stroke=\"#57606a\" stroke-width=\"1\"");
    svg.text(f.px(v), f.y1 + 16, fixed(v, f.x.decimals), "class=\"tk\" text-anchor=\"middle\"");
  }
  svg.line(f.x0, f.y1, f.x1, f.y1, "stroke=\"#57606a\" stroke-width=\"1\"");
  svg.text((f.x0 + f.x1) / 2, f.y1 + 34, title, "class=\"ax\" text-anchor=\"middle\"");
}

void legend_of(Svg &svg, const std::vector<std::string> &labels, Palette &palette, double y, bool line) {
  std::vector<LegendItem> items;
  for (const auto &l : labels) items.push_back({l, palette.color(l), line});
  draw_legend(svg, items, kL, y, kW - kL - kR);
}

double legend_h(const std::vector<std::string> &labels) {
  std::vector<LegendItem> items;
  for (const auto &l : labels) items.push_back({l, "#000"});
  return legend_height(items, kW - kL - kR);
}

// Mean and standard deviation per filter (bars with +-1 sd whiskers), n under each bar.
std::string mean_sd_chart(const Samples &s, const std::string &what, Palette &palette, const std::string &id) {
  double hi = 0;
  struct Bar {
    std::string label;
    double mean, sd;
    std::size_t n;
  };
  std::vector<Bar> bars;
  for (const auto &l : s.labels) {
    const auto &v = s.by_label.at(l);
    double sum = 0, ss = 0;
    for (const auto &x : v) sum += x.second;
    const double mean = sum / static_cast<double>(v.size());
    for (const auto &x : v) ss += (x.second - mean) * (x.second - mean);
    const double sd = v.size() > 1 ? std::sqrt(ss / static_cast<double>(v.size() - 1)) : 0.0;
    bars.push_back({l, mean, sd, v.size()});
    hi = std::max(hi, mean + sd);
  }
  Frame f;
  f.y = nice_ticks(0, hi > 0 ? hi : 1, 5);
  Svg svg(kW, kT + kPlotH + 44, "chart mean-sd", id, what + ": mean and standard deviation over the recordings");
  draw_y(svg, f, what);
  const double slot = (f.x1 - f.x0) / static_cast<double>(bars.size()), w = std::min(56.0, slot * 0.6);
  for (std::size_t i = 0; i < bars.size(); ++i) {
    const Bar &b = bars[i];
    const double cx = f.x0 + slot * (static_cast<double>(i) + 0.5);
    const std::string tip =
        b.label + ": mean " + fixed(b.mean, 3) + ", sd " + fixed(b.sd, 3) + ", n " + std::to_string(b.n);
    svg.rect(cx - w / 2, f.py(b.mean), w, f.py(0) - f.py(b.mean),
             "fill=\"" + palette.color(b.label) + "\" class=\"bar\"", tip);
    if (b.n > 1) {
      svg.line(cx, f.py(std::max(0.0, b.mean - b.sd)), cx, f.py(b.mean + b.sd),
               "class=\"sd\" stroke=\"#1f2328\" stroke-width=\"1.4\"");
      for (double y : {std::max(0.0, b.mean - b.sd), b.mean + b.sd})
        svg.line(cx - w / 5, f.py(y), cx + w / 5, f.py(y), "stroke=\"#1f2328\" stroke-width=\"1.4\"");
    }
    svg.text_lines(cx, f.y1 + 15, wrap_label(b.label, slot - 4, 11), 12, "class=\"tk\" text-anchor=\"middle\"");
    svg.text(cx, f.py(b.mean + b.sd) - 4, fixed(b.mean, 2) + (b.n > 1 ? " ± " + fixed(b.sd, 2) : ""),
             "class=\"val\" text-anchor=\"middle\"");
  }
  svg.line(f.x0, f.y1, f.x1, f.y1, "stroke=\"#57606a\" stroke-width=\"1\"");
  return svg.str();
}

// Empirical CDF per filter: the fraction of recordings whose score is at most x.
std::string cdf_chart(const Samples &s, const std::string &what, Palette &palette, const std::string &id) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto &[l, v] : s.by_label)
    for (const auto &x : v) lo = std::min(lo, x.second), hi = std::max(hi, x.second);
  Frame f;
  f.x = nice_ticks(std::min(0.0, lo), hi > lo ? hi : lo + 1, 8);
  f.y = nice_ticks(0, 1, 5);
  const double lh = legend_h(s.labels);
  Svg svg(kW, kT + kPlotH + 48 + lh, "chart cdf", id, what + ": cumulative distribution over the recordings");
  draw_y(svg, f, "fraction of recordings");
  draw_x(svg, f, what);
  for (const auto &l : s.labels) {
    std::vector<double> v;
    for (const auto &x : s.by_label.at(l)) v.push_back(x.second);
    std::sort(v.begin(), v.end());
    std::string d = "M" + fixed(f.px(f.x.lo), 2) + " " + fixed(f.py(0), 2);
    for (std::size_t i = 0; i < v.size(); ++i) {
      d += "H" + fixed(f.px(v[i]), 2);
      d += "V" + fixed(f.py(static_cast<double>(i + 1) / static_cast<double>(v.size())), 2);
    }
    d += "H" + fixed(f.px(f.x.hi), 2);
    svg.path(d, "class=\"cdf\" fill=\"none\" stroke=\"" + palette.color(l) + "\" stroke-width=\"1.6\" data-label=\"" +
                    esc(l) + "\" data-n=\"" + std::to_string(v.size()) + "\"");
  }
  legend_of(svg, s.labels, palette, kT + kPlotH + 46, true);
  return svg.str();
}

// Box plots per value of a recording property: median, quartiles, whiskers at min and max; one box per
// filter in each group.
std::string box_chart(const Samples &s, const std::vector<std::string> &rec_group, const std::string &key,
                      const std::vector<std::string> &groups, const std::string &what, Palette &palette,
                      const std::string &id) {
  double hi = 0;
  for (const auto &[l, v] : s.by_label)
    for (const auto &x : v) hi = std::max(hi, x.second);
  Frame f;
  f.y = nice_ticks(0, hi > 0 ? hi : 1, 5);
  const double lh = legend_h(s.labels);
  Svg svg(kW, kT + kPlotH + 48 + lh, "chart box", id, what + " per " + key);
  draw_y(svg, f, what);
  const double gw = (f.x1 - f.x0) / static_cast<double>(groups.size());
  const double bw = std::min(28.0, gw * 0.8 / static_cast<double>(s.labels.size()));
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const double gx = f.x0 + gw * static_cast<double>(g);
    svg.text_lines(gx + gw / 2, f.y1 + 15, wrap_label(groups[g], gw - 4, 11), 12,
                   "class=\"tk\" text-anchor=\"middle\"");
    for (std::size_t k = 0; k < s.labels.size(); ++k) {
      std::vector<double> v;
      for (const auto &[rec, x] : s.by_label.at(s.labels[k]))
        if (rec_group[rec] == groups[g]) v.push_back(x);
      if (v.empty()) continue;
      const double q1 = quantile(v, 0.25), med = quantile(v, 0.5), q3 = quantile(v, 0.75);
      const double mn = *std::min_element(v.begin(), v.end()), mx = *std::max_element(v.begin(), v.end());
      const double cx = gx + gw / 2 + (static_cast<double>(k) - (static_cast<double>(s.labels.size()) - 1) / 2) * bw;
      const std::string c = palette.color(s.labels[k]);
      const std::string tip = s.labels[k] + " · " + key + " " + groups[g] + ": median " + fixed(med, 3) +
                              ", quartiles " + fixed(q1, 3) + "–" + fixed(q3, 3) + ", min " + fixed(mn, 3) + ", max " +
                              fixed(mx, 3) + ", n " + std::to_string(v.size());
      svg.line(cx, f.py(mn), cx, f.py(mx), "stroke=\"" + c + "\" stroke-width=\"1.2\"");
      svg.rect(cx - bw * 0.4, f.py(q3), bw * 0.8, std::max(1.0, f.py(q1) - f.py(q3)),
               "class=\"boxq\" fill=\"" + c + "\" fill-opacity=\"0.35\" stroke=\"" + c + "\"", tip);
      svg.line(cx - bw * 0.4, f.py(med), cx + bw * 0.4, f.py(med), "stroke=\"#1f2328\" stroke-width=\"1.6\"");
    }
  }
  svg.line(f.x0, f.y1, f.x1, f.y1, "stroke=\"#57606a\" stroke-width=\"1\"");
  legend_of(svg, s.labels, palette, kT + kPlotH + 46, false);
  return svg.str();
}

// Mean score per parameter set against the one parameter a filter sweeps (numeric values only).
std::string sweep_chart(const RunSummary &r, std::size_t fi, const std::string &key, double Scores::*field,
                        const std::string &what, Palette &palette, const std::string &id) {
  const FilterProvenance &fp = r.filters[fi];
  std::vector<std::pair<double, double>> pts;  // value, mean score
  for (std::size_t ps = 0; ps < fp.param_sets.size(); ++ps) {
    double x = std::numeric_limits<double>::quiet_NaN();
    for (const auto &[k, v] : fp.param_sets[ps])
      if (k == key) {
        if (!parse_number(v, x, NonFinite::accepted)) x = std::numeric_limits<double>::quiet_NaN();
      }
    double sum = 0;
    std::size_t n = 0;
    for (const auto &j : r.jobs)
      if (j.filter_index == fi && j.param_set == ps && j.ok && j.scores.n && std::isfinite(j.scores.*field))
        sum += j.scores.*field, ++n;
    if (std::isfinite(x) && n) pts.emplace_back(x, sum / static_cast<double>(n));
  }
  if (pts.size() < 2) return {};
  std::sort(pts.begin(), pts.end());
  double ylo = pts[0].second, yhi = ylo;
  for (const auto &p : pts) ylo = std::min(ylo, p.second), yhi = std::max(yhi, p.second);
  Frame f;
  f.x =
      nice_ticks(pts.front().first, pts.back().first > pts.front().first ? pts.back().first : pts.front().first + 1, 8);
  f.y = nice_ticks(std::min(0.0, ylo), yhi > 0 ? yhi : 1, 5);
  Svg svg(kW, kT + kPlotH + 48, "chart sweep", id, what + " against " + key + " (" + fp.name + ")");
  draw_y(svg, f, what + " (mean)");
  draw_x(svg, f, key);
  // The color of the filter's first parameter set, as in the other charts.
  std::string first_label = fp.name;
  for (const auto &j : r.jobs)
    if (j.filter_index == fi) {
      first_label = j.filter_label;
      break;
    }
  const std::string c = palette.color(first_label);
  std::string d;
  for (const auto &p : pts) d += (d.empty() ? "M" : "L") + fixed(f.px(p.first), 2) + " " + fixed(f.py(p.second), 2);
  svg.path(d, "fill=\"none\" stroke=\"" + c + "\" stroke-width=\"1.6\"");
  const auto best = std::min_element(pts.begin(), pts.end(), [](auto &a, auto &b) { return a.second < b.second; });
  for (const auto &p : pts) {
    const bool is_best = &p == &*best;
    svg.raw("<circle class=\"pt\" cx=\"" + fixed(f.px(p.first), 2) + "\" cy=\"" + fixed(f.py(p.second), 2) + "\" r=\"" +
            (is_best ? "5" : "3.5") + "\" fill=\"" + (is_best ? "#1f2328" : c) + "\"><title>" + esc(key) + " = " +
            esc(fixed(p.first, 6)) + ": " + esc(fixed(p.second, 3)) + "</title></circle>");
  }
  return svg.str();
}

// A recording's property for the box plots: its info value, and for a BROAD trial without a "group" the
// benchmark's group from its name (NN_undisturbed_... / NN_disturbed_...).
std::string property(const RecordingSummary &rec, const std::string &key) {
  if (const auto it = rec.info.find(key); it != rec.info.end()) return it->second;
  const auto ds = rec.info.find("dataset");
  if (key != "group" || ds == rec.info.end() || ds->second != "BROAD") return {};
  const std::size_t a = rec.name.find('_');
  if (a == std::string::npos) return {};
  const std::size_t b = rec.name.find('_', a + 1);
  const std::string g = rec.name.substr(a + 1, b == std::string::npos ? std::string::npos : b - a - 1);
  return g == "undisturbed" || g == "disturbed" ? g : std::string();
}

}  // namespace

void distributions_section(std::string &o, const ReportData &d, Palette &palette) {
  const RunSummary &r = d.run;
  bool broad = false;
  for (const auto &rec : r.recordings)
    if (auto it = rec.info.find("dataset"); it != rec.info.end() && it->second == "BROAD") broad = true;
  const MetricInfo *m = find_metric(broad ? "total_rmse" : "qad_mean");
  if (!m) return;
  const Samples s = collect(r, m->field);
  std::size_t most = 0;
  for (const auto &[l, v] : s.by_label) most = std::max(most, v.size());
  std::vector<std::size_t> swept;
  for (std::size_t fi = 0; fi < r.filters.size(); ++fi)
    if (r.filters[fi].param_sets.size() > 1) swept.push_back(fi);
  if (most < 2 && swept.empty()) return;  // one recording per filter and no sweep: the tables say it all
  const std::string what = std::string(m->header) + " (deg)";
  o += "<section class=\"card\" id=\"distributions\"><h2>Distributions</h2><div class=\"sub\">" + esc(m->description) +
       ", one value per job (filter × recording), from run.json</div>";
  if (most >= 2) {
    o += "<figure><figcaption>Mean and spread <span class=\"muted\">— bar: mean over the recordings; whiskers: ±1 "
         "standard deviation</span></figcaption>" +
         mean_sd_chart(s, what, palette, "dist-mean-sd") + "</figure>";
    o += "<figure><figcaption>Cumulative distribution <span class=\"muted\">— the fraction of recordings with an error "
         "at most x</span></figcaption>" +
         cdf_chart(s, what, palette, "dist-cdf") + "</figure>";
    for (const char *key : {"group", "motion", "device", "platform", "mag_perturbation", "user"}) {
      std::vector<std::string> rec_group, groups;
      for (const auto &rec : r.recordings) {
        rec_group.push_back(property(rec, key));
        const std::string &v = rec_group.back();
        if (!v.empty() && std::find(groups.begin(), groups.end(), v) == groups.end()) groups.push_back(v);
      }
      if (groups.size() < 2 || groups.size() > 24) continue;
      const std::string name = key == std::string("mag_perturbation") ? "magnetic perturbation"
                               : key == std::string("group")          ? "BROAD group"
                                                                      : key;
      o += "<figure><figcaption>By " + esc(name) +
           " <span class=\"muted\">— box: quartiles, line: median, whiskers: min and max</span></figcaption>" +
           box_chart(s, rec_group, name, groups, what, palette, std::string("dist-box-") + key) + "</figure>";
    }
  }
  for (std::size_t fi : swept) {
    std::vector<std::string> varying;
    const auto &sets = r.filters[fi].param_sets;
    for (std::size_t k = 0; k < sets[0].size(); ++k)
      for (const auto &set : sets)
        if (k < set.size() && set[k] != sets[0][k]) {
          varying.push_back(sets[0][k].first);
          break;
        }
    if (varying.size() != 1) continue;
    const std::string chart =
        sweep_chart(r, fi, varying[0], m->field, what, palette, "dist-sweep-" + std::to_string(fi));
    if (!chart.empty())
      o += "<figure><figcaption>" + esc(r.filters[fi].name) + ": score against " + esc(varying[0]) +
           " <span class=\"muted\">— mean over the recordings per parameter set; the best set is the dark "
           "point</span></figcaption>" +
           chart + "</figure>";
  }
  o += "</section>";
}

}  // namespace attitude::report
