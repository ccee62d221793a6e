/* The usual negotiation of the loader-test plugins (../common.h's library). */
ATT_EXPORT att_result ATT_CALL attitude_negotiate(const att_negotiate_in *in, att_negotiate_out *out) {
  if (!in || !out) return ATT_E_INVALID_ARG;
  if (in->min_version > 1u || in->max_version < 1u) return ATT_E_UNSUPPORTED;
  out->version = 1u;
  out->library = &tp_library;
  return ATT_OK;
}
