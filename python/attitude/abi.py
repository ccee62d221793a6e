"""Constants of the plugin ABI (attitude/plugin.h) and the C host API (attitude/host.h), same names and values.

The tests check them against the library where it can tell (atth_result_name of every result code).
"""

ATTH_API_VERSION = 2  # recordings, metrics and graph runs (atth_recording_*, atth_metric_*, atth_run_graph)
ATT_INTERFACE_VERSION = 1

# Results: negative = error, 0 = success, positive = warning.
ATT_OK = 0
ATT_W_SAMPLE_IGNORED = 1
ATT_E_INVALID_ARG = -1
ATT_E_UNSUPPORTED = -2
ATT_E_BAD_STATE = -3
ATT_E_OUT_OF_RANGE = -4
ATT_E_NUMERIC = -5
ATT_E_NO_MEMORY = -6
ATT_E_INTERNAL = -7
ATT_E_TIME = -8
ATTH_E_NOT_FOUND = -100
ATTH_E_LOAD = -101
ATTH_E_NO_ESTIMATE = -102

# Parameter types and flags.
ATT_PARAM_F64 = 1
ATT_PARAM_I64 = 2
ATT_PARAM_BOOL = 3
ATT_PARAM_ENUM = 4
ATT_PF_RUNTIME = 1 << 0
ATT_PF_READONLY = 1 << 1

# Capabilities.
ATT_CAP_USES_GYRO = 1 << 0
ATT_CAP_USES_ACCEL = 1 << 1
ATT_CAP_USES_MAG = 1 << 2
ATT_CAP_OUT_COVARIANCE = 1 << 3
ATT_CAP_OUT_GYRO_BIAS = 1 << 4
ATT_CAP_USES_QSF = 1 << 5
ATT_CAP_REALTIME_SAFE = 1 << 6
ATT_CAP_DETERMINISTIC = 1 << 7
ATT_CAP_FRAME_NED = 1 << 8
ATT_CAP_USES_DEVICE_ATTITUDE = 1 << 9
CAPABILITY_NAMES = {
    ATT_CAP_USES_GYRO: "gyro",
    ATT_CAP_USES_ACCEL: "accel",
    ATT_CAP_USES_MAG: "mag",
    ATT_CAP_OUT_COVARIANCE: "covariance",
    ATT_CAP_OUT_GYRO_BIAS: "gyro-bias",
    ATT_CAP_USES_QSF: "qsf",
    ATT_CAP_REALTIME_SAFE: "realtime",
    ATT_CAP_DETERMINISTIC: "deterministic",
    ATT_CAP_FRAME_NED: "ned",
    ATT_CAP_USES_DEVICE_ATTITUDE: "device-attitude",
}

# World frames.
ATT_FRAME_ENU = 0
ATT_FRAME_NED = 1

# Initialisation fields.
ATT_I_ATTITUDE = 1 << 0
ATT_I_GYRO_BIAS = 1 << 1
ATT_I_COVARIANCE = 1 << 2
ATT_I_MAG_REF = 1 << 3
ATT_I_GRAVITY = 1 << 4
ATT_I_TIME = 1 << 5

# Sample flags (atth_filter_push / push_n `flags`).
ATT_S_GYRO = 1 << 0
ATT_S_ACCEL = 1 << 1
ATT_S_MAG = 1 << 2
ATT_S_QSF_KNOWN = 1 << 4
ATT_S_QSF_ACC = 1 << 5
ATT_S_QSF_MAG = 1 << 6
# No new reading of that sensor since the previous sample: the input repeated (or extrapolated) an older one.
ATT_S_GYRO_HELD = 1 << 8
ATT_S_ACCEL_HELD = 1 << 9
ATT_S_MAG_HELD = 1 << 10

# Output status bits.
ATT_ST_CONVERGING = 1 << 0
ATT_ST_UNINITIALIZED = 1 << 1
ATT_ST_GYRO_SKIPPED = 1 << 2
ATT_ST_ACCEL_SKIPPED = 1 << 3
ATT_ST_MAG_SKIPPED = 1 << 4
ATT_ST_ACCEL_REJECTED = 1 << 5
ATT_ST_MAG_REJECTED = 1 << 6
ATT_ST_RECOVERED = 1 << 7
ATT_ST_REST = 1 << 8

# atth_filter_push_n time units.
ATTH_TIME_S = 0
ATTH_TIME_NS = 1

RESULT_NAMES = {v: k for k, v in list(globals().items())
                if (k.startswith("ATT_E_") or k.startswith("ATTH_E_") or k in ("ATT_OK", "ATT_W_SAMPLE_IGNORED"))
                and isinstance(v, int)}
