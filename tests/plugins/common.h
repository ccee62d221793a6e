/* A minimal, valid one-filter library that the misbehaving test plugins alter in one place each. */
#include <attitude/plugin.h>

#include <stdio.h>
#include <string.h>

#ifndef TP_FILTER_ID
#define TP_FILTER_ID "test.ok"
#endif
#ifndef TP_DEFAULT
#define TP_DEFAULT 0.5
#endif
#ifndef TP_FILTER_COUNT
#define TP_FILTER_COUNT 1
#endif
#ifndef TP_PARAM_COUNT
#define TP_PARAM_COUNT 1
#endif

static const double tp_default[1] = {TP_DEFAULT};
static const att_param_desc tp_params[1] = {
    {1, ATT_PARAM_F64, 0, 1, "gain", "", "a gain", 0.0, 1.0, tp_default, NULL}};
static const att_filter_desc tp_desc = {sizeof(att_filter_desc), TP_PARAM_COUNT, TP_FILTER_ID, "Test filter", "0.0.1", "tests",
                                        "a filter for loader tests", ATT_CAP_USES_GYRO, tp_params};
static const att_filter_desc *ATT_CALL tp_get_filter(uint32_t i) { return i < TP_FILTER_COUNT ? &tp_desc : NULL; }
static att_result ATT_CALL tp_create(const char *id, const att_create_info *info, att_filter **out, char *err,
                                     uint32_t cap) {
  (void)id;
  (void)info;
  if (out) *out = NULL;
  if (err && cap) snprintf(err, cap, "test plugins create no instances");
  return ATT_E_UNSUPPORTED;
}
static const void *ATT_CALL tp_ext(const char *id) {
  (void)id;
  return NULL;
}
static void ATT_CALL tp_deinit(void) {}
static const att_library tp_library = {sizeof(att_library), TP_FILTER_COUNT, tp_get_filter, tp_create, tp_ext, tp_deinit};
