/* Includes the ABI header in a C translation unit built with -Wall -Wextra -Wpedantic -Werror. */
#include <attitude/plugin.h>

int abi_layout_checked(void);

/* Revision 2 of the v1 header: ATT_CAP_NON_CAUSAL, bit 10, without a new interface version. */
#if !defined(ATT_HEADER_REVISION) || ATT_HEADER_REVISION < 2
#error "attitude/plugin.h: expected header revision 2 or later"
#endif
typedef char non_causal_is_capability_bit_10[ATT_CAP_NON_CAUSAL == ((uint64_t)1 << 10) ? 1 : -1];

int main(void) {
  att_sample s;
  s.hdr.type = ATT_T_SAMPLE;
  s.hdr.size = (uint32_t)sizeof s;
  return (abi_layout_checked() && s.hdr.type == ATT_T_SAMPLE && ATT_INTERFACE_VERSION == 1u) ? 0 : 1;
}
