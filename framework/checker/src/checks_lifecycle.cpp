// Lifecycle checks: update before initialize, time order, re-initialisation, state save and load.
#include <attitude/core/rotation.hpp>
#include <string>
#include <vector>

#include "checks_support.hpp"

namespace attitude::check_detail {

std::string check_update_before_initialize(Ctx &c) {
  Instance f(c.L, c.d);
  const auto &s = data().samples;
  att_output o = make_output();
  att_result r = f.update(s[0], o);
  if (r != ATT_E_BAD_STATE) fail("update() before initialize() returned " + code(r) + ", expected ATT_E_BAD_STATE");
  if (f.error().empty()) fail("update() before initialize() failed with an empty last_error()");
  std::string batch = "no update_batch";
  if (f.has_batch()) {
    std::vector<att_output> outs(4, make_output());
    uint32_t done = 77;
    r = f.raw()->update_batch(f.raw(), s.data(), 4, sizeof(att_sample), outs.data(), sizeof(att_output), &done);
    if (r != ATT_E_BAD_STATE)
      fail("update_batch() before initialize() returned " + code(r) + ", expected ATT_E_BAD_STATE");
    if (done != 0) fail("update_batch() before initialize() reported " + std::to_string(done) + " samples processed");
    batch = "update_batch too";
  }
  // And it works once initialized.
  f.init();
  r = f.update(s[0], o);
  if (r < 0) fail("update() after initialize() returned " + code(r) + ": " + f.error());
  return "update() refused with ATT_E_BAD_STATE (" + batch + "), accepted after initialize()";
}

std::string check_time_order(Ctx &c) {
  const auto &s = data().samples;
  const bool bits = deterministic(*c.d);
  const std::size_t n = 300;
  Instance ref(c.L, c.d);
  ref.init();
  const Run want = run_updates(ref, s, 0, n);

  Instance f(c.L, c.d);
  f.init();
  Run got = run_updates(f, s, 0, 2);
  const int64_t t1 = s[1].t_ns, t0 = s[0].t_ns;
  for (int64_t t : {t1, t1 - 1, t0, t0 - 1000000000}) {
    att_sample bad = s[2];
    bad.t_ns = t;
    att_output o = make_output();
    const att_result r = f.update(bad, o);
    if (r != ATT_E_TIME)
      fail("a sample at t_ns = " + std::to_string(t) + " after one at " + std::to_string(t1) + " returned " + code(r) +
           ", expected ATT_E_TIME");
    if (f.error().empty()) fail("ATT_E_TIME with an empty last_error()");
  }
  const Run rest = run_updates(f, s, 2, n);
  got.out.insert(got.out.end(), rest.out.begin(), rest.out.end());
  got.rc.insert(got.rc.end(), rest.rc.begin(), rest.rc.end());
  require_same(got, want, s, 0, bits,
               "after refused samples, the run differs from one without them (the state changed)");
  return "equal, earlier and much earlier t_ns refused with ATT_E_TIME; state unchanged (continuation identical)";
}

std::string check_reinitialize(Ctx &c) {
  const auto &s = data().samples;
  const bool bits = deterministic(*c.d);
  Instance f(c.L, c.d);
  f.init();
  const Run first = run_updates(f, s);
  f.init();
  const Run second = run_updates(f, s);
  require_same(second, first, s, 0, bits, "initialize -> run -> initialize -> run: the second run differs");
  // Reset mid-run.
  f.init();
  run_updates(f, s, 0, s.size() / 2);
  f.init();
  const Run third = run_updates(f, s);
  require_same(third, first, s, 0, bits, "initialize -> half a run -> initialize -> run: differs from a fresh run");
  // From a given attitude and time.
  att_init_info in = make_init_info();
  in.valid = ATT_I_ATTITUDE | ATT_I_TIME;
  in.q0 = to_att(data().truth[0]);
  in.t_ns = s[0].t_ns - 10000000;
  f.init(&in);
  const Run a = run_updates(f, s);
  f.init(&in);
  const Run b = run_updates(f, s);
  require_same(b, a, s, 0, bits, "runs initialised with the same attitude and time differ");
  return "repeated runs, a reset mid-run and runs from an initial attitude are " +
         std::string(bits ? "bitwise identical" : "identical within 1e-9");
}

std::string check_state(Ctx &c) {
  const auto &s = data().samples;
  const bool bits = deterministic(*c.d);
  Instance f(c.L, c.d);
  const att_ext_state *e = f.state_ext();
  if (!e) throw Skip{"the filter offers no " ATT_EXT_STATE " extension"};
  if (e->size < sizeof(att_ext_state) || !e->state_size || !e->save || !e->load)
    fail(ATT_EXT_STATE ": table size " + std::to_string(e->size) + " or a NULL slot");
  if (f.raw()->get_extension(f.raw(), "attitude.no-such-extension/1") != nullptr)
    fail("get_extension of an unknown id did not return NULL");
  f.init();
  const std::size_t k = s.size() / 2;
  run_updates(f, s, 0, k);
  const uint64_t size = e->state_size(f.raw());
  if (size == 0 || size > (uint64_t{1} << 30)) fail("state_size() returned " + std::to_string(size));
  if (e->state_size(f.raw()) != size) fail("state_size() is not constant between initialize() calls");
  std::vector<unsigned char> blob(size + 16, 0);
  uint64_t written = 0;
  att_result r = e->save(f.raw(), blob.data(), size, &written);
  if (r != ATT_OK) fail("save() returned " + code(r) + ": " + f.error());
  if (written == 0 || written > size)
    fail("save() wrote " + std::to_string(written) + " bytes for a state_size of " + std::to_string(size));
  blob.resize(written);
  std::vector<unsigned char> small(size, 0);
  uint64_t w2 = 0;
  r = e->save(f.raw(), small.data(), size - 1, &w2);
  if (r >= 0) fail("save() into a buffer one byte short returned " + code(r));
  const Run cont = run_updates(f, s, k);
  // Into a new instance with the same parameters.
  Instance g(c.L, c.d);
  const att_ext_state *eg = g.state_ext();
  if (!eg) fail("a second instance offers no " ATT_EXT_STATE);
  g.init();
  r = eg->load(g.raw(), blob.data(), blob.size());
  if (r != ATT_OK) fail("load() into a new instance returned " + code(r) + ": " + g.error());
  const Run other = run_updates(g, s, k);
  require_same(other, cont, s, k, bits, "a new instance loaded from the saved state continues differently");
  // Into the same instance, rewinding it.
  r = e->load(f.raw(), blob.data(), blob.size());
  if (r != ATT_OK) fail("load() into the same instance returned " + code(r) + ": " + f.error());
  const Run again = run_updates(f, s, k);
  require_same(again, cont, s, k, bits, "the instance rewound with load() continues differently");
  // Wrong blobs.
  if (blob.size() > 1 && e->load(f.raw(), blob.data(), blob.size() - 1) >= 0)
    fail("load() of a truncated blob succeeded");
  return std::to_string(written) + "-byte state: save, continue, load into a new and into the same instance give " +
         (bits ? "bitwise" : "1e-9") + " identical continuations; short buffer and truncated blob refused";
}

}  // namespace attitude::check_detail
