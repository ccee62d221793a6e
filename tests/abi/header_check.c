/* Includes the ABI header in a C translation unit built with -Wall -Wextra -Wpedantic -Werror. */
#include <attitude/plugin.h>

int abi_layout_checked(void);

/* Revision 2 of the v1 header: ATT_CAP_NON_CAUSAL, bit 10, without a new interface version. */
#if !defined(ATT_HEADER_REVISION) || ATT_HEADER_REVISION < 2
#error "attitude/plugin.h: expected header revision 2 or later"
#endif
typedef char non_causal_is_capability_bit_10[ATT_CAP_NON_CAUSAL == ((uint64_t)1 << 10) ? 1 : -1];

/* Revision 3: the held-reading sample flags, bits 8-10 of att_sample.valid (bit 7 stays free). */
#if ATT_HEADER_REVISION < 3
#error "attitude/plugin.h: expected header revision 3 or later"
#endif
typedef char held_flags_are_bits_8_to_10[(ATT_S_GYRO_HELD == (1u << 8) && ATT_S_ACCEL_HELD == (1u << 9) &&
                                          ATT_S_MAG_HELD == (1u << 10))
                                             ? 1
                                             : -1];

int main(void) {
  att_sample s;
  s.hdr.type = ATT_T_SAMPLE;
  s.hdr.size = (uint32_t)sizeof s;
  return (abi_layout_checked() && s.hdr.type == ATT_T_SAMPLE && ATT_INTERFACE_VERSION == 1u) ? 0 : 1;
}
