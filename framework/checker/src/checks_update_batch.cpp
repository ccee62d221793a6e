// update_batch(): the same outputs as update(), strides, short counts and errors in the middle of a batch.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <iterator>
#include <string>
#include <vector>

#include "checks_support.hpp"

namespace attitude::check_detail {
namespace {

// What every part of the check shares: the instance, the recording and update()'s run over it.
struct Batch {
  Instance &f;
  const std::vector<att_sample> &s;
  const Run &want;
  bool bits;  // compare bitwise (ATT_CAP_DETERMINISTIC)
  uint32_t n;
  const char *reference = "update()";  // what `want` is, for the messages

  // update_batch over s[begin, begin + count) into the same indices of `into`; it must process them all.
  void run(uint32_t begin, uint32_t count, Run &into) const {
    uint32_t done = 12345;
    const att_result r = f.raw()->update_batch(f.raw(), s.data() + begin, count, sizeof(att_sample),
                                               into.out.data() + begin, sizeof(att_output), &done);
    if (r < 0)
      fail("update_batch(" + std::to_string(begin) + ", " + std::to_string(count) + ") returned " + code(r) + ": " +
           f.error());
    if (done != count)
      fail("update_batch of " + std::to_string(count) + " samples reported " + std::to_string(done) + " processed");
    for (uint32_t i = begin; i < begin + count; ++i) into.rc[i] = want.rc[i];  // no per-sample codes from a batch
  }
  Run blank() const {
    Run r;
    r.out.assign(s.size(), make_output());
    r.rc.assign(s.size(), ATT_OK);
    return r;
  }
};

void whole_and_in_blocks(const Batch &b) {
  Run whole = b.blank();
  b.f.init();
  b.run(0, b.n, whole);
  require_same(whole, b.want, b.s, 0, b.bits, "update_batch over the whole recording differs from update()");
  Run blocks = b.blank();
  b.f.init();
  const uint32_t lengths[] = {1, 7, 1, 250, 3, 64};
  uint32_t i = 0;
  for (std::size_t k = 0; i < b.n; ++k) {
    const uint32_t len = std::min(lengths[k % std::size(lengths)], b.n - i);
    b.run(i, len, blocks);
    i += len;
  }
  require_same(blocks, b.want, b.s, 0, b.bits, "update_batch in blocks of 1, 7, 250, ... differs from update()");
}

// A newer host's larger structs: samples and outputs 24 / 40 bytes longer, with canaries in between.
void larger_structs(const Batch &b) {
  constexpr std::size_t kSx = 24, kOx = 40;
  const std::size_t ss = sizeof(att_sample) + kSx, os = sizeof(att_output) + kOx;
  std::vector<unsigned char> sbuf(ss * b.n, 0), obuf(os * b.n, 0xA5);
  for (uint32_t i = 0; i < b.n; ++i) {
    att_sample x = b.s[i];
    x.hdr.size = static_cast<uint32_t>(ss);
    std::memcpy(&sbuf[i * ss], &x, sizeof x);
    att_output o = make_output();
    std::memcpy(&obuf[i * os], &o, sizeof o);
  }
  b.f.init();
  uint32_t done = 0;
  att_filter *raw = b.f.raw();
  const att_result r =
      raw->update_batch(raw, reinterpret_cast<const att_sample *>(sbuf.data()), b.n, static_cast<uint32_t>(ss),
                        reinterpret_cast<att_output *>(obuf.data()), static_cast<uint32_t>(os), &done);
  if (r < 0 || done != b.n)
    fail("update_batch with strides " + std::to_string(ss) + "/" + std::to_string(os) + " returned " + code(r) +
         " after " + std::to_string(done) + " samples: " + b.f.error());
  Run got = b.blank();
  for (uint32_t i = 0; i < b.n; ++i) {
    std::memcpy(&got.out[i], &obuf[i * os], sizeof(att_output));
    got.rc[i] = b.want.rc[i];
    for (std::size_t k = sizeof(att_output); k < os; ++k)
      if (obuf[i * os + k] != 0xA5)
        fail("update_batch wrote past an output's hdr.size (output " + std::to_string(i) + ")");
  }
  require_same(got, b.want, b.s, 0, b.bits,
               std::string("update_batch with larger structs and strides differs from ") + b.reference);
}

// Outputs NULL for the first half: the state advances all the same.
void null_outputs(const Batch &b) {
  b.f.init();
  const uint32_t half = b.n / 2;
  uint32_t done = 0;
  att_filter *raw = b.f.raw();
  const att_result r = raw->update_batch(raw, b.s.data(), half, sizeof(att_sample), nullptr, sizeof(att_output), &done);
  if (r < 0 || done != half)
    fail("update_batch with outputs NULL returned " + code(r) + " after " + std::to_string(done) + ": " + b.f.error());
  Run got = b.blank();
  b.run(half, b.n - half, got);
  const Run tail{std::vector<att_output>(got.out.begin() + half, got.out.end()),
                 std::vector<att_result>(got.rc.begin() + half, got.rc.end())};
  const Run wtail{std::vector<att_output>(b.want.out.begin() + half, b.want.out.end()),
                  std::vector<att_result>(b.want.rc.begin() + half, b.want.rc.end())};
  require_same(tail, wtail, b.s, half, b.bits, "after update_batch with outputs NULL, the continuation differs");
}

// update_batch from a fresh initialize() over the first 80 samples with sample k's time repeated: it must
// stop there with ATT_E_TIME and *processed = k. Returns the outputs it wrote.
std::vector<att_output> batch_stopped_at(Instance &f, const std::vector<att_sample> &s, uint32_t k) {
  std::vector<att_sample> bad(s.begin(), s.begin() + 80);
  bad[k].t_ns = bad[k - 1].t_ns;
  f.init();
  std::vector<att_output> outs(bad.size(), make_output());
  uint32_t done = 999;
  att_filter *raw = f.raw();
  const att_result r = raw->update_batch(raw, bad.data(), static_cast<uint32_t>(bad.size()), sizeof(att_sample),
                                         outs.data(), sizeof(att_output), &done);
  if (r != ATT_E_TIME)
    fail("update_batch with a repeated t_ns at index " + std::to_string(k) + " returned " + code(r) +
         ", expected ATT_E_TIME");
  if (done != k)
    fail("update_batch stopped by the sample at index " + std::to_string(k) + " reported " + std::to_string(done) +
         " processed");
  return outs;
}

// Stops at the first error with *processed = its index; the state is as after the samples before it.
void stops_at_an_error(const Batch &b) {
  const uint32_t k = 40;
  const std::vector<att_output> outs = batch_stopped_at(b.f, b.s, k);
  Run got;
  got.out.assign(outs.begin(), outs.begin() + k);
  got.rc.assign(b.want.rc.begin(), b.want.rc.begin() + k);
  const Run rest = run_updates(b.f, b.s, k, b.n);
  got.out.insert(got.out.end(), rest.out.begin(), rest.out.end());
  got.rc.insert(got.rc.end(), rest.rc.begin(), rest.rc.end());
  require_same(got, b.want, b.s, 0, b.bits, "after update_batch stopped at an error, outputs or state differ");
}

void no_samples(const Batch &b) {
  b.f.init();
  uint32_t done = 5;
  att_filter *raw = b.f.raw();
  const att_result r = raw->update_batch(raw, b.s.data(), 0, sizeof(att_sample), nullptr, sizeof(att_output), &done);
  if (r != ATT_OK || done != 0)
    fail("update_batch of 0 samples returned " + code(r) + " with " + std::to_string(done) + " processed");
}

// A non-causal filter (ATT_CAP_NON_CAUSAL): update_batch over the whole recording, from a fresh
// initialize(), is a function of its input: every output finite and unit, the same outputs for the same
// input twice (bitwise with ATT_CAP_DETERMINISTIC) and with larger structs and strides; an error in the
// middle stops it with *processed = its index and outputs equal to a batch of the samples before it alone;
// NULL outputs and an empty batch are accepted. (update_batch cannot equal update() per sample here.)
std::string check_whole_batch(Instance &f, const std::vector<att_sample> &s, bool bits) {
  const auto n = static_cast<uint32_t>(s.size());
  Run none;
  none.out.assign(s.size(), make_output());
  none.rc.assign(s.size(), ATT_OK);
  auto whole = [&](const std::vector<att_sample> &in) {
    const Batch b{f, in, none, bits, static_cast<uint32_t>(in.size())};
    Run r = b.blank();
    f.init();
    b.run(0, b.n, r);
    return r;
  };
  const Run first = whole(s);
  for (uint32_t i = 0; i < n; ++i) {
    const att_output &o = first.out[i];
    if (!(o.valid & ATT_O_ATTITUDE)) continue;
    const double q2 = o.q.w * o.q.w + o.q.x * o.q.x + o.q.y * o.q.y + o.q.z * o.q.z;
    if (!std::isfinite(q2) || std::fabs(q2 - 1.0) > 1e-6) fail(at(s[i], i) + ": attitude not finite and unit");
  }
  require_same(whole(s), first, s, 0, bits, "update_batch over the same recording twice gives other outputs");
  const Batch b{f, s, first, bits, n, "update_batch with normal strides"};
  larger_structs(b);
  // Stops at an error; the samples before it are what a batch of them alone gives.
  const uint32_t k = 40;
  const std::vector<att_output> outs = batch_stopped_at(f, s, k);
  const std::vector<att_sample> head(s.begin(), s.begin() + k);
  const Run want = whole(head);
  Run got = want;
  got.out.assign(outs.begin(), outs.begin() + k);
  require_same(got, want, head, 0, bits,
               "update_batch stopped at an error: its outputs differ from a batch of the samples before it");
  f.init();
  uint32_t done = 0;
  att_filter *raw = f.raw();
  if (raw->update_batch(raw, s.data(), n, sizeof(att_sample), nullptr, sizeof(att_output), &done) < 0 || done != n)
    fail("update_batch with outputs NULL failed after " + std::to_string(done) + " samples: " + f.error());
  no_samples(b);
  return std::string("non-causal (ATT_CAP_NON_CAUSAL): the whole recording in one call, finite unit outputs, ") +
         (bits ? "bitwise" : "within 1e-9") +
         " the same for the same input twice and with larger structs and strides; stops at an error with "
         "*processed = its index and the outputs of the samples before it alone; NULL outputs accepted";
}

}  // namespace

std::string check_update_batch(Ctx &c) {
  const auto &s = data().samples;
  Instance f(c.L, c.d);
  if (!f.has_batch()) throw Skip{"the instance has no update_batch slot (hosts fall back to update())"};
  if (c.d->capabilities & ATT_CAP_NON_CAUSAL) return check_whole_batch(f, s, deterministic(*c.d));
  f.init();
  const Run want = run_updates(f, s);
  // Per-sample codes are not returned by update_batch: only warnings-or-better are comparable; require the
  // reference to have had no errors on clean data.
  for (std::size_t i = 0; i < s.size(); ++i)
    if (want.rc[i] < 0) fail(at(s[i], i) + ": update() returned " + code(want.rc[i]) + " on clean data");
  const Batch b{f, s, want, deterministic(*c.d), static_cast<uint32_t>(s.size())};
  whole_and_in_blocks(b);
  larger_structs(b);
  null_outputs(b);
  stops_at_an_error(b);
  no_samples(b);
  return std::string("equal to update() ") + (b.bits ? "bitwise" : "within 1e-9") +
         " in one call, in mixed blocks, with larger structs and strides, after NULL outputs; stops at an error with "
         "*processed = its index";
}

}  // namespace attitude::check_detail
