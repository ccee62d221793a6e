/* A small conforming C filter that the misbehaving test plugins (crashes.c, hangs.c, allocates.c) break
 * in one place each, through the hook MB_HOOK(state, sample) called at the start of every processed
 * sample. Everything else passes `attitude check-plugin` (tests/unit/test_check_plugin.cpp).
 *
 * Filter: the gyro integrated from the identity, first order, q <- normalize(q (x) [1, w dt / 2]); a
 * step that would not be finite is skipped (ATT_ST_GYRO_SKIPPED). The accelerometer is only inspected
 * (its usability is reported in the status). One runtime parameter "gain" (unused) and one
 * construction-time parameter "order", so the parameter checks have both kinds.
 *
 * Before including: #define MB_ID "test.<name>", MB_CAPS (extra capability bits) and MB_HOOK(s, smp);
 * optionally MB_OUTPUT(q), applied to the attitude written to the output, and MB_NEGOTIATE_HOOK(), called at the
 * start of attitude_negotiate. */
#include <attitude/plugin.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef MB_OUTPUT
#define MB_OUTPUT(q) (q)
#endif
#ifndef MB_NEGOTIATE_HOOK
#define MB_NEGOTIATE_HOOK()
#endif

typedef struct mb_state {
  att_filter vt; /* first member */
  double gain;
  double order;
  att_quat q;
  int initialized, ever_initialized, have_time;
  int64_t t_prev;
  void *scratch; /* used by allocates.c */
  char err[160];
} mb_state;

static mb_state *mb_self(att_filter *f) {
  return (mb_state *)f->plugin_data;
}
static att_result mb_fail(mb_state *s, att_result r, const char *m) {
  snprintf(s->err, sizeof s->err, "%s", m);
  return r;
}

enum { MB_P_GAIN = 1, MB_P_ORDER = 2 };
static const double mb_gain_default[1] = {0.02};
static const double mb_order_default[1] = {1.0};
static const att_param_desc mb_params[2] = {{MB_P_GAIN, ATT_PARAM_F64, ATT_PF_RUNTIME, 1, "gain", "",
                                             "an unused runtime gain", 0.0, 1.0, mb_gain_default, NULL},
                                            {MB_P_ORDER, ATT_PARAM_I64, 0, 1, "order", "",
                                             "an unused construction-time integer", 1.0, 4.0, mb_order_default, NULL}};
static const att_filter_desc mb_desc = {sizeof(att_filter_desc),
                                        2,
                                        MB_ID,
                                        "Misbehaving test filter",
                                        "0.0.1",
                                        "tests",
                                        "gyro integration that misbehaves on purpose (tests of the plugin checker)",
                                        ATT_CAP_USES_GYRO | ATT_CAP_USES_ACCEL | ATT_CAP_DETERMINISTIC | (MB_CAPS),
                                        mb_params};

static void ATT_CALL mb_destroy(att_filter *f) {
  free(mb_self(f)->scratch);
  free(mb_self(f));
}

static att_result ATT_CALL mb_set_param(att_filter *f, uint32_t id, const double *v, uint32_t n) {
  mb_state *s = mb_self(f);
  if (id != MB_P_GAIN && id != MB_P_ORDER) return mb_fail(s, ATT_E_UNSUPPORTED, "unknown parameter id");
  if (!v || n != 1) return mb_fail(s, ATT_E_INVALID_ARG, "wrong value count");
  if (id == MB_P_ORDER && s->ever_initialized) return mb_fail(s, ATT_E_BAD_STATE, "order is fixed after initialize()");
  if (id == MB_P_GAIN) {
    if (!(v[0] >= 0.0 && v[0] <= 1.0)) return mb_fail(s, ATT_E_OUT_OF_RANGE, "gain outside [0, 1]");
    s->gain = v[0];
  } else {
    if (!(v[0] >= 1.0 && v[0] <= 4.0) || v[0] != floor(v[0]))
      return mb_fail(s, ATT_E_OUT_OF_RANGE, "order: an integer in [1, 4]");
    s->order = v[0];
  }
  return ATT_OK;
}

static att_result ATT_CALL mb_get_param(att_filter *f, uint32_t id, double *v, uint32_t n) {
  mb_state *s = mb_self(f);
  if (id != MB_P_GAIN && id != MB_P_ORDER) return mb_fail(s, ATT_E_UNSUPPORTED, "unknown parameter id");
  if (!v || n != 1) return mb_fail(s, ATT_E_INVALID_ARG, "wrong value count");
  v[0] = id == MB_P_GAIN ? s->gain : s->order;
  return ATT_OK;
}

static att_result ATT_CALL mb_initialize(att_filter *f, const att_init_info *in) {
  mb_state *s = mb_self(f);
  s->q.w = 1.0;
  s->q.x = s->q.y = s->q.z = 0.0;
  s->have_time = 0;
  if (in) {
    if (in->hdr.type != ATT_T_INIT_INFO || in->hdr.size < offsetof(att_init_info, gyro_bias0))
      return mb_fail(s, ATT_E_INVALID_ARG, "bad att_init_info");
    if (in->valid & ATT_I_ATTITUDE) s->q = in->q0;
    if (in->valid & ATT_I_TIME) {
      s->t_prev = in->t_ns;
      s->have_time = 1;
    }
  }
  s->initialized = s->ever_initialized = 1;
  return ATT_OK;
}

static att_result mb_step(mb_state *s, const att_sample *smp, att_output *out) {
  double dt = 0.0;
  int gyro_ok, acc_ok;
  if (!smp || smp->hdr.type != ATT_T_SAMPLE || smp->hdr.size < offsetof(att_sample, device_q))
    return mb_fail(s, ATT_E_INVALID_ARG, "bad att_sample");
  if (!s->initialized) return mb_fail(s, ATT_E_BAD_STATE, "update before initialize");
  if (s->have_time) {
    if (smp->t_ns <= s->t_prev) return mb_fail(s, ATT_E_TIME, "sample time is not after the previous sample");
    dt = (double)(smp->t_ns - s->t_prev) * 1e-9;
  }
  MB_HOOK(s, smp);
  s->t_prev = smp->t_ns;
  s->have_time = 1;
  out->t_ns = smp->t_ns;
  out->valid = ATT_O_ATTITUDE;
  out->status = 0;
  gyro_ok = (smp->valid & ATT_S_GYRO) && isfinite(smp->gyro.x) && isfinite(smp->gyro.y) && isfinite(smp->gyro.z);
  acc_ok = (smp->valid & ATT_S_ACCEL) && isfinite(smp->accel.x + smp->accel.y + smp->accel.z) &&
           (smp->accel.x != 0.0 || smp->accel.y != 0.0 || smp->accel.z != 0.0);
  if (gyro_ok) {
    const att_quat q = s->q;
    const double hx = 0.5 * dt * smp->gyro.x, hy = 0.5 * dt * smp->gyro.y, hz = 0.5 * dt * smp->gyro.z;
    att_quat r;
    double n;
    r.w = q.w - q.x * hx - q.y * hy - q.z * hz;
    r.x = q.x + q.w * hx + q.y * hz - q.z * hy;
    r.y = q.y + q.w * hy - q.x * hz + q.z * hx;
    r.z = q.z + q.w * hz + q.x * hy - q.y * hx;
    n = sqrt(r.w * r.w + r.x * r.x + r.y * r.y + r.z * r.z);
    if (isfinite(n) && n > 0.0 && isfinite(r.w / n) && isfinite(r.x / n) && isfinite(r.y / n) && isfinite(r.z / n)) {
      s->q.w = r.w / n;
      s->q.x = r.x / n;
      s->q.y = r.y / n;
      s->q.z = r.z / n;
    } else {
      gyro_ok = 0;
    }
  }
  if (!gyro_ok) out->status |= ATT_ST_GYRO_SKIPPED;
  if (!acc_ok) out->status |= ATT_ST_ACCEL_SKIPPED;
  out->q = MB_OUTPUT(s->q);
  return gyro_ok || acc_ok ? ATT_OK : ATT_W_SAMPLE_IGNORED;
}

static att_result ATT_CALL mb_update(att_filter *f, const att_sample *smp, att_output *out) {
  mb_state *s = mb_self(f);
  if (!out || out->hdr.type != ATT_T_OUTPUT || out->hdr.size < offsetof(att_output, cov))
    return mb_fail(s, ATT_E_INVALID_ARG, "bad att_output");
  return mb_step(s, smp, out);
}

static att_result ATT_CALL mb_update_batch(att_filter *f, const att_sample *samples, uint32_t count,
                                           uint32_t sample_stride, att_output *outputs, uint32_t output_stride,
                                           uint32_t *processed) {
  mb_state *s = mb_self(f);
  uint32_t i;
  att_output scratch;
  memset(&scratch, 0, sizeof scratch);
  scratch.hdr.type = ATT_T_OUTPUT;
  scratch.hdr.size = sizeof scratch;
  if (processed) *processed = 0;
  if (count && (!samples || sample_stride < offsetof(att_sample, device_q)))
    return mb_fail(s, ATT_E_INVALID_ARG, "bad sample array");
  if (outputs && (outputs->hdr.type != ATT_T_OUTPUT || outputs->hdr.size < offsetof(att_output, cov) ||
                  output_stride < outputs->hdr.size))
    return mb_fail(s, ATT_E_INVALID_ARG, "bad output array");
  for (i = 0; i < count; ++i) {
    const att_sample *smp = (const att_sample *)((const char *)samples + (size_t)i * sample_stride);
    att_output *o = outputs ? (att_output *)((char *)outputs + (size_t)i * output_stride) : &scratch;
    att_result r = mb_step(s, smp, o);
    if (r < 0) return r;
    if (processed) *processed = i + 1;
  }
  return ATT_OK;
}

static const char *ATT_CALL mb_last_error(att_filter *f) {
  return mb_self(f)->err;
}
static const void *ATT_CALL mb_filter_extension(att_filter *f, const char *id) {
  (void)f;
  (void)id;
  return NULL;
}
static const att_filter_desc *ATT_CALL mb_get_filter(uint32_t i) {
  return i == 0 ? &mb_desc : NULL;
}

static att_result ATT_CALL mb_create(const char *id, const att_create_info *info, att_filter **out, char *err,
                                     uint32_t cap) {
  mb_state *s;
  if (!out || !id) return ATT_E_INVALID_ARG;
  *out = NULL;
  if (strcmp(id, mb_desc.id) != 0) {
    if (err && cap) snprintf(err, cap, "unknown filter '%s'", id);
    return ATT_E_UNSUPPORTED;
  }
  if (info && info->world_frame != ATT_FRAME_ENU) {
    if (err && cap) snprintf(err, cap, "only the ENU world frame is supported");
    return ATT_E_UNSUPPORTED;
  }
  s = (mb_state *)calloc(1, sizeof *s);
  if (!s) return ATT_E_NO_MEMORY;
  s->vt.size = sizeof(att_filter);
  s->vt.desc = &mb_desc;
  s->vt.plugin_data = s;
  s->vt.destroy = mb_destroy;
  s->vt.set_param = mb_set_param;
  s->vt.get_param = mb_get_param;
  s->vt.initialize = mb_initialize;
  s->vt.update = mb_update;
  s->vt.update_batch = mb_update_batch;
  s->vt.last_error = mb_last_error;
  s->vt.get_extension = mb_filter_extension;
  s->gain = mb_gain_default[0];
  s->order = mb_order_default[0];
  s->q.w = 1.0;
  *out = &s->vt;
  return ATT_OK;
}

static const void *ATT_CALL mb_library_extension(const char *id) {
  (void)id;
  return NULL;
}
static void ATT_CALL mb_deinit(void) {}
static const att_library mb_library = {sizeof(att_library),  1,        mb_get_filter, mb_create,
                                       mb_library_extension, mb_deinit};

ATT_EXPORT att_result ATT_CALL attitude_negotiate(const att_negotiate_in *in, att_negotiate_out *out) {
  MB_NEGOTIATE_HOOK();
  if (!in || !out || in->hdr.type != ATT_T_NEGOTIATE_IN || out->hdr.type != ATT_T_NEGOTIATE_OUT ||
      out->hdr.size < sizeof(att_negotiate_out))
    return ATT_E_INVALID_ARG;
  if (in->min_version > ATT_INTERFACE_VERSION || in->max_version < 1u || in->min_version > in->max_version)
    return ATT_E_UNSUPPORTED;
  out->version = ATT_INTERFACE_VERSION;
  out->library = &mb_library;
  return ATT_OK;
}
