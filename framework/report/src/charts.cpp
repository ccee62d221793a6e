// The report's charts: a bar chart of one table column, and a line plot of series over time.
#include <algorithm>
#include <cmath>
#include <limits>

#include "report_internal.hpp"

namespace attitude::report {
namespace {

constexpr double kWidth = 960;             // px, the page's content width
constexpr double kLeft = 66, kRight = 14;  // plot area margins
constexpr double kTickFont = 11;  // px, tick and group labels
constexpr const char *kNeutral = "#5b7083";  // bars that are not a filter's (recording statistics)

std::string axis_title(const std::string &header) {
  const std::string u = unit_of(header);
  return u.empty() ? header : header + " (" + u + ")";
}

// Grid lines, tick labels and the y-axis title of a plot area [x0, x1] x [y_top, y_bottom].
void y_axis(Svg &svg, const Ticks &ticks, double x0, double x1, double y_top, double y_bottom,
            const std::string &title) {
  const double span = ticks.hi - ticks.lo;
  std::string grid;
  for (double v : ticks.values) {
    const double y = y_bottom - (v - ticks.lo) / span * (y_bottom - y_top);
    grid += "M" + fixed(x0, 1) + " " + fixed(y, 2) + "H" + fixed(x1, 1);
    svg.text(x0 - 7, y + 4, fixed(v, ticks.decimals), "class=\"tk\" text-anchor=\"end\"");
  }
  svg.path(grid, "class=\"grid\" fill=\"none\" stroke=\"#e6e9ed\" stroke-width=\"1\"");
  const double cy = (y_top + y_bottom) / 2;
  svg.text(16, cy, title, "class=\"ax\" text-anchor=\"middle\" transform=\"rotate(-90 16 " + fixed(cy, 2) + ")\"");
}

}  // namespace

std::string bar_chart(const TableFile &t, const TableModel &m, std::size_t column, Palette &palette,
                      const std::string &id) {
  const std::string header = t.columns[column], unit = unit_of(header);
  struct Bar {
    std::size_t group, slot, row;
    CellValue v;
    std::string color, tip;
  };
  // Groups along x, slots (one per series) within a group.
  std::vector<std::string> group_labels;
  std::size_t slots = 1;
  std::vector<Bar> bars;
  std::vector<LegendItem> legend;
  auto index_of = [](const std::vector<std::string> &v, const std::string &s) {
    return static_cast<std::size_t>(std::find(v.begin(), v.end(), s) - v.begin());
  };
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    const auto &row = t.rows[r];
    Bar b{0, 0, r, parse_cell(row[column]), "", ""};
    switch (m.layout) {
      case TableModel::kGrouped:
        b.group = index_of(m.groups, m.row_group[r]);
        b.slot = index_of(m.series, row[0]);
        b.color = palette.color(row[0]);
        b.tip = row[0] + " · " + row[1];
        break;
      case TableModel::kFlat:
        b.group = group_labels.size();
        group_labels.push_back(row[1]);
        b.color = palette.color(row[0]);
        b.tip = row[0] + " · " + row[1];
        break;
      case TableModel::kSingle:
        b.group = group_labels.size();
        group_labels.push_back(row[0]);
        b.color = palette.color(row[0]);
        b.tip = row[0] + (m.label_columns > 1 ? " · " + row[1] : std::string());
        break;
      case TableModel::kPlain:
        b.group = group_labels.size();
        group_labels.push_back(row[0]);
        b.color = kNeutral;
        b.tip = row[0];
        break;
    }
    b.tip += ": " + row[column] + (unit.empty() || !b.v.has ? "" : " " + unit);
    bars.push_back(b);
  }
  if (m.layout == TableModel::kGrouped) {
    group_labels = m.groups;
    slots = m.series.size();
  }
  if (m.layout == TableModel::kGrouped || (m.layout == TableModel::kFlat && m.series.size() > 1))
    for (const auto &s : m.series) legend.push_back({s, palette.color(s)});
  const std::size_t groups = group_labels.size();
  const bool mean_last =
      m.layout == TableModel::kGrouped && !group_labels.empty() && group_labels.back() == "mean" && groups > 1;

  // Horizontal layout: bar width u; groups of `slots` bars separated by one bar width (1.5 before the mean).
  const double inner_w = kWidth - kLeft - kRight;
  double u, group_w, gap;
  if (slots > 1) {
    const double units =
        static_cast<double>(groups * slots) + static_cast<double>(groups - 1) + (mean_last ? 0.5 : 0.0);
    u = std::min(40.0, inner_w / units);
    group_w = u * static_cast<double>(slots);
    gap = u;
  } else {
    const double slot = inner_w / static_cast<double>(std::max<std::size_t>(groups, 1));
    u = std::min(56.0, slot * 0.72);
    group_w = slot;
    gap = 0;
  }
  const double used = static_cast<double>(groups) * group_w + static_cast<double>(groups ? groups - 1 : 0) * gap +
                      (mean_last ? gap / 2 : 0);
  const double x_start = kLeft + (inner_w - used) / 2;
  auto group_x = [&](std::size_t g) {
    return x_start + static_cast<double>(g) * (group_w + gap) + (mean_last && g + 1 == groups ? gap / 2 : 0);
  };
  auto bar_x = [&](const Bar &b) {
    if (slots > 1) return group_x(b.group) + static_cast<double>(b.slot) * u;
    return group_x(b.group) + (group_w - u) / 2;
  };
  const double bar_w = slots > 1 && u > 6 ? u - 1 : u;  // a hairline between adjacent bars

  // Value labels: horizontal above the bar when they fit, else rotated, else only in the tooltip.
  constexpr double kValueFont = 10;
  double widest = 0;
  for (const auto &b : bars) widest = std::max(widest, text_width(t.rows[b.row][column], kValueFont));
  const int label_mode = bar_w >= widest + 2 ? 1 : bar_w >= 9 ? 2 : 0;
  const double headroom = label_mode == 1 ? 16 : label_mode == 2 ? widest + 6 : 4;

  // Group labels under the axis, wrapped to the group's width.
  const double label_w = slots > 1 ? group_w + gap * 0.8 : group_w - 4;
  std::vector<std::vector<std::string>> label_lines;
  std::size_t max_lines = 1;
  bool fits = true;
  double longest = 0;
  for (const auto &g : group_labels) {
    auto lines = wrap_label(g, label_w, kTickFont);
    if (lines.size() > 4) {
      lines.resize(4);
      lines.back() += "…";
    }
    for (const auto &l : lines) fits = fits && text_width(l, kTickFont) <= label_w;
    longest = std::max(longest, text_width(g, kTickFont));
    max_lines = std::max(max_lines, lines.size());
    label_lines.push_back(lines);
  }
  // Labels that do not fit even wrapped are written whole, slanted at 40 degrees.
  constexpr double kSlant = 40;
  const double slant_h = std::min(longest, 260.0) * std::sin(kSlant * M_PI / 180) + 8;
  const double labels_h = fits ? static_cast<double>(max_lines) * 13 : slant_h;

  const double legend_h = legend_height(legend, inner_w);
  const double top = legend.empty() ? 14 : 10 + legend_h + 10, inner_h = 250;
  const double bottom_y = top + inner_h;
  const double height = bottom_y + 10 + labels_h + 22;

  double vmin = 0, vmax = 0;
  for (const auto &b : bars)
    if (b.v.has) vmin = std::min(vmin, b.v.value), vmax = std::max(vmax, b.v.value);
  if (!(vmax > 0) && !(vmin < 0)) vmax = 1;
  // The axis top leaves `headroom` px above the highest bar for its label.
  const double top_value = vmax > 0 ? vmax * inner_h / std::max(inner_h - headroom, 1.0) : 0;
  const Ticks ticks = nice_ticks(vmin, top_value, 5);
  auto y_of = [&](double v) { return bottom_y - (v - ticks.lo) / (ticks.hi - ticks.lo) * inner_h; };

  Svg svg(kWidth, height, "chart bar-chart", id,
          header + (description_of(header).empty() ? "" : ": " + description_of(header)));
  draw_legend(svg, legend, kLeft, 8, inner_w);
  y_axis(svg, ticks, kLeft, kWidth - kRight, top, bottom_y, axis_title(header));
  if (mean_last) {
    const double x = group_x(groups - 1) - gap * 0.75;
    svg.line(x, top, x, bottom_y + 4, "stroke=\"#c8ccd0\" stroke-dasharray=\"3 3\"");
  }
  const double y0 = y_of(0);
  for (const auto &b : bars) {
    const double x = bar_x(b);
    if (!b.v.has) {
      svg.text(x + bar_w / 2, y0 - 4, "×", "class=\"na\" text-anchor=\"middle\"");
      continue;
    }
    const double y = y_of(b.v.value), h = std::fabs(y0 - y);
    svg.rect(x, std::min(y, y0), bar_w, h,
             "class=\"bar\" fill=\"" + b.color + "\"" + (b.v.partial ? " fill-opacity=\"0.5\"" : ""), b.tip);
    const std::string &text = t.rows[b.row][column];
    const double ty = b.v.value >= 0 ? y - 4 : y + 12;
    if (label_mode == 1) {
      svg.text(x + bar_w / 2, ty, text, "class=\"val\" text-anchor=\"middle\"");
    } else if (label_mode == 2) {
      const double cx = x + bar_w / 2 + 3.5;
      svg.text(
          cx, ty, text,
          "class=\"val\" text-anchor=\"start\" transform=\"rotate(-90 " + fixed(cx, 2) + " " + fixed(ty, 2) + ")\"");
    }
  }
  svg.line(kLeft, y0, kWidth - kRight, y0, "stroke=\"#57606a\" stroke-width=\"1\"");
  for (std::size_t g = 0; g < groups; ++g) {
    const double cx = group_x(g) + group_w / 2;
    const bool mean = mean_last && g + 1 == groups;
    const std::string cls = std::string("class=\"tk") + (mean ? " mean" : "") + "\"";
    if (fits) {
      svg.text_lines(cx, bottom_y + 18, label_lines[g], 13, cls + " text-anchor=\"middle\"");
    } else {
      const double ty = bottom_y + 14;
      svg.text(cx + 3, ty, group_labels[g],
               cls + " text-anchor=\"end\" transform=\"rotate(-" + fixed(kSlant, 0) + " " + fixed(cx + 3, 2) + " " +
                   fixed(ty, 2) + ")\"");
    }
  }
  if (m.label_columns > 1 && m.layout != TableModel::kSingle)
    svg.text(kLeft + inner_w / 2, height - 6, t.columns[1], "class=\"ax\" text-anchor=\"middle\"");
  else if (m.layout == TableModel::kSingle || m.layout == TableModel::kPlain)
    svg.text(kLeft + inner_w / 2, height - 6, t.columns[0], "class=\"ax\" text-anchor=\"middle\"");
  return svg.str();
}

namespace {

// The polyline of y(t) at nb horizontal pixels: the first and last extreme of every pixel column in time
// order (what a full-resolution line draws at this width), the pen lifted over non-finite values.
template <class X, class Y>
Polyline decimate(const std::vector<double> &t, const std::vector<double> &y, double t0, double t1, int nb, X x_of,
                  Y y_of) {
  Polyline pl;
  int cur = -1;
  bool have = false;
  std::size_t imin = 0, imax = 0;
  auto flush = [&] {
    if (!have) return;
    const std::size_t a = std::min(imin, imax), b = std::max(imin, imax);
    pl.point(x_of(t[a]), y_of(y[a]));
    if (b != a) pl.point(x_of(t[b]), y_of(y[b]));
    have = false;
  };
  const std::size_t n = std::min(t.size(), y.size());
  const double span = t1 > t0 ? t1 - t0 : 1.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(y[i])) {
      flush();
      pl.gap();
      cur = -1;
      continue;
    }
    const int b = std::clamp(static_cast<int>(std::floor((t[i] - t0) / span * nb)), 0, nb - 1);
    if (b != cur) {
      flush();
      cur = b;
    }
    if (!have) {
      imin = imax = i;
      have = true;
    } else {
      if (y[i] < y[imin]) imin = i;
      if (y[i] > y[imax]) imax = i;
    }
  }
  flush();
  return pl;
}

}  // namespace

std::string line_plot(const LinePlot &p) {
  const double W = p.width > 0 ? p.width : kWidth;
  double t0 = std::numeric_limits<double>::infinity(), t1 = -t0, y0 = t0, y1 = -t0;
  for (const auto &l : p.lines) {
    const std::size_t n = std::min(l.t->size(), l.y->size());
    for (std::size_t i = 0; i < n; ++i) {
      t0 = std::min(t0, (*l.t)[i]);
      t1 = std::max(t1, (*l.t)[i]);
      if (std::isfinite((*l.y)[i])) y0 = std::min(y0, (*l.y)[i]), y1 = std::max(y1, (*l.y)[i]);
    }
  }
  if (!(t1 >= t0)) t0 = 0, t1 = 1;
  if (t1 == t0) t1 = t0 + 1;
  if (!(y1 >= y0)) y0 = 0, y1 = 1;
  for (const auto &r : p.references) y0 = std::min(y0, r.second), y1 = std::max(y1, r.second);
  if (p.include_zero) y0 = std::min(y0, 0.0), y1 = std::max(y1, 0.0);
  if (std::isfinite(p.y_lo) && std::isfinite(p.y_hi)) y0 = std::min(y0, p.y_lo), y1 = std::max(y1, p.y_hi);

  std::vector<LegendItem> legend;
  for (const auto &l : p.lines) legend.push_back({l.label, l.color, true, l.dashed});
  for (const auto &r : p.references) legend.push_back({r.first, "#57606a", true, true});
  bool unscored = false;
  if (p.mask)
    for (uint8_t s : *p.mask) unscored = unscored || !s;
  if (unscored) legend.push_back({"not scored", "", false, false, true});

  const double inner_w = W - kLeft - kRight, inner_h = p.plot_height > 0 ? p.plot_height : 220;
  const double top = 10 + legend_height(legend, inner_w) + 8, bottom_y = top + inner_h, height = bottom_y + 46;
  const Ticks yt = nice_ticks(y0, y1, 5);
  Ticks xt = nice_ticks(t0, t1, 10);
  auto x_of = [&](double t) { return kLeft + (t - t0) / (t1 - t0) * inner_w; };
  auto y_of = [&](double v) { return bottom_y - (v - yt.lo) / (yt.hi - yt.lo) * inner_h; };

  Svg svg(W, height, "chart line-plot", p.id, p.label);
  draw_legend(svg, legend, kLeft, 6, inner_w);
  if (unscored) {
    // Runs of not-scored samples, each up to the next sample's time.
    const auto &mt = *p.mask_t;
    const auto &mk = *p.mask;
    for (std::size_t i = 0; i < mk.size() && i < mt.size();) {
      if (mk[i]) {
        ++i;
        continue;
      }
      std::size_t j = i;
      while (j < mk.size() && !mk[j]) ++j;
      const double a = std::max(t0, mt[i]), b = std::min(t1, j < mt.size() ? mt[j] : mt.back());
      if (b > a)
        svg.rect(x_of(a), top, x_of(b) - x_of(a), inner_h, "class=\"unscored\" fill=\"#000\" fill-opacity=\"0.05\"");
      i = j;
    }
  }
  y_axis(svg, yt, kLeft, W - kRight, top, bottom_y, p.y_label);
  // Time ticks inside the data's range.
  std::string ticks;
  for (double v : xt.values) {
    if (v < t0 - 1e-9 * (t1 - t0) || v > t1 + 1e-9 * (t1 - t0)) continue;
    const double x = x_of(v);
    ticks += "M" + fixed(x, 2) + " " + fixed(bottom_y, 1) + "v5";
    svg.text(x, bottom_y + 18, fixed(v, xt.decimals), "class=\"tk\" text-anchor=\"middle\"");
  }
  svg.path(ticks, "fill=\"none\" stroke=\"#57606a\" stroke-width=\"1\"");
  svg.text(kLeft + inner_w / 2, height - 8, "time (s)", "class=\"ax\" text-anchor=\"middle\"");
  if (yt.lo < 0 && yt.hi > 0) svg.line(kLeft, y_of(0), W - kRight, y_of(0), "stroke=\"#8c959f\" stroke-width=\"1\"");
  for (const auto &r : p.references)
    svg.line(kLeft, y_of(r.second), W - kRight, y_of(r.second),
             "stroke=\"#57606a\" stroke-width=\"1.2\" stroke-dasharray=\"5 4\"");
  const int nb = static_cast<int>(std::lround(inner_w));
  for (const auto &l : p.lines) {
    const Polyline pl = decimate(*l.t, *l.y, t0, t1, nb, x_of, y_of);
    if (pl.points() == 0) continue;
    svg.raw("<path class=\"series\" d=\"" + pl.data() + "\" fill=\"none\" stroke=\"" + l.color +
            "\" stroke-width=\"1.3\" stroke-linejoin=\"round\" stroke-opacity=\"0.9\"" +
            (l.dashed ? " stroke-dasharray=\"5 3\"" : "") + "><title>" + esc(l.label) + "</title></path>");
  }
  svg.raw("<path d=\"M" + fixed(kLeft, 1) + " " + fixed(top, 1) + "V" + fixed(bottom_y, 1) + "H" +
          fixed(W - kRight, 1) + "\" fill=\"none\" stroke=\"#57606a\" stroke-width=\"1\"/>");
  return svg.str();
}

}  // namespace attitude::report
