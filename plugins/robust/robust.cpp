// The plugin robust: the filter class of robust_filter.hpp (its header comment describes it).
#include "robust_filter.hpp"

ATTITUDE_PLUGIN_LIBRARY(Robust)
