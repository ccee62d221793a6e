/* Aborts in a constructor: loading the file at all ends the process that loads it. */
#include <stdlib.h>

#include "../common.h"
__attribute__((constructor)) static void ca_abort(void) {
  abort();
}
#include "common_negotiate.h"
