/* Ends the process with exit(0) in attitude_negotiate. */
#include <stdlib.h>

#include "../common.h"
ATT_EXPORT att_result ATT_CALL attitude_negotiate(const att_negotiate_in *in, att_negotiate_out *out) {
  (void)in;
  (void)out;
  exit(0);
}
