// Hostile inputs (NaN, Inf, huge, subnormal values, time jumps) and the output fields a filter sets.
#include <cstring>
#include <iterator>
#include <string>

#include "checks_support.hpp"
#include "hostile_samples.hpp"

namespace attitude::check_detail {

std::string check_hostile_inputs(Ctx &c) {
  const auto &base = data().samples;
  const uint64_t caps = c.d->capabilities;
  // The reference: does the filter give an attitude after k normal samples? (fresh run)
  Instance ref(c.L, c.d);
  ref.init();
  const Run want = run_updates(ref, base);
  std::size_t calls = 0, errors = 0;
  auto judge = [&](Instance &f, const att_sample &smp, const std::string &where) {
    att_output o = make_output();
    const att_result r = f.update(smp, o);
    ++calls;
    if (r < 0) {
      ++errors;
      return r;
    }
    const std::string why = output_problem(o, smp, caps);
    if (!why.empty()) fail(where + ": returned " + code(r) + " with " + why);
    return r;
  };
  for (const Hostile &h : kHostile) {
    const bool one_ns = std::strcmp(h.name, "time step 1 ns") == 0;
    for (int phase = 0; phase < 2; ++phase) {
      // phase 0: the hostile sample comes first after initialize(); phase 1: after 200 normal samples.
      const std::size_t k = phase == 0 ? 0 : 200;
      Instance f(c.L, c.d);
      f.init();
      for (std::size_t i = 0; i < k; ++i) {
        att_output o = make_output();
        f.update(base[i], o);
      }
      att_sample bad = base[k];
      h.apply(bad);
      if (one_ns) bad.t_ns = (k == 0 ? base[0].t_ns : base[k - 1].t_ns + 1);
      const std::string where = std::string(h.name) + (phase == 0 ? " as the first sample" : " mid-run");
      note(("update() with " + where).c_str());
      judge(f, bad, where);
      note(("normal samples after " + where).c_str());
      // Then normal data again, shifted after the hostile sample's time when it jumped.
      const int64_t shift = bad.t_ns - base[k].t_ns > 0 ? bad.t_ns - base[k].t_ns : 0;
      const std::size_t after = 60;
      for (std::size_t i = k + 1; i <= k + after; ++i) {
        att_sample s = base[i];
        s.t_ns += shift;
        const att_result r =
            judge(f, s, std::string(h.name) + (phase == 0 ? " first" : " mid-run") + ", then normal " + at(s, i));
        if (r < 0)
          fail(std::string("after '") + h.name + "'" + (phase == 0 ? " as the first sample" : " mid-run") +
               ", normal data is refused: " + at(s, i) + " returned " + code(r) + ": " + f.error());
      }
      att_output last = make_output();
      att_sample s = base[k + after + 1];
      s.t_ns += shift;
      if (f.update(s, last) < 0) fail(std::string("after '") + h.name + "', normal data is refused: " + f.error());
      const bool attitude = (last.valid & ATT_O_ATTITUDE) != 0;
      if (!attitude && (want.out[k + after + 1].valid & ATT_O_ATTITUDE))
        fail(std::string("after '") + h.name + "'" + (phase == 0 ? " as the first sample" : " mid-run") +
             ", still no attitude " + std::to_string(after + 1) +
             " normal samples later (a fresh instance has one by then)");
    }
  }
  return std::to_string(std::size(kHostile)) + " hostile sample kinds, first and mid-run (" + std::to_string(calls) +
         " calls, " + std::to_string(errors) +
         " error returns): outputs finite and unit or an error code; normal data processed afterwards";
}

std::string check_output_fields(Ctx &c) {
  const auto &s = data().samples;
  const uint64_t caps = c.d->capabilities;
  Instance f(c.L, c.d);
  f.init();
  const Run run = run_updates(f, s);
  uint32_t seen = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (run.rc[i] < 0) continue;
    const std::string why = output_problem(run.out[i], s[i], caps);
    if (!why.empty()) fail(at(s[i], i) + ": " + why);
    seen |= run.out[i].valid;
  }
  // The size rule: with a short att_output, nothing is written past hdr.size.
  const uint32_t sizes[] = {static_cast<uint32_t>(offsetof(att_output, cov)),
                            static_cast<uint32_t>(offsetof(att_output, gyro_bias))};
  f.init();
  std::size_t accepted = 0;
  for (std::size_t i = 0; i < 200; ++i) {
    unsigned char buf[sizeof(att_output) + 64];
    std::memset(buf, 0xA5, sizeof buf);
    att_header h{ATT_T_OUTPUT, sizes[i % 2], nullptr};
    std::memcpy(buf, &h, sizeof h);
    const att_result r = f.raw()->update(f.raw(), &s[i], reinterpret_cast<att_output *>(buf));
    for (std::size_t b = sizes[i % 2]; b < sizeof buf; ++b)
      if (buf[b] != 0xA5)
        fail("update() with att_output.hdr.size = " + std::to_string(sizes[i % 2]) + " wrote byte " +
             std::to_string(b) + " (past hdr.size)");
    if (r >= 0)
      ++accepted;
    else if (r != ATT_E_INVALID_ARG)
      fail("update() with a short att_output returned " + code(r) + " (expected success or ATT_E_INVALID_ARG)");
  }
  std::string fields = "attitude";
  if (seen & ATT_O_COVARIANCE) fields += ", covariance";
  if (seen & ATT_O_GYRO_BIAS) fields += ", gyro bias";
  return "outputs carry " + fields + " (within the capabilities), consistent and finite; short att_output (" +
         std::to_string(accepted) + "/200 accepted) never written past hdr.size";
}

}  // namespace attitude::check_detail
