/* Never returns from attitude_negotiate. */
#include <unistd.h>

#include "../common.h"
ATT_EXPORT att_result ATT_CALL attitude_negotiate(const att_negotiate_in *in, att_negotiate_out *out) {
  (void)in;
  (void)out;
  for (;;) sleep(1);
}
