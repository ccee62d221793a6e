// The report's SVG text: escaping, numbers, ticks, polylines, colors and legends (report_internal.hpp).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "report_internal.hpp"

namespace attitude::report {

std::string esc(const std::string &s) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      case '\'':
        o += "&#39;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

std::string fixed(double v, int decimals) {
  if (!std::isfinite(v)) return "0";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", std::max(0, decimals), v);
  std::string s = buf;
  if (s.find('.') != std::string::npos) {
    while (!s.empty() && s.back() == '0') s.pop_back();
    if (!s.empty() && s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

Ticks nice_ticks(double lo, double hi, int target) {
  Ticks t;
  if (!std::isfinite(lo) || !std::isfinite(hi)) lo = 0, hi = 1;
  if (hi < lo) std::swap(lo, hi);
  if (hi - lo < 1e-12 * std::max(1.0, std::fabs(hi))) {
    const double pad = std::fabs(hi) > 0 ? std::fabs(hi) * 0.1 : 1.0;
    lo -= pad;
    hi += pad;
  }
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = 10 * mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * mag >= raw * (1 - 1e-9)) {
      step = m * mag;
      break;
    }
  t.step = step;
  t.lo = std::floor(lo / step + 1e-9) * step;
  t.hi = std::ceil(hi / step - 1e-9) * step;
  // Digits after the point that tell ticks apart (2.5 x 10^k needs one more).
  const double l = std::log10(step);
  t.decimals = std::max(0, static_cast<int>(-std::floor(l + 1e-9)));
  if (std::fabs(step / std::pow(10.0, std::floor(l + 1e-9)) - 2.5) < 1e-6) ++t.decimals;
  for (double v = t.lo; v <= t.hi + step * 1e-6; v += step) t.values.push_back(std::fabs(v) < step * 1e-9 ? 0.0 : v);
  return t;
}

double text_width(const std::string &s, double font_px) {
  // Count UTF-8 code points (continuation bytes are 10xxxxxx); DejaVu/Arial-like sans fonts average
  // about 0.6 em per character of mixed text, digits 0.64 em in DejaVu: use 0.62 em.
  std::size_t n = 0;
  for (unsigned char c : s) n += (c & 0xC0) != 0x80 ? 1 : 0;
  return static_cast<double>(n) * 0.62 * font_px;
}

std::vector<std::string> wrap_label(const std::string &s, double max_px, double font_px) {
  std::vector<std::string> parts;  // pieces, each ending with its break character
  std::string cur;
  for (char c : s) {
    cur += c;
    if (c == '_' || c == '-' || c == ' ' || c == ',' || c == '/' || c == '=') {
      parts.push_back(cur);
      cur.clear();
    }
  }
  if (!cur.empty()) parts.push_back(cur);
  std::vector<std::string> lines;
  std::string line;
  for (const auto &p : parts) {
    if (!line.empty() && text_width(line + p, font_px) > max_px) {
      lines.push_back(line);
      line.clear();
    }
    line += p;
  }
  if (!line.empty()) lines.push_back(line);
  for (auto &l : lines)
    while (!l.empty() && l.back() == ' ') l.pop_back();
  return lines;
}

Svg::Svg(double width, double height, const std::string &cls, const std::string &id, const std::string &label)
    : w_(width), h_(height) {
  // Inline in HTML: the HTML parser puts <svg> in the SVG namespace, no xmlns needed.
  head_ = "<svg class=\"" + esc(cls) + "\"" + (id.empty() ? "" : " id=\"" + esc(id) + "\"") + " width=\"" +
          fixed(width, 1) + "\" height=\"" + fixed(height, 1) + "\" viewBox=\"0 0 " + fixed(width, 1) + " " +
          fixed(height, 1) + "\" role=\"img\" aria-label=\"" + esc(label) + "\"><title>" + esc(label) + "</title>";
}

void Svg::rect(double x, double y, double w, double h, const std::string &attrs, const std::string &title) {
  body_ += "<rect x=\"" + fixed(x, 4) + "\" y=\"" + fixed(y, 4) + "\" width=\"" + fixed(w, 4) + "\" height=\"" +
           fixed(h, 4) + "\" " + attrs;
  body_ += title.empty() ? "/>" : "><title>" + esc(title) + "</title></rect>";
}

void Svg::line(double x1, double y1, double x2, double y2, const std::string &attrs) {
  body_ += "<line x1=\"" + fixed(x1, 2) + "\" y1=\"" + fixed(y1, 2) + "\" x2=\"" + fixed(x2, 2) + "\" y2=\"" +
           fixed(y2, 2) + "\" " + attrs + "/>";
}

void Svg::text(double x, double y, const std::string &s, const std::string &attrs) {
  body_ += "<text x=\"" + fixed(x, 2) + "\" y=\"" + fixed(y, 2) + "\" " + attrs + ">" + esc(s) + "</text>";
}

void Svg::text_lines(double x, double y, const std::vector<std::string> &lines, double line_px,
                     const std::string &attrs) {
  body_ += "<text x=\"" + fixed(x, 2) + "\" y=\"" + fixed(y, 2) + "\" " + attrs + ">";
  for (std::size_t i = 0; i < lines.size(); ++i)
    body_ += "<tspan x=\"" + fixed(x, 2) + "\" dy=\"" + (i ? fixed(line_px, 2) : std::string("0")) + "\">" +
             esc(lines[i]) + "</tspan>";
  body_ += "</text>";
}

void Svg::path(const std::string &d, const std::string &attrs) {
  body_ += "<path d=\"" + d + "\" " + attrs + "/>";
}

std::string Svg::str() const {
  return head_ + body_ + "</svg>";
}

namespace {
// A signed number of tenths as decimal text: 12 -> "1.2", -3 -> "-.3", 10 -> "1".
void tenths(std::string &o, long v) {
  if (v < 0) {
    o += '-';
    v = -v;
  }
  const long whole = v / 10, frac = v % 10;
  if (whole) o += std::to_string(whole);
  if (frac) {
    o += '.';
    o += static_cast<char>('0' + frac);
  }
  if (!whole && !frac) o += '0';
}
}  // namespace

void Polyline::point(double x, double y) {
  const long ix = std::lround(x * 10), iy = std::lround(y * 10);
  if (!pen_down_) {
    if (!d_.empty()) d_ += ' ';
    d_ += 'M';
    tenths(d_, ix);
    d_ += ' ';
    tenths(d_, iy);
    pen_down_ = true;
    in_line_ = false;
  } else {
    if (ix == x_ && iy == y_) return;
    const long dx = ix - x_, dy = iy - y_;
    if (!in_line_) {
      d_ += 'l';
      in_line_ = true;
    } else if (dx >= 0) {
      d_ += ' ';
    }
    tenths(d_, dx);
    if (dy >= 0) d_ += ' ';
    tenths(d_, dy);
  }
  x_ = ix;
  y_ = iy;
  ++points_;
}

Palette::Palette(const std::vector<std::string> &labels) {
  for (const auto &l : labels) color(l);
}

std::string Palette::color(const std::string &label) {
  if (auto it = colors_.find(label); it != colors_.end()) return it->second;
  // Tableau 10 (with its yellow replaced by a darker ochre, readable as a thin line on white).
  static const char *kBase[] = {"#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f",
                                "#c9a227", "#b07aa1", "#ff9da7", "#9c755f", "#7f7f7f"};
  std::string c;
  if (next_ < 10) {
    c = kBase[next_];
  } else {
    // Golden-angle hues at fixed saturation and lightness (HSL 62%, 42%).
    const double h = std::fmod(static_cast<double>(next_ - 10) * 137.508 + 20.0, 360.0), s = 0.62, l = 0.42;
    const double ch = (1 - std::fabs(2 * l - 1)) * s, hp = h / 60.0, x = ch * (1 - std::fabs(std::fmod(hp, 2.0) - 1));
    double r = 0, g = 0, b = 0;
    if (hp < 1)
      r = ch, g = x;
    else if (hp < 2)
      r = x, g = ch;
    else if (hp < 3)
      g = ch, b = x;
    else if (hp < 4)
      g = x, b = ch;
    else if (hp < 5)
      r = x, b = ch;
    else
      r = ch, b = x;
    const double m = l - ch / 2;
    char buf[8];
    std::snprintf(buf, sizeof buf, "#%02x%02x%02x", static_cast<unsigned>(std::lround((r + m) * 255)),
                  static_cast<unsigned>(std::lround((g + m) * 255)), static_cast<unsigned>(std::lround((b + m) * 255)));
    c = buf;
  }
  ++next_;
  colors_[label] = c;
  return c;
}

namespace {
constexpr double kLegendFont = 12, kLegendRow = 18, kSwatch = 16, kItemGap = 18;
double item_width(const LegendItem &it) {
  return kSwatch + 6 + text_width(it.label, kLegendFont) + kItemGap;
}
}  // namespace

double legend_height(const std::vector<LegendItem> &items, double width) {
  if (items.empty()) return 0;
  double x = 0;
  int rows = 1;
  for (const auto &it : items) {
    const double w = item_width(it);
    if (x > 0 && x + w > width) {
      ++rows;
      x = 0;
    }
    x += w;
  }
  return rows * kLegendRow;
}

void draw_legend(Svg &svg, const std::vector<LegendItem> &items, double x0, double y0, double width) {
  if (items.empty()) return;
  std::string g = "<g class=\"legend\">";
  svg.raw(g);
  double x = 0, y = 0;
  for (const auto &it : items) {
    const double w = item_width(it);
    if (x > 0 && x + w > width) {
      y += kLegendRow;
      x = 0;
    }
    const double cy = y0 + y + kLegendRow / 2;
    if (it.shade) {
      svg.rect(x0 + x, cy - 6, kSwatch, 12,
               "fill=\"#000\" fill-opacity=\"0.07\" stroke=\"#c8ccd0\" stroke-width=\"0.5\"");
    } else if (it.line) {
      svg.line(x0 + x, cy, x0 + x + kSwatch, cy,
               "stroke=\"" + it.color + "\" stroke-width=\"2.5\"" + (it.dashed ? " stroke-dasharray=\"4 3\"" : ""));
    } else {
      svg.rect(x0 + x + 2, cy - 6, 12, 12, "fill=\"" + it.color + "\" rx=\"2\"");
    }
    svg.text(x0 + x + kSwatch + 6, cy + 4, it.label, "class=\"lg\"");
    x += w;
  }
  svg.raw("</g>");
}

}  // namespace attitude::report
