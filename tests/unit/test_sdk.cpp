// The C++ SDK's generated C tables, seen through the ABI: parameter validation by type and range, the
// runtime rule, exceptions turned into error codes, batch = per-sample, state save/restore, size rules.
#include "support.hpp"

#include <attitude/core/error.hpp>

#include <catch2/catch.hpp>

#include <cstring>

using namespace attitude;
using Catch::Matchers::Contains;

namespace {

const FilterEntry &probe() {
  return test::test_plugin_filter("sdk_probe");
}

std::vector<att_sample> rotation_samples(std::size_t n, double rate = 100.0) {
  std::vector<att_sample> v;
  for (std::size_t k = 0; k < n; ++k) {
    att_sample s = make_sample(static_cast<int64_t>(k) * static_cast<int64_t>(1e9 / rate));
    s.valid = ATT_S_GYRO;
    s.gyro = {0.1, -0.2, 0.3};
    v.push_back(s);
  }
  return v;
}

uint32_t id_of(FilterInstance &f, const char *key) { return f.param(key)->id; }

}  // namespace

TEST_CASE("parameters are validated by the SDK against type and range", "[sdk]") {
  FilterInstance f(probe());
  att_filter *raw = f.raw();
  double v = 0.7;
  CHECK(raw->set_param(raw, id_of(f, "gain"), &v, 1) == ATT_OK);
  CHECK(f.get_param("gain") == std::vector<double>{0.7});
  v = 1.5;
  CHECK(raw->set_param(raw, id_of(f, "gain"), &v, 1) == ATT_E_OUT_OF_RANGE);
  CHECK_THAT(f.last_error(), Contains("gain") && Contains("outside"));
  CHECK(f.get_param("gain") == std::vector<double>{0.7});  // unchanged
  v = std::nan("");
  CHECK(raw->set_param(raw, id_of(f, "gain"), &v, 1) == ATT_E_OUT_OF_RANGE);
  v = 2.5;
  CHECK(raw->set_param(raw, id_of(f, "count"), &v, 1) == ATT_E_OUT_OF_RANGE);  // not an integer
  CHECK_THAT(f.last_error(), Contains("not an integer"));
  v = 0.5;
  CHECK(raw->set_param(raw, id_of(f, "flag"), &v, 1) == ATT_E_OUT_OF_RANGE);
  v = 3;
  CHECK(raw->set_param(raw, id_of(f, "mode"), &v, 1) == ATT_E_OUT_OF_RANGE);  // labels a, b, c
  v = 2;
  CHECK(raw->set_param(raw, id_of(f, "mode"), &v, 1) == ATT_OK);
  const double vec[3] = {0.1, 0.2, 0.3};
  CHECK(raw->set_param(raw, id_of(f, "offset"), vec, 2) == ATT_E_INVALID_ARG);  // wrong count
  CHECK(raw->set_param(raw, id_of(f, "offset"), vec, 3) == ATT_OK);
  CHECK(raw->set_param(raw, 999, vec, 1) == ATT_E_UNSUPPORTED);
  CHECK(f.get_param("offset") == std::vector<double>{0.1, 0.2, 0.3});
  // Defaults come from the descriptor.
  FilterInstance g(probe());
  CHECK(g.get_param("count") == std::vector<double>{3});
  CHECK(g.get_param("mode") == std::vector<double>{1});
}

TEST_CASE("only runtime parameters may change after initialize", "[sdk]") {
  FilterInstance f(probe());
  f.initialize();
  double v = 0.2;
  CHECK(f.raw()->set_param(f.raw(), id_of(f, "gain"), &v, 1) == ATT_OK);
  v = 5;
  CHECK(f.raw()->set_param(f.raw(), id_of(f, "count"), &v, 1) == ATT_E_BAD_STATE);
  CHECK_THAT(f.last_error(), Contains("after initialize"));
}

TEST_CASE("exceptions inside a plugin become error codes with their text", "[sdk]") {
  FilterInstance f(probe());
  f.set_param("throw_at_s", {0.5});
  f.initialize();
  const auto samples = rotation_samples(100);
  std::vector<att_output> outs;
  const auto st = f.run(samples, outs);
  CHECK_FALSE(st.ok);
  CHECK(st.processed == 50);  // t = 0.50 s is sample 50
  CHECK_THAT(st.message, Contains("ATT_E_INTERNAL") && Contains("thrown on purpose") && Contains("sample 50"));
  FilterInstance g(probe());
  g.set_param("fail_at_s", {0.2});
  g.initialize();
  const auto st2 = g.run(samples, outs);
  CHECK_FALSE(st2.ok);
  CHECK_THAT(st2.message, Contains("ATT_E_NUMERIC") && Contains("failed on purpose"));
}

TEST_CASE("update before initialize, bad structs and non-increasing time are refused", "[sdk]") {
  FilterInstance f(probe());
  att_sample s = make_sample(0);
  s.valid = ATT_S_GYRO;
  att_output o = make_output();
  CHECK(f.update(s, o) == ATT_E_BAD_STATE);
  f.initialize();
  att_sample bad = s;
  bad.hdr.type = ATT_T_OUTPUT;
  CHECK(f.update(bad, o) == ATT_E_INVALID_ARG);
  bad = s;
  bad.hdr.size = 40;
  CHECK(f.update(bad, o) == ATT_E_INVALID_ARG);
  CHECK(f.update(s, o) == ATT_OK);
  CHECK(f.update(s, o) == ATT_E_TIME);
  s.t_ns = -5;
  CHECK(f.update(s, o) == ATT_E_TIME);
  CHECK(f.raw()->update(f.raw(), &s, nullptr) == ATT_E_INVALID_ARG);
}

TEST_CASE("a sample without any usable sensor is reported as ignored", "[sdk]") {
  FilterInstance f(probe());
  f.initialize();
  att_sample s = make_sample(0);
  s.valid = 0;
  att_output o = make_output();
  CHECK(f.update(s, o) == ATT_W_SAMPLE_IGNORED);
  CHECK((o.status & ATT_ST_GYRO_SKIPPED));
}

TEST_CASE("the batch path gives exactly the per-sample path's outputs", "[sdk]") {
  const auto samples = rotation_samples(1000);
  FilterInstance a(probe()), b(probe());
  a.initialize();
  b.initialize();
  std::vector<att_output> batch;
  REQUIRE(a.run(samples, batch, 37).ok);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    att_output o = make_output();
    REQUIRE(b.update(samples[i], o) == ATT_OK);
    REQUIRE(std::memcmp(&o.q, &batch[i].q, sizeof o.q) == 0);
  }
}

TEST_CASE("an output struct smaller than the current one is written only within its size", "[sdk]") {
  FilterInstance f(probe());
  f.initialize();
  struct {
    att_output o;
    unsigned char guard[64];
  } buf;
  std::memset(&buf, 0xAB, sizeof buf);
  buf.o.hdr.type = ATT_T_OUTPUT;
  buf.o.hdr.size = offsetof(att_output, cov);  // an older host that knows only up to q
  att_sample s = make_sample(0);
  s.valid = ATT_S_GYRO;
  REQUIRE(f.update(s, buf.o) == ATT_OK);
  CHECK(buf.o.q.w == 1.0);
  const unsigned char *p = reinterpret_cast<const unsigned char *>(&buf.o) + offsetof(att_output, cov);
  for (std::size_t i = 0; i < sizeof(att_output) - offsetof(att_output, cov); ++i) CHECK(p[i] == 0xAB);
}

TEST_CASE("the state extension saves and restores the complete filter state", "[sdk]") {
  FilterInstance f(probe());
  f.initialize();
  const auto samples = rotation_samples(300);
  att_output o = make_output();
  for (std::size_t i = 0; i < 100; ++i) REQUIRE(f.update(samples[i], o) == ATT_OK);
  const auto *ext = static_cast<const att_ext_state *>(f.raw()->get_extension(f.raw(), ATT_EXT_STATE));
  REQUIRE(ext != nullptr);
  REQUIRE(ext->size >= sizeof(att_ext_state));
  std::vector<unsigned char> blob(ext->state_size(f.raw()));
  uint64_t written = 0;
  REQUIRE(ext->save(f.raw(), blob.data(), blob.size(), &written) == ATT_OK);
  CHECK(written == blob.size());
  std::vector<att_output> first;
  for (std::size_t i = 100; i < 300; ++i) {
    REQUIRE(f.update(samples[i], o) == ATT_OK);
    first.push_back(o);
  }
  REQUIRE(ext->load(f.raw(), blob.data(), blob.size()) == ATT_OK);
  for (std::size_t i = 100; i < 300; ++i) {
    REQUIRE(f.update(samples[i], o) == ATT_OK);  // time continues from the restored state
    CHECK(std::memcmp(&o.q, &first[i - 100].q, sizeof o.q) == 0);
  }
  CHECK(ext->load(f.raw(), blob.data(), blob.size() - 1) == ATT_E_INVALID_ARG);
  CHECK(ext->save(f.raw(), blob.data(), 3, &written) == ATT_E_INVALID_ARG);
  CHECK(f.raw()->get_extension(f.raw(), "attitude.nonexistent/1") == nullptr);
}

TEST_CASE("create refuses an unknown id and an unsupported world frame with a message", "[sdk]") {
  const att_library *lib = probe().library->library;
  att_filter *f = nullptr;
  char err[128] = "";
  CHECK(lib->create("test.sdk-probex", nullptr, &f, err, sizeof err) == ATT_E_UNSUPPORTED);
  CHECK(f == nullptr);
  CHECK_THAT(std::string(err), Contains("unknown filter"));
  att_create_info ci{};
  ci.hdr.type = ATT_T_CREATE_INFO;
  ci.hdr.size = sizeof ci;
  ci.world_frame = ATT_FRAME_NED;  // the probe does not declare ATT_CAP_FRAME_NED
  CHECK(lib->create("test.sdk-probe", &ci, &f, err, sizeof err) == ATT_E_UNSUPPORTED);
  CHECK_THAT(std::string(err), Contains("world frame"));
  CHECK(lib->get_filter(1) == nullptr);
}
