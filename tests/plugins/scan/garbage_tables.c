/* Its descriptor is garbage: every pointer in it points nowhere. */
#include <attitude/plugin.h>
#include <stdint.h>
#include <string.h>

static unsigned char garbage[sizeof(att_filter_desc)];
static const att_filter_desc *ATT_CALL gt_get_filter(uint32_t i) {
  memset(garbage, 0x5B, sizeof garbage); /* size, counts and pointers 0x5b5b... */
  return i == 0 ? (const att_filter_desc *)(void *)garbage : NULL;
}
static att_result ATT_CALL gt_create(const char *id, const att_create_info *info, att_filter **out, char *err,
                                     uint32_t cap) {
  (void)id;
  (void)info;
  (void)err;
  (void)cap;
  *out = NULL;
  return ATT_E_UNSUPPORTED;
}
static const att_library gt_library = {sizeof(att_library), 1, gt_get_filter, gt_create, NULL, NULL};
ATT_EXPORT att_result ATT_CALL attitude_negotiate(const att_negotiate_in *in, att_negotiate_out *out) {
  (void)in;
  out->version = 1u;
  out->library = &gt_library;
  return ATT_OK;
}
