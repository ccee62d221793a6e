// Misbehaving filters, written against attitude/plugin.h directly (no SDK, no exception guard), for the
// host's robustness tests. Each behaves (identity attitude) for its first 100 samples, then:
//   test.hostile-nan       returns a NaN quaternion         test.hostile-nonunit  returns q = (2, 0, 0, 0)
//   test.hostile-error     returns ATT_E_NUMERIC            test.hostile-throw    throws a C++ exception
//   test.hostile-overflow  writes 64 bytes past its output  test.hostile-slow     sleeps 2 s per update
//   test.hostile-crash     dereferences a null pointer
//   test.hostile-exit      calls exit(0)                    test.hostile-fork     starts `sleep 40` in the
//                                                           background (once), then behaves
//   test.hostile-write     writes into its (const) sample: the next filter must not see it
#include <attitude/plugin.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <thread>

namespace {

enum Kind { kNan, kNonUnit, kError, kThrow, kOverflow, kSlow, kCrash, kExit, kFork, kWrite, kCount };
const char *const kIds[kCount] = {
    "test.hostile-nan",  "test.hostile-nonunit", "test.hostile-error", "test.hostile-throw", "test.hostile-overflow",
    "test.hostile-slow", "test.hostile-crash",   "test.hostile-exit",  "test.hostile-fork",  "test.hostile-write"};

att_filter_desc make_desc(int k) {
  att_filter_desc d{};
  d.size = sizeof d;
  d.param_count = 0;
  d.id = kIds[k];
  d.name = kIds[k];
  d.version = "0.0.1";
  d.vendor = "tests";
  d.description = "a filter that misbehaves after 100 samples";
  d.capabilities = ATT_CAP_USES_GYRO;
  d.params = nullptr;
  return d;
}
const att_filter_desc kDescs[kCount] = {make_desc(0), make_desc(1), make_desc(2), make_desc(3), make_desc(4),
                                        make_desc(5), make_desc(6), make_desc(7), make_desc(8), make_desc(9)};

struct Inst {
  att_filter vt;
  int kind;
  long count;
};

Inst *self(att_filter *f) { return static_cast<Inst *>(f->plugin_data); }

void ATT_CALL destroy(att_filter *f) { delete self(f); }
att_result ATT_CALL set_param(att_filter *, uint32_t, const double *, uint32_t) { return ATT_E_UNSUPPORTED; }
att_result ATT_CALL get_param(att_filter *, uint32_t, double *, uint32_t) { return ATT_E_UNSUPPORTED; }
att_result ATT_CALL initialize(att_filter *f, const att_init_info *) {
  self(f)->count = 0;
  return ATT_OK;
}
att_result ATT_CALL update(att_filter *f, const att_sample *s, att_output *out) {
  Inst *i = self(f);
  out->t_ns = s->t_ns;
  out->valid = ATT_O_ATTITUDE;
  out->status = 0;
  out->q = {1.0, 0.0, 0.0, 0.0};
  if (++i->count <= 100) return ATT_OK;
  switch (i->kind) {
    case kNan: out->q.w = std::nan(""); break;
    case kNonUnit: out->q.w = 2.0; break;
    case kError: return ATT_E_NUMERIC;
    case kThrow: throw std::runtime_error("thrown across the C boundary");
    case kOverflow: std::memset(reinterpret_cast<char *>(out) + out->hdr.size, 0x5A, 64); break;
    case kSlow: std::this_thread::sleep_for(std::chrono::seconds(2)); break;
    case kCrash: {
      volatile int *p = nullptr;
      *p = 1;
      break;
    }
    case kExit: std::exit(0);
    case kFork:
      // A background process that outlives this call and holds every descriptor the process had but the
      // standard ones.
      if (i->count == 101 && std::system("sleep 40 </dev/null >/dev/null 2>&1 &") != 0) return ATT_E_INTERNAL;
      break;
    case kWrite: const_cast<att_sample *>(s)->gyro.x += 1.0; break;
    default: break;
  }
  return ATT_OK;
}
att_result ATT_CALL update_batch(att_filter *f, const att_sample *samples, uint32_t n, uint32_t sstride, att_output *outs,
                                 uint32_t ostride, uint32_t *processed) {
  uint32_t k = 0;
  for (; k < n; ++k) {
    const att_sample *s = reinterpret_cast<const att_sample *>(reinterpret_cast<const char *>(samples) + std::size_t{k} * sstride);
    att_output *o = reinterpret_cast<att_output *>(reinterpret_cast<char *>(outs) + std::size_t{k} * ostride);
    const att_result r = update(f, s, o);
    if (r < 0) break;
  }
  if (processed) *processed = k;
  return k == n ? ATT_OK : ATT_E_NUMERIC;
}
const char *ATT_CALL last_error(att_filter *) { return "hostile filter failed on purpose"; }
const void *ATT_CALL get_extension(att_filter *, const char *) { return nullptr; }

const att_filter_desc *ATT_CALL get_filter(uint32_t i) { return i < kCount ? &kDescs[i] : nullptr; }
att_result ATT_CALL create(const char *id, const att_create_info *, att_filter **out, char *err, uint32_t cap) {
  *out = nullptr;
  for (int k = 0; k < kCount; ++k)
    if (std::strcmp(id, kIds[k]) == 0) {
      Inst *i = new Inst{};
      i->kind = k;
      i->vt = {sizeof(att_filter), 0, &kDescs[k], i, destroy, set_param, get_param, initialize,
               update, update_batch, last_error, get_extension};
      *out = &i->vt;
      return ATT_OK;
    }
  if (err && cap) std::snprintf(err, cap, "unknown filter '%s'", id);
  return ATT_E_UNSUPPORTED;
}
const void *ATT_CALL lib_extension(const char *) { return nullptr; }
void ATT_CALL deinit() {}
const att_library kLibrary = {sizeof(att_library), kCount, get_filter, create, lib_extension, deinit};

}  // namespace

extern "C" ATT_EXPORT att_result ATT_CALL attitude_negotiate(const att_negotiate_in *in, att_negotiate_out *out) {
  if (!in || !out || in->min_version > 1u || in->max_version < 1u) return ATT_E_UNSUPPORTED;
  out->version = 1;
  out->library = &kLibrary;
  return ATT_OK;
}
