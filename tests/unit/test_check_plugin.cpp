// `attitude check-plugin`: every plugin of the build conforms; each misbehaving test plugin of
// tests/plugins fails exactly the check its defect breaks, with the expected reason, and every other
// check still runs (each check is its own child process).
#include <sys/wait.h>

#include <algorithm>
#include <attitude/checker/plugin_check.hpp>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "support.hpp"

using namespace attitude;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

namespace {

namespace fs = std::filesystem;

std::string test_plugin(const std::string &name) {
  return test::test_plugin_dir() + "/" + name + ".so";
}

std::size_t per_filter_checks() {
  const auto &all = plugin_checks();
  return static_cast<std::size_t>(
      std::count_if(all.begin(), all.end(), [](const PluginCheckInfo &c) { return c.per_filter; }));
}

// The checks that may be skipped, and why: only for features the ABI makes optional.
bool legitimate_skip(const CheckResult &r) {
  return (r.check == "state" && r.reason == "the filter offers no attitude.state/1 extension") ||
         (r.check == "realtime" && r.reason == "not claimed (no ATT_CAP_REALTIME_SAFE)") ||
         (r.check == "update-batch" && r.reason.find("no update_batch slot") != std::string::npos);
}

// Runs the checker on a misbehaving plugin and returns its report; every check but `failing` must pass
// (or be a legitimate skip), `failing` must fail.
PluginCheckReport expect_only_failure(const std::string &file, const std::string &failing, double timeout_s = 10.0) {
  PluginCheckOptions opt;
  opt.timeout_s = timeout_s;
  const PluginCheckReport rep = check_plugin(file, opt);
  REQUIRE(rep.results.size() == 3 + per_filter_checks());  // load, negotiate, descriptors + one filter
  for (const auto &r : rep.results) {
    INFO(format_check_result(r));
    if (r.check == failing)
      CHECK(r.status == CheckStatus::kFail);
    else
      CHECK((r.status == CheckStatus::kPass || (r.status == CheckStatus::kSkip && legitimate_skip(r))));
  }
  CHECK(rep.count(CheckStatus::kFail) == 1);
  CHECK_FALSE(rep.passed());
  return rep;
}


}  // namespace

TEST_CASE("check-plugin: every plugin of the build passes every check", "[check-plugin]") {
  std::vector<std::string> files;
  for (const auto &e : fs::directory_iterator(ATTITUDE_TEST_BUILD_PLUGIN_DIR))
    if (e.path().extension() == ".so") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  // Every plugin folder of the source tree, plus the C example of abi/examples.
  std::size_t folders = 0;
  for (const auto &e : fs::directory_iterator(test::source_dir() + "/plugins"))
    if (e.is_directory() && fs::exists(e.path() / "CMakeLists.txt")) ++folders;
  CHECK(files.size() == folders + 1);
  std::set<std::string> seen_checks;
  for (const auto &f : files) {
    const PluginCheckReport rep = check_plugin(f);
    INFO(f);
    const std::size_t filters = (rep.results.size() - 3) / per_filter_checks();
    CHECK(filters >= 1);
    CHECK(rep.results.size() == 3 + filters * per_filter_checks());  // no check silently left out
    for (const auto &r : rep.results) {
      INFO(r.filter << ": " << format_check_result(r));
      CHECK((r.status == CheckStatus::kPass || (r.status == CheckStatus::kSkip && legitimate_skip(r))));
      seen_checks.insert(r.check);
    }
    CHECK(rep.passed());
  }
  CHECK(seen_checks.size() == plugin_checks().size());
}

// misbehaving.h: a NULL destination when the accelerometer norm is 0; the checker's first zero-accel
// sample is "accel zero" at the first sample after initialize().
TEST_CASE("check-plugin: a plugin that crashes is reported, and the other checks still run", "[check-plugin]") {
  const PluginCheckReport rep = expect_only_failure(test_plugin("crashes"), "hostile-inputs");
  const CheckResult *r = rep.find("test.crashes", "hostile-inputs");
  REQUIRE(r != nullptr);
  CHECK_THAT(r->reason, StartsWith("crashed (signal 11 SIGSEGV") &&
                            Contains("during: update() with accel zero as the first sample"));
}

// hangs.c loops forever on the first non-finite gyro: "gyro.x NaN" is the checker's first hostile kind.
// The child is killed at the deadline, so the check takes at least the timeout.
TEST_CASE("check-plugin: a plugin that hangs is reported as a timeout, and the other checks still run",
          "[check-plugin]") {
  const PluginCheckReport rep = expect_only_failure(test_plugin("hangs"), "hostile-inputs", 1.0);
  const CheckResult *r = rep.find("test.hangs", "hostile-inputs");
  REQUIRE(r != nullptr);
  CHECK_THAT(r->reason, StartsWith("timed out after 1 s during: update() with gyro.x NaN as the first sample"));
  CHECK(r->seconds >= 1.0);
}

// allocates.c frees the previous workspace and mallocs a new one in every processed sample. The realtime
// stream is the 1101-sample recording plus 2 x 30 hostile kinds x (3 normal + 1 hostile) = 1341 samples,
// all accepted (strictly increasing times): 1341 mallocs, and 1340 frees (the first free is of NULL).
TEST_CASE("check-plugin: a realtime-safe claim with a heap allocation in update fails", "[check-plugin]") {
  const PluginCheckReport rep = expect_only_failure(test_plugin("allocates"), "realtime");
  const CheckResult *r = rep.find("test.allocates", "realtime");
  REQUIRE(r != nullptr);
  CHECK_THAT(r->reason,
             StartsWith("1341 allocation(s) and 1340 free(s) in 1341 update() calls, the first in sample 0 (t = 0 s)"));
}

// conjugate.c outputs q* for q: the error angle to the truth is twice the attitude's own rotation angle
// (mod 360), far above the 10 deg bound once the device has turned.
TEST_CASE("check-plugin: the conjugate attitude fails the conventions check", "[check-plugin]") {
  const PluginCheckReport rep = expect_only_failure(test_plugin("conjugate"), "conventions");
  const CheckResult *r = rep.find("test.conjugate", "conventions");
  REQUIRE(r != nullptr);
  CHECK_THAT(r->reason, StartsWith("ENU: the estimate is") && Contains("deg from the true attitude"));
}

TEST_CASE("check-plugin: files the loader rejects fail the library checks, and no filter is checked",
          "[check-plugin]") {
  struct Case {
    const char *file, *check, *reason;
  };
  const Case cases[] = {
      {"no_entry", "load", "entry symbol 'attitude_negotiate' not exported"},
      {"bad_version", "negotiate", "negotiate([1, 1]) returned ATT_E_UNSUPPORTED, expected ATT_OK"},
      {"default_out_of_range", "descriptors",
       "filter 'test.default-out-of-range': parameter #0 'gain': default 5 outside [0, 1]"},
      {"duplicate_id", "descriptors", "filter 'test.duplicate': id is used twice in this library"},
  };
  for (const Case &c : cases) {
    INFO(c.file);
    const PluginCheckReport rep = check_plugin(test_plugin(c.file));
    CHECK_FALSE(rep.passed());
    const CheckResult *r = rep.find("", c.check);
    REQUIRE(r != nullptr);
    CHECK(r->status == CheckStatus::kFail);
    CHECK_THAT(r->reason, Contains(c.reason));
    for (const auto &x : rep.results) CHECK(x.filter.empty());
  }
  // A library that does not load: the other library checks are skipped with that reason.
  const PluginCheckReport rep = check_plugin(test_plugin("no_entry"));
  REQUIRE(rep.results.size() == 3);
  CHECK(rep.results[1].status == CheckStatus::kSkip);
  CHECK(rep.results[1].reason == "not run: the library did not load");
}

TEST_CASE("check-plugin: the check and filter options select what runs", "[check-plugin]") {
  PluginCheckOptions opt;
  opt.checks = {"negotiate", "realtime"};
  const PluginCheckReport rep = check_plugin(std::string(ATTITUDE_TEST_BUILD_PLUGIN_DIR) + "/madgwick.so", opt);
  REQUIRE(rep.results.size() == 2);
  CHECK(rep.results[0].check == "negotiate");
  CHECK(rep.results[1].check == "realtime");
  CHECK(rep.results[1].filter == "madgwick");
  CHECK(rep.passed());
  opt.checks.clear();
  opt.filters = {"no-such-filter"};
  const PluginCheckReport none = check_plugin(std::string(ATTITUDE_TEST_BUILD_PLUGIN_DIR) + "/madgwick.so", opt);
  for (const auto &r : none.results) CHECK(r.filter.empty());
}

TEST_CASE("check-plugin: the command's exit status and report", "[check-plugin]") {
  std::string out;
  const std::string good = std::string(ATTITUDE_TEST_BUILD_PLUGIN_DIR) + "/madgwick.so";
  CHECK(test::run_cli("check-plugin " + good, &out) == 0);
  CHECK_THAT(out, Contains("pass  negotiate") && Contains(" filter madgwick") && Contains("pass  realtime") &&
                      Contains("0 failed") && Contains("conforms"));
  CHECK(test::run_cli("check-plugin " + good + " " + test_plugin("conjugate"), &out) == 1);
  CHECK_THAT(out, Contains("FAIL  conventions") && Contains("1 failed") && Contains("does NOT conform"));
  CHECK(test::run_cli("check-plugin /nonexistent/plugin.so", &out) == 2);
  CHECK_THAT(out, Contains("/nonexistent/plugin.so: no such plugin file"));
  CHECK(test::run_cli("check-plugin --check no-such-check " + good, &out) == 2);
  CHECK_THAT(out, Contains("unknown check 'no-such-check'"));
  CHECK(test::run_cli("check-plugin --filter nope " + good, &out) == 2);
  CHECK_THAT(out, Contains("no filter 'nope'"));
}

TEST_CASE("check-plugin: the allocation counter sees malloc and operator new only while armed", "[check-plugin]") {
#if defined(__SANITIZE_THREAD__)  // under AddressSanitizer the counter uses its allocation hooks
  CHECK_FALSE(alloc_counter::available());
#else
  REQUIRE(alloc_counter::available());
  const uint64_t a0 = alloc_counter::allocations(), f0 = alloc_counter::frees();
  void *volatile p = std::malloc(32);
  std::free(p);
  CHECK(alloc_counter::allocations() == a0);  // not armed
  CHECK(alloc_counter::frees() == f0);
  alloc_counter::arm(true);
  void *volatile m = std::malloc(32);
  std::free(m);
  int *volatile n = new int[8];
  delete[] n;
  alloc_counter::arm(false);
  CHECK(alloc_counter::allocations() == a0 + 2);
  CHECK(alloc_counter::frees() == f0 + 2);
#endif
}
