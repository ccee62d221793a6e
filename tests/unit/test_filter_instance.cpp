// FilterInstance, the one owner of a plugin instance (runner and C host library): its checks at creation and
// on parameters, with the ABI's code in InstanceError, and run_block's guards.
#include "support.hpp"

#include <attitude/core/error.hpp>
#include <attitude/hosting/filter_instance.hpp>

#include <catch2/catch.hpp>

#include <cmath>

using namespace attitude;
using Catch::Matchers::Contains;

namespace {

const FilterEntry &probe() {
  return test::test_plugin_filter("sdk_probe");
}

// The code and message of the InstanceError `fn` throws (code ATT_OK and "" when it throws none).
template <class Fn>
std::pair<att_result, std::string> refusal(Fn &&fn) {
  try {
    fn();
  } catch (const InstanceError &e) {
    return {e.code(), e.what()};
  }
  return {ATT_OK, ""};
}

}  // namespace

TEST_CASE("filter instance: the creation arguments are checked before the plugin is called") {
  auto frame = refusal([] { FilterInstance f(probe(), 7u); });
  CHECK(frame.first == ATT_E_UNSUPPORTED);
  CHECK_THAT(frame.second, Contains("world frame 7 (ATT_FRAME_ENU = 0, ATT_FRAME_NED = 1)"));
  auto rate = refusal([] { FilterInstance f(probe(), ATT_FRAME_ENU, -1.0); });
  CHECK(rate.first == ATT_E_INVALID_ARG);
  CHECK_THAT(rate.second, Contains("nominal_rate_hz -1 (expected >= 0, 0 = unknown)"));
  CHECK(refusal([] { FilterInstance f(probe(), ATT_FRAME_ENU, std::nan("")); }).first == ATT_E_INVALID_ARG);
  CHECK(refusal([] { FilterInstance f(probe(), ATT_FRAME_ENU, 100.0); }).first == ATT_OK);
}

TEST_CASE("filter instance: parameters are checked against their descriptor, with the ABI's codes") {
  FilterInstance f(probe());
  CHECK(refusal([&] { f.set_param("gain", {0.25}); }).first == ATT_OK);
  CHECK(f.get_param("gain") == std::vector<double>{0.25});
  auto range = refusal([&] { f.set_param("gain", {2.0}); });
  CHECK(range.first == ATT_E_OUT_OF_RANGE);
  CHECK(range.second == "test.sdk-probe: parameter 'gain': 2 is outside [0, 1]");
  CHECK(refusal([&] { f.set_param("gain", {std::nan("")}); }).second ==
        "test.sdk-probe: parameter 'gain': value is not finite");
  CHECK(refusal([&] { f.set_param("count", {2.5}); }).second ==
        "test.sdk-probe: parameter 'count': 2.5 is not an integer");
  CHECK(refusal([&] {
          f.set_param("offset", {0.0, 2.0, 0.0});
        }).second == "test.sdk-probe: parameter 'offset'[1]: 2 is outside [-1, 1] rad/s");
  auto count = refusal([&] { f.set_param("offset", {0.0, 0.0}); });
  CHECK(count.first == ATT_E_INVALID_ARG);
  CHECK(count.second == "test.sdk-probe: parameter 'offset': 2 value(s) given, it has 3");
  CHECK(refusal([&] { f.set_param("nope", {1.0}); }).first == ATT_E_INVALID_ARG);
  CHECK(f.get_param("gain") == std::vector<double>{0.25});  // nothing refused reached the plugin
  // After the first initialize only runtime parameters change, even after a later failed one.
  f.initialize();
  CHECK(refusal([&] { f.set_param("gain", {0.75}); }).first == ATT_OK);
  auto frozen = refusal([&] { f.set_param("count", {4.0}); });
  CHECK(frozen.first == ATT_E_BAD_STATE);
  CHECK_THAT(frozen.second, Contains("before the first initialize (not a runtime parameter)"));
}

TEST_CASE("filter instance: run_block numbers samples from first_index and returns update()'s warnings") {
  FilterInstance f(probe());
  f.initialize();
  att_sample s = make_sample(0);
  s.valid = ATT_S_GYRO;
  s.gyro = {0.0, 0.0, 0.1};
  att_output out = make_output();
  auto st = f.run_block(&s, 1, &out, 41, FilterInstance::Calls::kUpdate);
  CHECK(st.ok);
  CHECK(st.processed == 1);
  CHECK(out.t_ns == 0);
  // The same time again: the plugin's ATT_E_TIME, naming the sample by its index in the caller's stream.
  st = f.run_block(&s, 1, &out, 42, FilterInstance::Calls::kUpdate);
  CHECK_FALSE(st.ok);
  CHECK(st.code == ATT_E_TIME);
  CHECK(st.processed == 0);
  CHECK_THAT(st.message, Contains("test.sdk-probe: sample 42 (t = 0.000000 s): ATT_E_TIME"));
  // A sample with no sensor is ignored with a warning: update() reports it (update_batch reports none).
  FilterInstance m(test::filter("madgwick"));
  m.initialize();
  att_sample a = make_sample(0);
  a.valid = ATT_S_GYRO | ATT_S_ACCEL;
  a.gyro = {0.0, 0.0, 0.1};
  a.accel = {0.0, 0.0, 9.81};
  REQUIRE(m.run_block(&a, 1, &out, 0, FilterInstance::Calls::kUpdate).code == ATT_OK);
  att_sample none = make_sample(10000000);
  st = m.run_block(&none, 1, &out, 1, FilterInstance::Calls::kUpdate);
  CHECK(st.ok);
  CHECK(st.code == ATT_W_SAMPLE_IGNORED);
  none.t_ns = 20000000;
  st = m.run_block(&none, 1, &out, 2, FilterInstance::Calls::kBatch);
  CHECK(st.ok);
  CHECK(st.code == ATT_OK);
}
