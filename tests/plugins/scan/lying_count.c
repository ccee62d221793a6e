/* Claims 1000 parameters, has one: the host must not trust param_count (it reads past the array). */
#define TP_FILTER_ID "test.lying-count"
#define TP_PARAM_COUNT 1000
#include "../common.h"
#include "common_negotiate.h"
