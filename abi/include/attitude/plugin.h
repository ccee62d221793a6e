/* SPDX-License-Identifier: MIT */
/*
 * attitude/plugin.h: the C ABI between the attitude host and filter plugins.
 * Interface version 1.
 *
 * A plugin is a shared library that exports exactly one symbol, the entry function
 * `attitude_negotiate` (ATT_ENTRY_SYMBOL). Everything else is reached through the tables it returns.
 *
 * Language: C99, no C++. Every struct field is a fixed-width integer, a double or a pointer; enums only
 * name constants; there is no bool, long, bit-field or implicit padding, so the layout is the same for
 * every C and C++ compiler on a platform (see tests/abi/layout_v1.c for the frozen offsets).
 *
 * Conventions (part of the ABI; changing one is a break):
 *   - Quaternions are Hamilton, scalar first (w, x, y, z), unit, and rotate body (sensor) vectors into the
 *     world frame: v_world = q (x) v_body (x) q*. They are "q_world_from_body".
 *   - World frame ENU (x East, y North, z Up) unless ATT_FRAME_NED was asked at create() and the filter
 *     declares ATT_CAP_FRAME_NED.
 *   - Units: time in int64 nanoseconds on the host's clock; angular rate rad/s; acceleration m/s^2 as
 *     specific force (an accelerometer at rest reads +g on the up axis); magnetic field uT; angles rad;
 *     covariances rad^2.
 *
 * Thread tags, given on every function:
 *   [any]   may be called from any thread, concurrently with any other [any] or [inst] call.
 *   [inst]  calls on ONE instance are serialized by the host; the OS thread may change between calls and
 *           each call happens-before the next one on that instance. Different instances may be used
 *           concurrently, so a plugin keeps no unsynchronized mutable global state.
 *   [excl]  nothing else in this library runs meanwhile.
 *
 * Ownership: whoever allocates, frees. No allocation changes owner across this boundary. Pointers inside
 * call arguments are valid only for the duration of the call unless stated otherwise. No C++ exception,
 * longjmp or signal may cross the boundary.
 *
 * Growth rule (size-tolerant, append-only): every per-call struct starts with att_header whose `size` is
 * sizeof() as compiled by the WRITER; a reader touches only fields wholly inside `size`. Function tables
 * carry a `size` too; a slot outside it, or NULL, means "not supported". New fields and slots are only ever
 * appended; nothing is reordered, removed or reused. Optional features are extensions named by string ids
 * "attitude.<name>/<revision>" (third parties: "<reverse-dns>.<name>/<revision>").
 */
#ifndef ATTITUDE_PLUGIN_H
#define ATTITUDE_PLUGIN_H

#include <stddef.h>
#include <stdint.h>

#if defined(_WIN32) || defined(__CYGWIN__)
#define ATT_EXPORT __declspec(dllexport)
#define ATT_CALL __cdecl
#else
#define ATT_EXPORT __attribute__((visibility("default")))
#define ATT_CALL
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* The interface version the host and the plugin negotiate (attitude_negotiate). Incremented when a struct
 * or a function table of this header grows (fields or slots appended); never reused. */
#define ATT_INTERFACE_VERSION 1u
/* The revision of this header within its interface version. Incremented for an addition that changes no
 * layout and needs no negotiation (a capability bit, a sample flag, a result code), so that code can
 * require it at compile time: #if ATT_HEADER_REVISION >= 2. Never reused.
 *   1: the interface version 1 release (that header does not define ATT_HEADER_REVISION).
 *   2: ATT_CAP_NON_CAUSAL.
 *   3: ATT_S_GYRO_HELD, ATT_S_ACCEL_HELD, ATT_S_MAG_HELD. */
#define ATT_HEADER_REVISION 3u
/* The only symbol a plugin exports (an att_negotiate_fn). */
#define ATT_ENTRY_SYMBOL "attitude_negotiate"

/* ---------------------------------------------------------------------------------------------------- */
/* Results: negative = error, 0 = success, positive = warning (the call did its job, with a remark).     */
typedef int32_t att_result;
enum {
  ATT_OK = 0,
  ATT_W_SAMPLE_IGNORED = 1, /* accepted, but nothing in it was usable (no valid sensor the filter uses) */
  ATT_E_INVALID_ARG = -1,   /* NULL pointer, wrong struct type, size below the minimum, wrong count */
  ATT_E_UNSUPPORTED = -2,   /* unknown filter id, parameter id, extension, version or world frame */
  ATT_E_BAD_STATE = -3,     /* e.g. update() before initialize(), non-runtime parameter after it */
  ATT_E_OUT_OF_RANGE = -4,  /* a parameter value outside [min, max] or not of the parameter's type */
  ATT_E_NUMERIC = -5,       /* NaN/Inf or divergence inside the filter; the filter state was reset */
  ATT_E_NO_MEMORY = -6,
  ATT_E_INTERNAL = -7,      /* plugin bug, e.g. an exception caught at the boundary */
  ATT_E_TIME = -8           /* a sample's t_ns is not after the previous sample's */
};

/* att_header.type tags, never reused. */
enum {
  ATT_T_NEGOTIATE_IN = 1,
  ATT_T_NEGOTIATE_OUT = 2,
  ATT_T_CREATE_INFO = 3,
  ATT_T_INIT_INFO = 4,
  ATT_T_SAMPLE = 5,
  ATT_T_OUTPUT = 6
};

/* First member of every per-call struct. type = ATT_T_*; size = sizeof(struct) as compiled by the writer
 * (for in/out structs: by the caller, and the callee writes only inside it); next = NULL or a chain of
 * extension structs, each starting with att_header; readers skip types they do not know. */
typedef struct att_header {
  uint32_t type;
  uint32_t size;
  const void *next;
} att_header;

typedef struct att_vec3 {
  double x, y, z;
} att_vec3;

/* Hamilton, scalar first, unit norm, q_world_from_body. */
typedef struct att_quat {
  double w, x, y, z;
} att_quat;

/* ---------------------------------------------------------------------------------------------------- */
/* Host services, offered to the plugin at negotiation. Owned by the host, valid until deinit() returns. */
enum { ATT_LOG_DEBUG = 0, ATT_LOG_INFO = 1, ATT_LOG_WARN = 2, ATT_LOG_ERROR = 3 };
typedef struct att_host_api {
  uint32_t size; /* sizeof(att_host_api) as compiled by the host */
  uint32_t reserved0;
  void *host_data; /* opaque, passed back to every callback */
  /* [any] Log a UTF-8 message (copied by the host before returning). May be NULL: then do not log. */
  void(ATT_CALL *log)(void *host_data, int32_t level, const char *utf8_message);
} att_host_api;

/* ---------------------------------------------------------------------------------------------------- */
/* Parameters: typed, ranged, unit-tagged; values always travel as double[count].                       */
enum {
  ATT_PARAM_F64 = 1,  /* real number */
  ATT_PARAM_I64 = 2,  /* integer, exact within +-2^53 */
  ATT_PARAM_BOOL = 3, /* 0.0 or 1.0; min 0, max 1 */
  ATT_PARAM_ENUM = 4  /* index into enum_labels; min 0, max = label count - 1 */
};
enum {
  ATT_PF_RUNTIME = 1u << 0, /* may be set after initialize() */
  ATT_PF_READONLY = 1u << 1 /* diagnostic value, get only */
};
typedef struct att_param_desc {
  uint32_t id;                    /* stable; never reused for another meaning */
  uint32_t type;                  /* ATT_PARAM_* */
  uint32_t flags;                 /* ATT_PF_* */
  uint32_t count;                 /* 1 = scalar, N = vector of N elements (>= 1) */
  const char *key;                /* stable YAML key, [a-z][a-z0-9_]*, e.g. "beta" */
  const char *unit;               /* SI unit symbol ("rad/s", "s", "uT", "m/s^2", "rad"), "" if none */
  const char *description;        /* one line, UTF-8 */
  double min_value, max_value;    /* inclusive bounds for every element; finite; min <= max */
  const double *default_value;    /* [count], each inside [min_value, max_value] */
  const char *const *enum_labels; /* ENUM: NULL-terminated labels ([a-z0-9_-]+); other types: NULL */
} att_param_desc;

/* Capability bits of a filter (att_filter_desc.capabilities); 64 available, never reused. */
#define ATT_CAP(bit) ((uint64_t)1 << (bit))
#define ATT_CAP_USES_GYRO ATT_CAP(0)
#define ATT_CAP_USES_ACCEL ATT_CAP(1)
#define ATT_CAP_USES_MAG ATT_CAP(2)
#define ATT_CAP_OUT_COVARIANCE ATT_CAP(3)
#define ATT_CAP_OUT_GYRO_BIAS ATT_CAP(4)
#define ATT_CAP_USES_QSF ATT_CAP(5)         /* honours ATT_S_QSF_* flags set by the host's detectors */
#define ATT_CAP_REALTIME_SAFE ATT_CAP(6)    /* update()/update_batch(): no allocation, lock or I/O */
#define ATT_CAP_DETERMINISTIC ATT_CAP(7)    /* same inputs give bitwise the same outputs */
#define ATT_CAP_FRAME_NED ATT_CAP(8)        /* accepts ATT_FRAME_NED (ENU is always accepted) */
#define ATT_CAP_USES_DEVICE_ATTITUDE ATT_CAP(9) /* reads att_sample.device_q (e.g. the OS attitude) */
/* Not causal (e.g. a smoother): an output may depend on later samples of the same update_batch() call
 * (update() is a one-sample batch). The host hands such a filter the whole recording in one update_batch()
 * call, never runs it inside a per-sample wrapper such as its magnetometer gate, and scores it apart from
 * the causal filters. Header revision 2: a bit, not a layout change, so ATT_INTERFACE_VERSION stays; a
 * host that does not know the bit still runs the filter correctly through the v1 calls, each batch
 * smoothed on its own. */
#define ATT_CAP_NON_CAUSAL ATT_CAP(10)

/* Static description of one filter. Owned by the plugin, valid until deinit() returns. */
typedef struct att_filter_desc {
  uint32_t size;        /* sizeof(att_filter_desc) as compiled by the plugin */
  uint32_t param_count; /* number of entries in params */
  const char *id;       /* stable identity, [a-z0-9][a-z0-9._-]*, e.g. "madgwick" or "org.lab.myfilter" */
  const char *name;     /* human-readable, e.g. "Madgwick gradient descent" */
  const char *version;  /* semantic version of the implementation, e.g. "1.2.0" */
  const char *vendor;
  const char *description; /* one paragraph, UTF-8; cite the paper here */
  uint64_t capabilities;   /* ATT_CAP_* */
  const att_param_desc *params; /* [param_count]; keys and ids unique within the filter */
} att_filter_desc;

/* ---------------------------------------------------------------------------------------------------- */
/* Per-call structs.                                                                                     */
enum { ATT_FRAME_ENU = 0, ATT_FRAME_NED = 1 };

typedef struct att_create_info {
  att_header hdr;         /* ATT_T_CREATE_INFO */
  uint32_t world_frame;   /* ATT_FRAME_* */
  uint32_t reserved0;     /* 0 */
  double nominal_rate_hz; /* hint for filters that precompute coefficients; 0 = unknown */
} att_create_info;

/* Which att_init_info fields are meaningful. */
enum {
  ATT_I_ATTITUDE = 1u << 0,   /* q0: start from this attitude; else self-initialise from the data */
  ATT_I_GYRO_BIAS = 1u << 1,  /* gyro_bias0 */
  ATT_I_COVARIANCE = 1u << 2, /* cov0 */
  ATT_I_MAG_REF = 1u << 3,    /* mag_ref: the expected field, world frame; else taken from the data */
  ATT_I_GRAVITY = 1u << 4,    /* gravity: local gravity magnitude; else taken from the data */
  ATT_I_TIME = 1u << 5        /* t_ns: the time q0 refers to; else the first sample starts the clock */
};
typedef struct att_init_info {
  att_header hdr;      /* ATT_T_INIT_INFO */
  uint32_t valid;      /* ATT_I_* */
  uint32_t reserved0;  /* 0 */
  int64_t t_ns;        /* ns, host clock */
  att_quat q0;         /* q_world_from_body */
  att_vec3 gyro_bias0; /* rad/s, body frame */
  double cov0[9];      /* attitude-error covariance, rad^2, row-major 3x3 (world frame, see att_output.cov) */
  att_vec3 mag_ref;    /* uT, world frame */
  double gravity;      /* m/s^2, > 0 */
} att_init_info;

/* Which att_sample fields are meaningful (a field without its bit holds garbage). */
enum {
  ATT_S_GYRO = 1u << 0,
  ATT_S_ACCEL = 1u << 1,
  ATT_S_MAG = 1u << 2,
  ATT_S_DEVICE_ATTITUDE = 1u << 3, /* device_q: an attitude the device itself reported (e.g. the OS's) */
  ATT_S_QSF_KNOWN = 1u << 4,       /* the host ran quasi-static detectors: the next two bits are meaningful */
  ATT_S_QSF_ACC = 1u << 5,         /* accelerometer quasi-static: no external acceleration detected */
  ATT_S_QSF_MAG = 1u << 6,         /* magnetic field quasi-static: no disturbance detected */
  /* Revision 3. The sensor's field is valid, but no new reading of that sensor arrived since the previous
   * sample of this instance: the host resampled the sensor onto a uniform grid and repeated (or, for the
   * magnetometer, extrapolated) an older reading across a gap. A host that does not resample never sets
   * them; a filter that ignores them treats the value as a new measurement (the behaviour before revision 3).
   * A filter may count how long a sensor has been held (the sum of the samples' steps) and stop trusting it. */
  ATT_S_GYRO_HELD = 1u << 8,
  ATT_S_ACCEL_HELD = 1u << 9,
  ATT_S_MAG_HELD = 1u << 10
};
typedef struct att_sample {
  att_header hdr;    /* ATT_T_SAMPLE */
  int64_t t_ns;      /* ns, host clock; strictly increasing per instance */
  uint32_t valid;    /* ATT_S_* */
  uint32_t reserved0;
  att_vec3 gyro;     /* rad/s, body frame */
  att_vec3 accel;    /* m/s^2 specific force, body frame */
  att_vec3 mag;      /* uT, body frame */
  att_quat device_q; /* q_world_from_body as the device reported it, in the same world frame as the
                      * filters' (the host converts the device's own convention before) */
} att_sample;

enum { ATT_O_ATTITUDE = 1u << 0, ATT_O_COVARIANCE = 1u << 1, ATT_O_GYRO_BIAS = 1u << 2 };
/* Status bits of one output (diagnostics, set by the plugin). */
enum {
  ATT_ST_CONVERGING = 1u << 0,     /* initialised, still converging */
  ATT_ST_UNINITIALIZED = 1u << 1,  /* no attitude yet (waiting for the data it initialises from) */
  ATT_ST_GYRO_SKIPPED = 1u << 2,   /* gyro absent, non-finite: no propagation this sample */
  ATT_ST_ACCEL_SKIPPED = 1u << 3,  /* accel absent, zero-norm or non-finite: its correction skipped */
  ATT_ST_MAG_SKIPPED = 1u << 4,    /* mag absent, zero-norm or non-finite: its correction skipped */
  ATT_ST_ACCEL_REJECTED = 1u << 5, /* accel valid but gated out by the filter (external acceleration) */
  ATT_ST_MAG_REJECTED = 1u << 6,   /* mag valid but gated out by the filter (magnetic disturbance) */
  ATT_ST_RECOVERED = 1u << 7,      /* the state went non-finite and was re-initialised */
  ATT_ST_REST = 1u << 8            /* the filter detects the device at rest */
};
typedef struct att_output {
  att_header hdr;      /* ATT_T_OUTPUT; size set by the host, the plugin writes only inside it */
  int64_t t_ns;        /* the sample's time */
  uint32_t valid;      /* ATT_O_*: which fields below were written */
  uint32_t status;     /* ATT_ST_* */
  att_quat q;          /* q_world_from_body, unit, finite */
  double cov[9];       /* attitude-error covariance, rad^2, row-major 3x3, of the small world-frame rotation
                        * vector e with q_true = exp(e / 2) (x) q (e_z: the heading error) */
  att_vec3 gyro_bias;  /* rad/s, body frame */
} att_output;

/* ---------------------------------------------------------------------------------------------------- */
/* A filter instance: allocated, owned and freed by the plugin (destroy()).                              */
typedef struct att_filter att_filter;
struct att_filter {
  uint32_t size; /* sizeof(att_filter) as compiled by the plugin; slots past it are absent */
  uint32_t reserved0;
  const att_filter_desc *desc; /* the descriptor this instance was created from */
  void *plugin_data;           /* the plugin's; the host never touches it */

  /* [inst] Free the instance. `self` is invalid afterwards. */
  void(ATT_CALL *destroy)(att_filter *self);

  /* [inst] Set parameter `id` to values[0..count). count must equal the descriptor's count; each value
   * must lie in [min, max] and fit the type (ATT_E_OUT_OF_RANGE otherwise, nothing changed). A parameter
   * without ATT_PF_RUNTIME may only be set before the first initialize() (ATT_E_BAD_STATE after). */
  att_result(ATT_CALL *set_param)(att_filter *self, uint32_t id, const double *values, uint32_t count);

  /* [inst] Copy parameter `id`'s current value into values[0..count). */
  att_result(ATT_CALL *get_param)(att_filter *self, uint32_t id, double *values, uint32_t count);

  /* [inst] (Re)start the filter: clears its state and keeps the parameters. May be called any number of
   * times. `init` is owned by the host; only fields flagged in init->valid are read. Without
   * ATT_I_ATTITUDE the filter initialises itself from the first samples and reports
   * ATT_ST_UNINITIALIZED / ATT_ST_CONVERGING meanwhile. */
  att_result(ATT_CALL *initialize)(att_filter *self, const att_init_info *init);

  /* [inst] Process one sample and write the estimate after it into *out (owned by the host; the plugin
   * writes only inside out->hdr.size). Samples must come with strictly increasing t_ns (ATT_E_TIME
   * otherwise, state unchanged); the time step is taken from consecutive t_ns. A sample may carry any
   * subset of sensors; unusable vectors are skipped and reported in out->status. After any return >= 0,
   * out->q (if ATT_O_ATTITUDE) is finite and unit. */
  att_result(ATT_CALL *update)(att_filter *self, const att_sample *sample, att_output *out);

  /* [inst] Process samples[0..count) in order, as `count` update() calls would, writing one output per
   * sample. Sample i is at (const char *)samples + i * sample_stride, output i at
   * (char *)outputs + i * output_stride (strides in bytes, at least each struct's hdr.size). outputs may
   * be NULL: then only the state advances. Per-sample warnings go to the outputs' status; the call stops
   * at the first error, which it returns, with *processed (may be NULL) = the number of samples done. */
  att_result(ATT_CALL *update_batch)(att_filter *self, const att_sample *samples, uint32_t count,
                                     uint32_t sample_stride, att_output *outputs, uint32_t output_stride,
                                     uint32_t *processed);

  /* [inst] The message of the last failed call on this instance, UTF-8, never NULL ("" if none).
   * Owned by the plugin, valid until the next call on this instance. */
  const char *(ATT_CALL *last_error)(att_filter *self);

  /* [inst] An extension table by id (e.g. ATT_EXT_STATE), or NULL if unsupported. Owned by the plugin,
   * valid until destroy(). */
  const void *(ATT_CALL *get_extension)(att_filter *self, const char *extension_id);
};

/* The library table: static, owned by the plugin, valid until deinit() returns. */
typedef struct att_library {
  uint32_t size;         /* sizeof(att_library) as compiled by the plugin */
  uint32_t filter_count; /* filters are get_filter(0 .. filter_count-1); identity is the id, not the index */

  /* [any] The descriptor at `index`, or NULL when index >= filter_count. */
  const att_filter_desc *(ATT_CALL *get_filter)(uint32_t index);

  /* [any] Create an instance of filter `filter_id` (exact id) into *out (set to NULL on failure).
   * `info` may be NULL (ENU, unknown rate). On failure, a NUL-terminated message is written into
   * error[0..error_capacity) (truncated; the buffer is the caller's; may be NULL when capacity is 0). */
  att_result(ATT_CALL *create)(const char *filter_id, const att_create_info *info, att_filter **out,
                               char *error, uint32_t error_capacity);

  /* [any] A library-level extension table, or NULL. */
  const void *(ATT_CALL *get_extension)(const char *extension_id);

  /* [excl] Called once after the last instance was destroyed. The plugin must tolerate a later
   * negotiate -> ... -> deinit cycle in the same process. */
  void(ATT_CALL *deinit)(void);
} att_library;

typedef struct att_negotiate_in {
  att_header hdr;              /* ATT_T_NEGOTIATE_IN */
  uint32_t min_version;        /* the host supports interface versions [min_version, max_version] */
  uint32_t max_version;
  const att_host_api *host;    /* may be NULL; valid until deinit() returns */
  const char *plugin_path;     /* UTF-8 path of the library file; valid during the call only */
} att_negotiate_in;

typedef struct att_negotiate_out {
  att_header hdr;              /* ATT_T_NEGOTIATE_OUT; size set by the host */
  uint32_t version;            /* chosen by the plugin: the highest version both support */
  uint32_t reserved0;
  const att_library *library;  /* static; valid until deinit() returns */
} att_negotiate_out;

/* [excl] The entry function: the first call after loading the library. The plugin chooses a version in
 * [in->min_version, in->max_version] that it implements and fills *out, or returns ATT_E_UNSUPPORTED when
 * there is none. Must be cheap (no I/O), and idempotent across negotiate/deinit cycles. */
typedef att_result(ATT_CALL *att_negotiate_fn)(const att_negotiate_in *in, att_negotiate_out *out);
/* Defined by every plugin (the C++ SDK's ATTITUDE_PLUGIN_LIBRARY macro defines it for C++ plugins). */
ATT_EXPORT att_result ATT_CALL attitude_negotiate(const att_negotiate_in *in, att_negotiate_out *out);

/* ---------------------------------------------------------------------------------------------------- */
/* Extension "attitude.state/1": save and restore the complete filter state (not the parameters), e.g.
 * for the host's replay of a past window. Obtained with att_filter.get_extension(ATT_EXT_STATE).        */
#define ATT_EXT_STATE "attitude.state/1"
typedef struct att_ext_state {
  uint32_t size; /* sizeof(att_ext_state) as compiled by the plugin */
  uint32_t reserved0;
  /* [inst] Bytes needed by save() for this instance; constant between initialize() calls. */
  uint64_t(ATT_CALL *state_size)(att_filter *self);
  /* [inst] Copy the state into buffer[0..capacity) (host-owned); *written = bytes used. */
  att_result(ATT_CALL *save)(att_filter *self, void *buffer, uint64_t capacity, uint64_t *written);
  /* [inst] Restore a state saved from an instance of the same filter with the same parameters. */
  att_result(ATT_CALL *load)(att_filter *self, const void *buffer, uint64_t size);
} att_ext_state;

#ifdef __cplusplus
}
#endif
#endif /* ATTITUDE_PLUGIN_H */
