// The HTML report in a real browser: a small graph is run here on synthetic recordings (BROAD CSV format)
// with table, series and report sinks; headless Chromium then
//   1. renders the report and dumps its DOM: every plot is present and draws something (bars of non-zero
//      height, lines of at least two points), and nothing but the page itself is in it (no script);
//   2. takes a screenshot of one bar chart (the report's own <svg> and style, alone on a white page): the
//      PNG is decoded here (zlib) and the bars' heights in pixels are compared with the table's values.
// Exit status: 0 passed, 1 failed, 77 Chromium is not installed (CTest: Skipped).
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <attitude/core/synthetic.hpp>
#include <attitude/experiment/graph.hpp>
#include <attitude/hosting/plugin_registry.hpp>
#include <attitude/io/text_reader.hpp>
#include <attitude/runner/runner.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

using namespace attitude;
namespace fs = std::filesystem;

namespace {

int failures = 0;

void check(bool ok, const std::string &what) {
  std::printf("%s: %s\n", ok ? "ok" : "FAILED", what.c_str());
  if (!ok) ++failures;
}

void write_broad_csv(const Recording &r, const std::string &path) {
  std::ofstream f(path);
  f << "t,gx,gy,gz,ax,ay,az,mx,my,mz,qw,qx,qy,qz\n";
  f.precision(12);
  for (std::size_t i = 0; i < r.size(); ++i) {
    const att_sample &s = r.samples[i];
    const Quat &q = r.truth[i];
    f << static_cast<double>(s.t_ns) * 1e-9 << "," << s.gyro.x << "," << s.gyro.y << "," << s.gyro.z << "," << s.accel.x
      << "," << s.accel.y << "," << s.accel.z << "," << s.mag.x << "," << s.mag.y << "," << s.mag.z << "," << q.w()
      << "," << q.x() << "," << q.y() << "," << q.z() << "\n";
  }
  fs::path meta(path);
  meta.replace_extension(".meta.json");
  std::ofstream(meta) << "{\"sampling_rate_hz\": " << r.rate_hz << ", \"movement_intervals_samples_half_open\": [[100, "
                      << r.size() << "]]}";
}

// Runs Chromium headless on `url` with the flags that keep it off the network; returns its exit status.
int chromium(const std::string &exe, const std::string &work, const std::string &args, const std::string &url,
             const std::string &stdout_file) {
  static int n = 0;
  const std::string profile = work + "/profile-" + std::to_string(n++);  // a fresh profile each time
  fs::create_directories(profile);
  const std::string cmd = "timeout 120 " + exe +
                          " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run"
                          " --disable-background-networking --disable-component-update --disable-sync"
                          " --hide-scrollbars --force-device-scale-factor=1 --user-data-dir=" +
                          profile + " " + args + " '" + url + "' > '" + stdout_file + "' 2>> '" + work +
                          "/chromium.log'";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string attr(const std::string &tag, const std::string &name) {
  const std::string key = " " + name + "=\"";
  const std::size_t p = tag.find(key);
  if (p == std::string::npos) return {};
  const std::size_t b = p + key.size();
  return tag.substr(b, tag.find('"', b) - b);
}

std::vector<std::string> tags(const std::string &text, const std::string &prefix) {
  std::vector<std::string> v;
  for (std::size_t p = text.find(prefix); p != std::string::npos; p = text.find(prefix, p + 1))
    v.push_back(text.substr(p, text.find('>', p) - p + 1));
  return v;
}

// ------------------------------------------------------------------------------------------ PNG

struct Image {
  int w = 0, h = 0;
  std::vector<uint8_t> rgb;  // 3 bytes per pixel, rows top to bottom
  const uint8_t *at(int x, int y) const {
    return &rgb[(static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)) * 3];
  }
};

uint32_t be32(const unsigned char *p) {
  return (uint32_t(p[0]) << 24) | (uint32_t(p[1]) << 16) | (uint32_t(p[2]) << 8) | p[3];
}

// An 8-bit RGB or RGBA, non-interlaced PNG (what Chromium writes); throws on anything else.
Image decode_png(const std::string &bytes) {
  const auto *b = reinterpret_cast<const unsigned char *>(bytes.data());
  if (bytes.size() < 8 || std::memcmp(b, "\x89PNG\r\n\x1a\n", 8) != 0) throw std::runtime_error("not a PNG file");
  Image img;
  int channels = 0;
  std::string idat;
  for (std::size_t p = 8; p + 12 <= bytes.size();) {
    const uint32_t len = be32(b + p);
    const std::string type(bytes, p + 4, 4);
    if (p + 12 + len > bytes.size()) throw std::runtime_error("truncated PNG chunk " + type);
    const unsigned char *d = b + p + 8;
    if (type == "IHDR") {
      img.w = static_cast<int>(be32(d));
      img.h = static_cast<int>(be32(d + 4));
      if (d[8] != 8 || (d[9] != 2 && d[9] != 6) || d[12] != 0)
        throw std::runtime_error("PNG: only 8-bit RGB/RGBA non-interlaced images are decoded here");
      channels = d[9] == 6 ? 4 : 3;
    } else if (type == "IDAT") {
      idat.append(reinterpret_cast<const char *>(d), len);
    } else if (type == "IEND") {
      break;
    }
    p += 12 + len;
  }
  if (!channels || img.w <= 0 || img.h <= 0) throw std::runtime_error("PNG without IHDR");
  const std::size_t stride = static_cast<std::size_t>(img.w) * static_cast<std::size_t>(channels);
  std::vector<unsigned char> raw((stride + 1) * static_cast<std::size_t>(img.h));
  uLongf raw_len = static_cast<uLongf>(raw.size());
  if (uncompress(raw.data(), &raw_len, reinterpret_cast<const Bytef *>(idat.data()), static_cast<uLong>(idat.size())) !=
          Z_OK ||
      raw_len != raw.size())
    throw std::runtime_error("PNG: bad image data");
  // Undo the per-row filters (PNG spec section 9).
  std::vector<unsigned char> prev(stride, 0), cur(stride);
  img.rgb.resize(static_cast<std::size_t>(img.w) * static_cast<std::size_t>(img.h) * 3);
  for (int y = 0; y < img.h; ++y) {
    const unsigned char *row = &raw[static_cast<std::size_t>(y) * (stride + 1)];
    const int filter = row[0];
    for (std::size_t i = 0; i < stride; ++i) {
      const int a = i >= static_cast<std::size_t>(channels) ? cur[i - static_cast<std::size_t>(channels)] : 0,
                up = prev[i],
                c = i >= static_cast<std::size_t>(channels) ? prev[i - static_cast<std::size_t>(channels)] : 0;
      int pred = 0;
      switch (filter) {
        case 0:
          pred = 0;
          break;
        case 1:
          pred = a;
          break;
        case 2:
          pred = up;
          break;
        case 3:
          pred = (a + up) / 2;
          break;
        case 4: {
          const int p0 = a + up - c, pa = std::abs(p0 - a), pb = std::abs(p0 - up), pc = std::abs(p0 - c);
          pred = (pa <= pb && pa <= pc) ? a : pb <= pc ? up : c;
          break;
        }
        default:
          throw std::runtime_error("PNG: unknown row filter");
      }
      cur[i] = static_cast<unsigned char>((row[1 + i] + pred) & 0xff);
    }
    for (int x = 0; x < img.w; ++x)
      for (int k = 0; k < 3; ++k)
        img.rgb[(static_cast<std::size_t>(y) * static_cast<std::size_t>(img.w) + static_cast<std::size_t>(x)) * 3 +
                static_cast<std::size_t>(k)] =
            cur[static_cast<std::size_t>(x) * static_cast<std::size_t>(channels) + static_cast<std::size_t>(k)];
    std::swap(prev, cur);
  }
  return img;
}

std::array<int, 3> hex_color(const std::string &s) {
  const unsigned long v = std::strtoul(s.c_str() + 1, nullptr, 16);
  return {static_cast<int>((v >> 16) & 0xff), static_cast<int>((v >> 8) & 0xff), static_cast<int>(v & 0xff)};
}

// Index of the bar color a pixel has (each channel within 6 of it), or -1.
int color_index(const uint8_t *px, const std::vector<std::array<int, 3>> &colors) {
  for (std::size_t i = 0; i < colors.size(); ++i)
    if (std::abs(px[0] - colors[i][0]) <= 6 && std::abs(px[1] - colors[i][1]) <= 6 &&
        std::abs(px[2] - colors[i][2]) <= 6)
      return static_cast<int>(i);
  return -1;
}

struct MeasuredBar {
  int x0, x1, color;
  int height;  // px, at the bar's middle column
};

// Bars standing on a common baseline: per pixel column, the longest vertical run of one bar color; the
// baseline is the most common bottom of those runs; a bar is a stretch of adjacent columns of one color
// whose run ends on the baseline (legend swatches end elsewhere).
std::vector<MeasuredBar> measure_bars(const Image &img, const std::vector<std::array<int, 3>> &colors) {
  struct Run {
    int color = -1, bottom = -1, length = 0;
  };
  std::vector<Run> runs(static_cast<std::size_t>(img.w));
  std::map<int, int> bottoms;
  for (int x = 0; x < img.w; ++x) {
    Run best;
    for (int y = 0; y < img.h;) {
      const int c = color_index(img.at(x, y), colors);
      if (c < 0) {
        ++y;
        continue;
      }
      int e = y;
      while (e < img.h && color_index(img.at(x, e), colors) == c) ++e;
      if (e - y > best.length) best = {c, e - 1, e - y};
      y = e;
    }
    runs[static_cast<std::size_t>(x)] = best;
    if (best.length >= 3) ++bottoms[best.bottom];
  }
  int baseline = -1, votes = 0;
  for (const auto &[b, n] : bottoms)
    if (n > votes) baseline = b, votes = n;
  std::vector<MeasuredBar> bars;
  for (int x = 0; x < img.w;) {
    const Run &r = runs[static_cast<std::size_t>(x)];
    if (r.length < 1 || std::abs(r.bottom - baseline) > 1) {
      ++x;
      continue;
    }
    int e = x;
    while (e < img.w && runs[static_cast<std::size_t>(e)].color == r.color &&
           runs[static_cast<std::size_t>(e)].length >= 1 &&
           std::abs(runs[static_cast<std::size_t>(e)].bottom - baseline) <= 1)
      ++e;
    bars.push_back({x, e - 1, r.color, runs[static_cast<std::size_t>((x + e - 1) / 2)].length});
    x = e;
  }
  return bars;
}

}  // namespace

int main() {
  const char *env = std::getenv("ATTITUDE_CHROMIUM");
  const std::string exe = env && *env ? env : "/usr/bin/chromium";
  if (::access(exe.c_str(), X_OK) != 0) {
    std::printf("SKIPPED: Chromium is not installed (%s not found); tools/bootstrap.sh installs Debian's chromium\n",
                exe.c_str());
    return 77;
  }
  try {
    const std::string work = (fs::temp_directory_path() / ("attitude-browser-" + std::to_string(::getpid()))).string();
    fs::remove_all(work);
    fs::create_directories(work);

    // A results folder: three filter configurations on two recordings, with series and a report.
    SyntheticSpec a;
    a.segments = {{8, Vec3(0.3, 0.1, 0.2)}, {12, Vec3(-0.1, 0.2, -0.4)}};
    a.gyro_bias = Vec3(0.002, -0.003, 0.001);  // small: gyro integration's error stays comparable to the others
    a.gyro_noise = 0.01;
    a.accel_noise = 0.05;
    a.mag_noise = 0.5;
    write_broad_csv(synthesize(a), work + "/a_walk.csv");
    SyntheticSpec b = a;
    b.segments = {{15, Vec3(-0.2, 0.1, 0.1)}, {15, Vec3(0.05, -0.3, 0.2)}};
    b.seed = 7;
    write_broad_csv(synthesize(b), work + "/b_turn.csv");
    std::ofstream(work + "/g.yaml")
        << "experiment: browser\ndescription: Rendered by headless Chromium.\n"
        << "inputs:\n  - {type: broad, paths: [\"${GRAPH_DIR}/*.csv\"]}\n"
        << "filters:\n  - gyro\n  - {plugin: madgwick, params: {beta: 0.004}}\n  - {plugin: mahony, params: {kp: 0.02, "
           "ki: 0}}\n"
        << "sinks:\n  - {type: metrics, metrics: [qad_mean, yaw_mean], out: table.csv, print: false}\n"
        << "  - {type: series}\n  - {type: report}\n";
    PluginRegistry reg;
    reg.scan({ATTITUDE_TEST_BUILD_PLUGIN_DIR});
    Graph g = parse_graph(work + "/g.yaml");
    resolve_graph(g, reg);
    RunOptions opt;
    opt.output_dir = work + "/out";
    const RunSummary s = run_graph(g, opt);
    check(s.ok(), "the run succeeds");
    const std::string report = work + "/out/report.html";
    const std::string html = read_file(report);

    // 1. The rendered DOM.
    const int rc = chromium(exe, work, "--dump-dom", "file://" + report, work + "/dom.html");
    const std::string dom = read_file(work + "/dom.html");
    check(rc == 0 && dom.find("</html>") != std::string::npos,
          "Chromium renders the report and dumps its DOM (exit " + std::to_string(rc) + ")");
    const auto svg_tags = tags(dom, "<svg ");
    std::size_t n_bar = 0, n_line = 0;
    for (std::size_t i = 0; i < svg_tags.size(); ++i) {
      const std::size_t p = dom.find(svg_tags[i]), e = dom.find("</svg>", p);
      const std::string body = dom.substr(p, e - p);
      const std::string cls = attr(svg_tags[i], "class"), id = attr(svg_tags[i], "id");
      if (cls.find("bar-chart") != std::string::npos) {
        ++n_bar;
        double tallest = 0;
        for (const auto &r : tags(body, "<rect "))
          if (attr(r, "class") == "bar") tallest = std::max(tallest, std::strtod(attr(r, "height").c_str(), nullptr));
        check(tallest > 0, "bar chart " + id + " has bars (tallest " + std::to_string(tallest) + " px)");
      } else if (cls.find("line-plot") != std::string::npos) {
        ++n_line;
        std::size_t drawn = 0;
        for (const auto &t : tags(body, "<path "))
          if (attr(t, "class") == "series" && attr(t, "d").find('l') != std::string::npos) ++drawn;
        check(drawn == (id.size() > 4 && id.compare(id.size() - 4, 4, "-mag") == 0 ? 1u : 3u),
              "line plot " + id + " draws its lines (" + std::to_string(drawn) + ")");
      }
    }
    // The distributions over the two recordings: mean with spread, CDF (a step line per filter over its two
    // recordings, ending at fraction 1 at the plot's top).
    std::size_t n_cdf = 0, n_mean_bars = 0, n_sd = 0;
    for (std::size_t i = 0; i < svg_tags.size(); ++i) {
      const std::size_t p = dom.find(svg_tags[i]), e = dom.find("</svg>", p);
      const std::string body = dom.substr(p, e - p), cls = attr(svg_tags[i], "class");
      if (cls == "chart cdf")
        for (const auto &t : tags(body, "<path "))
          if (attr(t, "class") == "cdf" && attr(t, "data-n") == "2") ++n_cdf;
      if (cls == "chart mean-sd") {
        for (const auto &r : tags(body, "<rect "))
          if (attr(r, "class") == "bar" && std::strtod(attr(r, "height").c_str(), nullptr) > 0) ++n_mean_bars;
        for (const auto &l : tags(body, "<line "))
          if (attr(l, "class") == "sd") ++n_sd;
      }
    }
    check(n_cdf == 3, "the CDF draws one step line per filter over its 2 recordings (" + std::to_string(n_cdf) + ")");
    check(n_mean_bars == 3 && n_sd == 3, "mean bars with a standard-deviation whisker per filter (" +
                                             std::to_string(n_mean_bars) + " bars, " + std::to_string(n_sd) +
                                             " whiskers)");
    check(svg_tags.size() == tags(html, "<svg ").size(),
          "the DOM holds every <svg> of the file (" + std::to_string(svg_tags.size()) + ")");
    check(n_bar == 2, "2 bar charts (qad, yaw)");
    check(n_line == 2 * 5, "5 time plots per recording (QAD, yaw, pitch, roll, |m|)");
    check(dom.find("<script") == std::string::npos && dom.find("<table class=\"results\">") != std::string::npos,
          "no script in the DOM; the results table is there");

    // 2. A screenshot of the qad bar chart alone: the report's style and the chart's <svg>.
    const std::size_t st = html.find("<style>"), se = html.find("</style>");
    const std::size_t cp = html.find("<svg class=\"chart bar-chart\" id=\"bar-table-qad\""),
                      ce = html.find("</svg>", cp);
    if (st == std::string::npos || se == std::string::npos || cp == std::string::npos || ce == std::string::npos)
      throw std::runtime_error("the report has no style or no qad bar chart");
    const std::string chart = html.substr(cp, ce + 6 - cp);
    std::ofstream(work + "/chart.html") << "<!DOCTYPE html><html><head><meta charset=\"utf-8\">"
                                        << html.substr(st, se + 8 - st)
                                        << "</head><body style=\"margin:0;background:#fff\">" << chart
                                        << "</body></html>";
    const std::string png = std::string(ATTITUDE_BROWSER_OUT_DIR) + "/report-bar-chart.png";
    fs::remove(png);
    const int rc2 = chromium(exe, work, "--window-size=1000,600 --screenshot=" + png, "file://" + work + "/chart.html",
                             work + "/shot.out");
    check(rc2 == 0 && fs::exists(png), "Chromium takes a screenshot of the chart: " + png);
    const Image img = decode_png(read_file(png));
    check(img.w == 1000 && img.h == 600, "the screenshot is 1000 x 600 px");

    // The table's values, in the chart's left-to-right order: recordings in order (the means last),
    // within each the filters in table order.
    const YAML::Node t = YAML::LoadFile(work + "/out/table.json");
    struct Expected {
      std::size_t group, series;
      double value;
      std::string label;
    };
    std::vector<std::string> groups, series;
    std::vector<Expected> expected;
    for (const auto &row : t["rows"]) {
      const std::string f = row[0].as<std::string>(), r = row[1].as<std::string>();
      const std::string gk = r.rfind("mean (", 0) == 0 ? "~mean" : r;
      if (std::find(groups.begin(), groups.end(), gk) == groups.end()) groups.push_back(gk);
      if (std::find(series.begin(), series.end(), f) == series.end()) series.push_back(f);
    }
    std::sort(groups.begin(), groups.end());  // recordings by name as the run lists them; "~mean" last
    for (const auto &row : t["rows"]) {
      const std::string f = row[0].as<std::string>(), r = row[1].as<std::string>();
      const std::string gk = r.rfind("mean (", 0) == 0 ? "~mean" : r;
      expected.push_back({static_cast<std::size_t>(std::find(groups.begin(), groups.end(), gk) - groups.begin()),
                          static_cast<std::size_t>(std::find(series.begin(), series.end(), f) - series.begin()),
                          row[2].as<double>(), f + " on " + r});
    }
    std::sort(expected.begin(), expected.end(), [](const Expected &x, const Expected &y) {
      return std::make_pair(x.group, x.series) < std::make_pair(y.group, y.series);
    });
    // The filters' colors, as the chart's bars are filled.
    std::vector<std::array<int, 3>> colors;
    std::map<std::string, int> color_of;
    for (const auto &r : tags(chart, "<rect "))
      if (attr(r, "class") == "bar" && !color_of.count(attr(r, "fill"))) {
        color_of[attr(r, "fill")] = static_cast<int>(colors.size());
        colors.push_back(hex_color(attr(r, "fill")));
      }
    check(colors.size() == 3, "three filter colors in the chart");
    const auto bars = measure_bars(img, colors);
    check(bars.size() == expected.size(), "the screenshot shows " + std::to_string(bars.size()) +
                                              " bars, the table has " + std::to_string(expected.size()) + " values");
    if (bars.size() == expected.size()) {
      // Heights in pixels against the table: a bar's top edge is anti-aliased (+-1 px), the baseline may
      // lose or keep its row under the axis line (+-1 px, the same for all bars), so for the ratio to the
      // tallest bar, h_i - r_i h_max = e_i - r_i e_max + b (1 - r_i) with |e| <= 1, |b| <= 1: within 3 px.
      std::size_t tallest = 0;
      double vmax = 0;
      for (std::size_t i = 0; i < bars.size(); ++i) {
        if (bars[i].height > bars[tallest].height) tallest = i;
        vmax = std::max(vmax, expected[i].value);
      }
      const double hmax = bars[tallest].height;
      check(hmax >= 150,
            "the tallest bar is " + std::to_string(bars[tallest].height) + " px (>= 150 px: 3 px is <= 2%)");
      check(expected[tallest].value == vmax, "the tallest bar is the largest value (" + expected[tallest].label + ")");
      const std::vector<std::string> filters = series;
      for (std::size_t i = 0; i < bars.size(); ++i) {
        const double want = expected[i].value / vmax * hmax;
        char buf[256];
        std::snprintf(buf, sizeof buf, "%s: %.3f deg -> %d px, expected %.1f px (%+.1f%%)", expected[i].label.c_str(),
                      expected[i].value, bars[i].height, want, want > 0 ? (bars[i].height / want - 1) * 100 : 0.0);
        check(std::fabs(bars[i].height - want) <= 3.0, buf);
      }
      // And each bar has its filter's color (the filters' colors are in table order in the chart).
      bool colors_ok = true;
      for (std::size_t i = 0; i < bars.size(); ++i)
        colors_ok = colors_ok && bars[i].color == static_cast<int>(expected[i].series);
      check(colors_ok, "every bar has its filter's color");
    }

    // The whole page, for people to look at.
    const std::string page_png = std::string(ATTITUDE_BROWSER_OUT_DIR) + "/report-page.png";
    const int rc3 = chromium(exe, work, "--window-size=1100,2600 --screenshot=" + page_png, "file://" + report,
                             work + "/shot2.out");
    check(rc3 == 0 && fs::exists(page_png), "a screenshot of the page: " + page_png);
    fs::remove_all(work);
  } catch (const std::exception &e) {
    std::printf("FAILED: %s\n", e.what());
    return 1;
  }
  std::printf("%s\n", failures ? "browser test FAILED" : "browser test passed");
  return failures ? 1 : 0;
}
