// The `report` sink: the run as one self-contained HTML page (attitude/report/report.hpp), written after
// every table. The page itself is the report area's: the runner (and `attitude merge`) hands it over as
// RunEnd::html_report.
#include <attitude/core/error.hpp>
#include <attitude/experiment/builtin_kinds.hpp>
#include <attitude/experiment/results.hpp>
#include <filesystem>

#include "../kind_registry.hpp"

namespace attitude {
namespace {

using namespace graph_yaml;

std::shared_ptr<const Sink> parse(Ctx &c, const YAML::Node &e, const std::string &f) {
  auto s = std::make_shared<ReportSink>();
  if (e["out"] && get_string(c, e["out"], f + ".out", s->out)) check_output_path(c, e["out"], f + ".out", s->out, false);
  return s;
}

}  // namespace

void ReportSink::finish(RunEnd &end) const {
  const std::string path = (std::filesystem::path(end.out_dir) / (out.empty() ? "report.html" : out)).string();
  try {
    if (!end.html_report) throw Error("no report writer was given to the run");
    write_file_atomic(path, end.html_report(end));
    end.summary.files.push_back(path);
  } catch (const std::exception &e) {
    end.summary.problems.push_back(std::string("report: ") + e.what());
  }
}

SinkKind report_sink_kind() {
  return {"report", {"type", "out"}, parse};
}

}  // namespace attitude
