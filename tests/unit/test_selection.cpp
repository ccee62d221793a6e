// Cross-validated selection of a sweep's parameter set (attitude/experiment/selection.hpp), on scores made by
// hand, so that every chosen set and every out-of-fold figure is known in advance.
#include <attitude/core/error.hpp>
#include <attitude/experiment/selection.hpp>
#include <catch2/catch.hpp>

using namespace attitude;
using Catch::Matchers::Contains;

namespace {

// Recordings a1 a2 (user A), b1 b2 (user B), c1 c2 (user C).
RunSummary three_users() {
  RunSummary s;
  for (const char *u : {"A", "B", "C"})
    for (int k = 1; k <= 2; ++k) {
      RecordingSummary r;
      r.name = std::string(1, static_cast<char>(u[0] + 'a' - 'A')) + std::to_string(k);
      r.input = "synthetic";
      r.info["user"] = u;
      s.recordings.push_back(r);
    }
  return s;
}

void add_job(RunSummary &s, std::size_t filter, std::size_t set, const std::string &param, const std::string &rec,
             double qad) {
  JobResult j;
  j.index = s.jobs.size();
  j.filter_index = filter;
  j.param_set = set;
  j.param_labels = {{"k", param}};
  j.recording = rec;
  j.ok = true;
  j.scores.n = 100;
  j.scores.qad_mean = qad;
  s.jobs.push_back(j);
}

}  // namespace

// Set 0 ("general") scores 2.0 everywhere. Set 1 fits user A's noise: 0.2 on A, 2.6 on B and C. In sample
// set 1 wins (mean (0.4 + 10.4) / 6 = 1.8 against 2.0). Held out:
//   fold A, chosen on B + C: set 0 (2.0 against 2.6), scored on A: 2.0;
//   fold B, chosen on A + C: set 1 ((0.4 + 5.2) / 4 = 1.4 against 2.0), scored on B: 2.6;
//   fold C, the same: set 1, 2.6.
// Out of fold: (2 * 2.0 + 2 * 2.6 + 2 * 2.6) / 6 = 2.4; the gap 2.4 - 1.8 = 0.6. A second filter with one
// set at 2.1 everywhere loses in sample (2.1 > 1.8) and wins out of fold (2.1 < 2.4).
TEST_CASE("selection: a set that fits one fold's noise wins in sample and is not chosen when that fold is held out",
          "[selection]") {
  RunSummary s = three_users();
  for (const auto &r : s.recordings) {
    add_job(s, 0, 0, "general", r.name, 2.0);
    add_job(s, 0, 1, "overfit", r.name, r.info.at("user") == "A" ? 0.2 : 2.6);
    add_job(s, 1, 0, "only", r.name, 2.1);
  }
  SelectionRule rule;
  rule.by = "user";
  rule.metric = "qad_mean";
  const auto sel = cross_validate(s, {"swept", "single"}, rule);
  REQUIRE(sel.size() == 2);
  const FilterSelection &f = sel[0];
  REQUIRE(f.ok());
  CHECK(f.sets == 2);
  CHECK(f.recordings == 6);
  CHECK(f.in_sample_set == 1);
  CHECK(f.in_sample_params == "k=overfit");
  CHECK(f.in_sample == Approx(1.8).epsilon(1e-12));
  REQUIRE(f.folds.size() == 3);
  CHECK(f.folds[0].fold == "A");
  CHECK(f.folds[0].param_set == 0);
  CHECK(f.folds[0].train == Approx(2.0).epsilon(1e-12));
  CHECK(f.folds[0].score == Approx(2.0).epsilon(1e-12));
  CHECK(f.folds[1].fold == "B");
  CHECK(f.folds[1].param_set == 1);
  CHECK(f.folds[1].train == Approx(1.4).epsilon(1e-12));
  CHECK(f.folds[1].score == Approx(2.6).epsilon(1e-12));
  CHECK(f.folds[2].param_set == 1);
  CHECK(f.folds[2].recordings == 2);
  CHECK(f.out_of_fold == Approx(2.4).epsilon(1e-12));
  CHECK(f.gap() == Approx(0.6).epsilon(1e-12));

  const FilterSelection &g = sel[1];
  REQUIRE(g.ok());
  CHECK(g.sets == 1);
  CHECK(g.in_sample == Approx(2.1).epsilon(1e-12));
  CHECK(g.out_of_fold == Approx(2.1).epsilon(1e-12));
  CHECK(g.gap() == Approx(0.0).margin(1e-12));

  // The comparison table compares the out-of-fold scores, and says so.
  const Table t = selection_comparison_table("x", sel, rule);
  CHECK_THAT(t.title, Contains("out-of-fold qad_mean only"));
  REQUIRE(t.rows.size() == 2);
  CHECK(t.rows[0] == std::vector<std::string>{"swept", "2", "2.400", "1.800", "0.600", "6"});
  CHECK(t.rows[1] == std::vector<std::string>{"single", "1", "2.100", "2.100", "0.000", "6"});
  const Table d = selection_table("x", sel, rule);
  CHECK(d.rows[0] == std::vector<std::string>{"swept", "in-sample", "k=overfit", "1.800", "1.800", "6"});
  CHECK(d.rows[1] == std::vector<std::string>{"swept", "user=A", "k=general", "2.000", "2.000", "2"});
  CHECK(d.rows[4] == std::vector<std::string>{"swept", "out-of-fold", "-", "-", "2.400", "6"});
  CHECK(d.rows[5] == std::vector<std::string>{"swept", "gap", "-", "-", "0.600", "6"});
}

// Leave one out (by: recording) on the same scores: six folds. Held out a1 (or a2), the other five give set
// 1 (0.2 + 4 * 2.6) / 5 = 2.12 against 2.0: set 0, scored 2.0. Held out a B or C recording, set 1 has
// (0.4 + 3 * 2.6) / 5 = 1.64: set 1, scored 2.6. Out of fold (2 * 2.0 + 4 * 2.6) / 6 = 2.4.
TEST_CASE("selection: leave one recording out", "[selection]") {
  RunSummary s = three_users();
  for (const auto &r : s.recordings) {
    add_job(s, 0, 0, "general", r.name, 2.0);
    add_job(s, 0, 1, "overfit", r.name, r.info.at("user") == "A" ? 0.2 : 2.6);
  }
  SelectionRule rule;
  rule.by = "recording";
  const auto sel = cross_validate(s, {"swept"}, rule);
  REQUIRE(sel.size() == 1);
  REQUIRE(sel[0].folds.size() == 6);
  CHECK(sel[0].folds[0].fold == "a1");
  CHECK(sel[0].folds[0].param_set == 0);
  CHECK(sel[0].folds[0].train == Approx(2.0).epsilon(1e-12));
  CHECK(sel[0].folds[2].param_set == 1);
  CHECK(sel[0].folds[2].train == Approx(1.64).epsilon(1e-12));
  CHECK(sel[0].out_of_fold == Approx(2.4).epsilon(1e-12));
}

TEST_CASE("selection: a set not scored on every recording is no candidate; ties go to the lower set", "[selection]") {
  RunSummary s = three_users();
  for (const auto &r : s.recordings) {
    add_job(s, 0, 0, "a", r.name, 1.0);
    add_job(s, 0, 1, "b", r.name, 1.0);
    add_job(s, 0, 2, "c", r.name, 0.5);
  }
  s.jobs.back().ok = false;  // set 2 failed on c2
  SelectionRule rule;
  rule.by = "user";
  const auto sel = cross_validate(s, {"f"}, rule);
  REQUIRE(sel[0].ok());
  CHECK(sel[0].in_sample_set == 0);
  for (const auto &fold : sel[0].folds) CHECK(fold.param_set == 0);
}

TEST_CASE("selection: a recording without the fold property, one fold, an unknown metric", "[selection]") {
  RunSummary s = three_users();
  for (const auto &r : s.recordings) add_job(s, 0, 0, "a", r.name, 1.0);
  SelectionRule rule;
  rule.by = "device";
  CHECK_THROWS_WITH(
      cross_validate(s, {"f"}, rule),
      "select.by: recording 'a1' (input 'synthetic') has no property 'device'; it has: recording, input, user");
  rule.by = "input";
  const auto one = cross_validate(s, {"f"}, rule);
  REQUIRE(one.size() == 1);
  CHECK_FALSE(one[0].ok());
  CHECK_THAT(one[0].problem, Contains("one fold only ('synthetic')"));
  rule.by = "user";
  rule.metric = "qad";
  CHECK_THROWS_WITH(cross_validate(s, {"f"}, rule), "select.metric: 'qad' is not a metric");
}
