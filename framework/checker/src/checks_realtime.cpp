// The realtime claim: no allocation or free in update() and update_batch(), counted by the interposed
// allocator (the attitude-check-plugin program links it).
#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "checks_support.hpp"
#include "hostile_samples.hpp"

namespace attitude::check_detail {

std::string check_realtime(Ctx &c) {
  if (!(c.d->capabilities & ATT_CAP_REALTIME_SAFE)) throw Skip{"not claimed (no ATT_CAP_REALTIME_SAFE)"};
  if (!alloc_counter::available())
    throw Skip{"allocation counting is unavailable in this build (a sanitizer owns malloc)"};
  // The counter must see a plain malloc, or a pass would mean nothing.
  alloc_counter::arm(true);
  const uint64_t a0 = alloc_counter::allocations();
  void *volatile probe = std::malloc(24);
  std::free(probe);
  const uint64_t a1 = alloc_counter::allocations();
  alloc_counter::arm(false);
  if (a1 == a0)
    fail("the allocation counter did not see a malloc() (the allocator is not interposed in this executable)");

  const auto &base = data().samples;
  // The stream: the recording, then hostile samples with normal ones between them, all prepared up front.
  std::vector<att_sample> stream(base.begin(), base.end());
  int64_t t = base.back().t_ns;
  for (std::size_t rep = 0; rep < 2; ++rep)
    for (const Hostile &h : kHostile) {
      for (std::size_t i = 0; i < 3; ++i) {
        att_sample x = base[100 + i];
        t += 10000000;
        x.t_ns = t;
        stream.push_back(x);
      }
      att_sample x = base[103];
      h.apply(x);
      const int64_t jump = x.t_ns - base[103].t_ns;  // the "time step" kinds
      t += std::strcmp(h.name, "time step 1 ns") == 0 ? 1 : 10000000 + jump;
      x.t_ns = t;
      stream.push_back(x);
    }
  Instance f(c.L, c.d);
  f.init();
  std::vector<att_output> outs(stream.size(), make_output());
  std::vector<uint64_t> after(stream.size(), 0);
  const uint64_t before = alloc_counter::allocations(), fbefore = alloc_counter::frees();
  alloc_counter::arm(true);
  for (std::size_t i = 0; i < stream.size(); ++i) {
    f.raw()->update(f.raw(), &stream[i], &outs[i]);
    after[i] = alloc_counter::allocations() + alloc_counter::frees();
  }
  alloc_counter::arm(false);
  const uint64_t na = alloc_counter::allocations() - before, nf = alloc_counter::frees() - fbefore;
  if (na || nf) {
    std::size_t first = 0;
    while (first < stream.size() && after[first] == before + fbefore) ++first;
    fail(std::to_string(na) + " allocation(s) and " + std::to_string(nf) + " free(s) in " +
         std::to_string(stream.size()) + " update() calls, the first in " +
         (first < stream.size() ? at(stream[first], first) : std::string("?")) +
         " (ATT_CAP_REALTIME_SAFE promises none)");
  }
  std::string batch;
  if (f.has_batch()) {
    f.init();
    const uint64_t b0 = alloc_counter::allocations(), bf0 = alloc_counter::frees();
    uint32_t done = 0;
    alloc_counter::arm(true);
    std::size_t i = 0;
    while (i < stream.size()) {
      const auto len = static_cast<uint32_t>(std::min<std::size_t>(97, stream.size() - i));
      const att_result r =
          f.raw()->update_batch(f.raw(), &stream[i], len, sizeof(att_sample), &outs[i], sizeof(att_output), &done);
      i += r < 0 ? done + 1 : len;
    }
    alloc_counter::arm(false);
    const uint64_t ba = alloc_counter::allocations() - b0, bfr = alloc_counter::frees() - bf0;
    if (ba || bfr)
      fail(std::to_string(ba) + " allocation(s) and " + std::to_string(bfr) + " free(s) in update_batch() over " +
           std::to_string(stream.size()) + " samples (ATT_CAP_REALTIME_SAFE promises none)");
    batch = " and update_batch()";
  }
  return "no allocation or free in " + std::to_string(stream.size()) + " update()" + batch +
         " calls (recording and hostile samples), counted by the interposed allocator";
}

}  // namespace attitude::check_detail
