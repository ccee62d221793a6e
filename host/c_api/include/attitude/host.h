/* SPDX-License-Identifier: MIT */
/*
 * attitude/host.h: the C host API of attitude (libattitude_host). API version 2.
 *
 * A C program uses it to find and load filter plugins, list their filters and parameters, create a filter
 * instance, set its parameters by their YAML keys, feed it samples one at a time or as arrays, and read its
 * attitude, gyro bias, covariance and status. The plugins are the same files the `attitude` program runs;
 * everything goes through the plugin ABI of attitude/plugin.h, whose types (att_filter_desc,
 * att_param_desc) and constants (ATT_E_*, ATT_S_*, ATT_I_*, ATT_ST_*) this header reuses.
 *
 * Language: C99; no C++ type crosses this interface and no exception leaves it (every entry point catches
 * everything and turns it into a result code). Link with -lattitude_host (pkg-config: `attitude`; CMake:
 * find_package(attitude) and the target attitude::host).
 *
 * Conventions (those of the plugin ABI): quaternions Hamilton, scalar first (w, x, y, z), unit,
 * q_world_from_body (v_world = q (x) v_body (x) q*); world frame ENU unless ATT_FRAME_NED is asked at
 * atth_filter_create(); units rad/s, m/s^2 (specific force: +g on the up axis at rest), uT, s or ns.
 *
 * Results: every function returning atth_result returns ATT_OK (0) on success, a positive warning
 * (ATT_W_SAMPLE_IGNORED) when the call did its job with a remark, or a negative error: the plugin ABI's
 * ATT_E_* codes (passed through from the plugin, or raised by this library with the same meaning) and the
 * ATTH_E_* codes below. After a failed call, atth_last_error() gives the message on the calling thread.
 *
 * Ownership: every handle is created by one function and freed by its own (atth_open/atth_open_file ->
 * atth_close, atth_filter_create -> atth_filter_destroy). Strings and descriptors returned by this library
 * are owned by it (or by the plugin) and valid as stated per function; the caller never frees them. Arrays
 * passed in are read during the call only; arrays passed out are the caller's.
 *
 * Thread tags, given on every function (as in attitude/plugin.h):
 *   [any]   may be called from any thread, concurrently with any other call.
 *   [host]  reads an atth_host: may run concurrently with other [host] calls on the same host and with
 *           anything on other handles, but not with atth_close() of that host.
 *   [inst]  calls on ONE atth_filter must be serialized by the caller (one at a time; the thread may
 *           change between calls). Different filters may be used concurrently from different threads.
 *   [rec]   reads an atth_recording: may run concurrently with other [rec] calls on the same recording,
 *           but not with atth_recording_free() of it.
 */
#ifndef ATTITUDE_HOST_H
#define ATTITUDE_HOST_H

#include <attitude/plugin.h>
#include <stddef.h>
#include <stdint.h>

#if defined(_WIN32) || defined(__CYGWIN__)
#define ATTH_API
#else
#define ATTH_API __attribute__((visibility("default")))
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* Incremented for every additive revision of this header; functions are only ever added. */
#define ATTH_API_VERSION 2u

typedef int32_t atth_result;
/* Errors of the host library itself (the plugin ABI's ATT_E_* codes are used as well). */
enum {
  ATTH_E_NOT_FOUND = -100,  /* no such plugin file, filter id or parameter key */
  ATTH_E_LOAD = -101,       /* a plugin file could not be loaded, or the loader rejected what it returned */
  ATTH_E_NO_ESTIMATE = -102 /* the quantity asked for is not in the filter's last output (yet) */
};

/* Opaque handles. */
typedef struct atth_host atth_host;     /* a set of loaded plugin files and the filters they provide */
typedef struct atth_filter atth_filter; /* one filter instance with its last output */
typedef struct atth_recording atth_recording; /* a recording as the graphs read it, with its truth (v2) */

/* ---------------------------------------------------------------------------------------------------- */
/* The library.                                                                                          */

/* [any] ATTH_API_VERSION as compiled into the library (compare with the header's at run time). */
ATTH_API uint32_t atth_api_version(void);

/* [any] The project version, e.g. "0.1.0". Static string. */
ATTH_API const char *atth_version_string(void);

/* [any] The name of a result code, e.g. "ATT_E_OUT_OF_RANGE" or "ATTH_E_NOT_FOUND". Static string. */
ATTH_API const char *atth_result_name(atth_result result);

/* [any] The message of the last failed call on the calling thread (UTF-8, never NULL; "" when the last
 * call that returns a result succeeded). Every function that can fail sets it on failure and clears it on
 * success; the functions without a result (atth_close, getters returning a pointer or a count) set it when
 * they return NULL or 0 because of a bad argument. Owned by the library; valid until the next atth_ call on
 * this thread. Messages name the function, the filter, the parameter or the file concerned. */
ATTH_API const char *atth_last_error(void);

/* [any] The folder of installed plugins this library searches by default: <dir>/attitude/plugins beside
 * libattitude_host itself (found at run time, so an installed tree can be moved), "" if it cannot be
 * determined. Static string. */
ATTH_API const char *atth_default_plugin_dir(void);

/* ---------------------------------------------------------------------------------------------------- */
/* Finding plugins.                                                                                      */

/* [any] Scans for plugins (every *.so in each folder, sorted by name, not recursive) in this order, as the
 * `attitude` program does: the ':'-separated folders of `folders` (may be NULL or ""), then the folders of
 * the environment variable ATTITUDE_PLUGIN_PATH (':'-separated), then atth_default_plugin_dir(). Missing
 * folders are ignored. The first file that provides a filter id wins. A file the loader rejects does not
 * fail the call: it is listed by atth_problem(). On success *out is a new host (free it with
 * atth_close()); on failure *out is NULL. Errors: ATT_E_INVALID_ARG (out is NULL), ATT_E_NO_MEMORY. */
ATTH_API atth_result atth_open(const char *folders, atth_host **out);

/* [any] Loads the one plugin file `path` (no search). On success *out is a new host holding that file's
 * filters; on failure *out is NULL. Errors: ATT_E_INVALID_ARG (NULL argument), ATTH_E_LOAD (the file cannot
 * be loaded, has no entry symbol, negotiates no supported version or returns an invalid descriptor; the
 * message names the file and the field). */
ATTH_API atth_result atth_open_file(const char *path, atth_host **out);

/* Frees the host. NULL is accepted. Filters created from it stay valid (they keep their plugin loaded) and
 * are destroyed separately. Must not run concurrently with any other call on this host. */
ATTH_API void atth_close(atth_host *host);

/* [host] Number of loader problems (rejected files, duplicate filter ids) met while opening. */
ATTH_API uint32_t atth_problem_count(const atth_host *host);
/* [host] Problem `index` ("<file>: <field>: <what is wrong>"), or NULL past the end. Valid until
 * atth_close(host). */
ATTH_API const char *atth_problem(const atth_host *host, uint32_t index);

/* [host] Number of filters the host provides (0 for a NULL host). */
ATTH_API uint32_t atth_filter_count(const atth_host *host);

/* [host] The descriptor of filter `index` (0 .. atth_filter_count()-1), or NULL. Descriptors are the
 * plugin's (see att_filter_desc in attitude/plugin.h: id, name, version, capabilities, and the parameters
 * with their keys, types, units, ranges, defaults and enum labels). Valid until atth_close(host), and for as
 * long as any filter created from that plugin lives. */
ATTH_API const att_filter_desc *atth_filter_desc_at(const atth_host *host, uint32_t index);

/* [host] The plugin file that provides filter `index`, or NULL. Valid until atth_close(host). */
ATTH_API const char *atth_filter_file_at(const atth_host *host, uint32_t index);

/* [host] The descriptor of filter `filter_id`: its exact id, or the part after the id's last '.' when
 * exactly one filter's id ends that way ("complementary" for "org.example.complementary"). NULL if there
 * is none (atth_last_error() then suggests close ids). Lifetime as atth_filter_desc_at(). */
ATTH_API const att_filter_desc *atth_find_filter(const atth_host *host, const char *filter_id);

/* [any] The parameter of `desc` whose YAML key is `key`, or NULL. Points into `desc`. */
ATTH_API const att_param_desc *atth_find_param(const att_filter_desc *desc, const char *key);

/* ---------------------------------------------------------------------------------------------------- */
/* Filter instances.                                                                                     */

/* [host] Creates an instance of filter `filter_id` (found as by atth_find_filter()), with its parameters at
 * their defaults. world_frame: ATT_FRAME_ENU or ATT_FRAME_NED (if the filter declares ATT_CAP_FRAME_NED).
 * nominal_rate_hz: the expected sample rate, a hint some filters use to precompute coefficients; 0 if
 * unknown. On success *out is a new filter (free it with atth_filter_destroy()); on failure *out is NULL.
 * The filter may outlive the host. Errors: ATT_E_INVALID_ARG, ATTH_E_NOT_FOUND (no such filter),
 * ATT_E_UNSUPPORTED (world frame), or the plugin's error from its create(). */
ATTH_API atth_result atth_filter_create(atth_host *host, const char *filter_id, uint32_t world_frame,
                                        double nominal_rate_hz, atth_filter **out);

/* [inst] Frees the instance. NULL is accepted. */
ATTH_API void atth_filter_destroy(atth_filter *filter);

/* [inst] The instance's descriptor (as atth_filter_desc_at(); valid while the instance lives), or NULL. */
ATTH_API const att_filter_desc *atth_filter_desc(const atth_filter *filter);

/* [inst] Sets scalar parameter `key` (count 1) to `value`. Enumerations take the label's index, booleans 0
 * or 1. Parameters without ATT_PF_RUNTIME may only be set before the first atth_filter_init().
 * Errors: ATT_E_INVALID_ARG (NULL, or the parameter is a vector), ATTH_E_NOT_FOUND (unknown key),
 * ATT_E_OUT_OF_RANGE (outside [min, max], or not an integer for an integer/enum/bool; nothing changed),
 * ATT_E_BAD_STATE (a non-runtime parameter after atth_filter_init(), or a read-only one). */
ATTH_API atth_result atth_filter_set(atth_filter *filter, const char *key, double value);

/* [inst] Sets parameter `key` to values[0..count); count must be the parameter's count. Errors as
 * atth_filter_set(). */
ATTH_API atth_result atth_filter_set_values(atth_filter *filter, const char *key, const double *values, uint32_t count);

/* [inst] Sets parameter `key` from text as a graph file writes it: a number ("0.12", "1e-3"), an enum
 * label ("half"), "true"/"false" for booleans, and for vectors the numbers separated by commas, optionally
 * in brackets ("[0.01, 0, 0]"). Errors as atth_filter_set(); ATT_E_OUT_OF_RANGE also for text that is not
 * a value of the parameter's type (the message lists an enum's labels). */
ATTH_API atth_result atth_filter_set_text(atth_filter *filter, const char *key, const char *text);

/* [inst] Copies parameter `key`'s current value into values[0..count); `capacity` must be at least the
 * parameter's count (see its descriptor). *count (may be NULL) receives that count.
 * Errors: ATT_E_INVALID_ARG (NULL, capacity too small), ATTH_E_NOT_FOUND. */
ATTH_API atth_result atth_filter_get(atth_filter *filter, const char *key, double *values, uint32_t capacity,
                                     uint32_t *count);

/* What atth_filter_init() may be given. Fill it with atth_init_defaults() (which sets size and clears the
 * rest), then set the fields you have and their ATT_I_* bits in `valid`. */
typedef struct atth_init {
  uint32_t size;       /* sizeof(atth_init) as compiled by the caller */
  uint32_t valid;      /* ATT_I_ATTITUDE | ATT_I_GYRO_BIAS | ATT_I_COVARIANCE | ATT_I_MAG_REF | ATT_I_GRAVITY |
                          ATT_I_TIME: which fields below are meaningful */
  int64_t t_ns;        /* ATT_I_TIME: the time q0 refers to, ns on the samples' clock */
  double q0[4];        /* ATT_I_ATTITUDE: initial attitude (w, x, y, z), unit, q_world_from_body */
  double gyro_bias[3]; /* ATT_I_GYRO_BIAS: rad/s, body frame */
  double cov0[9];      /* ATT_I_COVARIANCE: attitude-error covariance, rad^2, row-major 3x3, world frame */
  double mag_ref[3];   /* ATT_I_MAG_REF: the expected magnetic field in the world frame, uT */
  double gravity;      /* ATT_I_GRAVITY: local gravity magnitude, m/s^2, > 0 */
} atth_init;

/* [any] Sets init->size = sizeof(atth_init) and every other field to zero (nothing flagged). */
ATTH_API void atth_init_defaults(atth_init *init);

/* [inst] (Re)starts the filter: clears its state and its last output, keeps its parameters. `init` may be
 * NULL: the filter then initialises itself from the first samples (most do so from the first accelerometer
 * and magnetometer reading). Must be called before the first sample, and may be called again to reset.
 * Errors: ATT_E_INVALID_ARG (bad init->size, unknown bits in valid, or a value the plugin refuses, such as
 * a non-unit q0 or gravity <= 0), or the plugin's error. */
ATTH_API atth_result atth_filter_init(atth_filter *filter, const atth_init *init);

/* [inst] Processes one sample at time t_ns (ns; strictly increasing per filter: ATT_E_TIME otherwise, and
 * the state is unchanged). gyro (rad/s), accel (m/s^2) and mag (uT) are 3-element body-frame vectors; a
 * NULL vector is absent from the sample. `flags` holds the quasi-static flags of the host's own detectors
 * if any (ATT_S_QSF_KNOWN | ATT_S_QSF_ACC | ATT_S_QSF_MAG; filters with ATT_CAP_USES_QSF honour them), and
 * optionally sensor bits (ATT_S_GYRO, ATT_S_ACCEL, ATT_S_MAG): when any sensor bit is set, exactly the
 * flagged vectors are used (each must be non-NULL); when none is set, every non-NULL vector is used.
 * A program that resamples its sensors onto a grid may also set ATT_S_GYRO_HELD, ATT_S_ACCEL_HELD or
 * ATT_S_MAG_HELD for a vector that is an older reading repeated (no new one since the previous push); each
 * needs its vector in the sample (ATT_E_INVALID_ARG otherwise).
 * Returns ATT_OK, ATT_W_SAMPLE_IGNORED (nothing in the sample was usable), or an error: ATT_E_BAD_STATE
 * before atth_filter_init(), ATT_E_INVALID_ARG (bad flags), ATT_E_TIME, or the plugin's (ATT_E_NUMERIC:
 * the filter reset itself). The output is then read with the getters below. */
ATTH_API atth_result atth_filter_push(atth_filter *filter, int64_t t_ns, const double *gyro, const double *accel,
                                      const double *mag, uint32_t flags);

/* [inst] As atth_filter_push() with the time in seconds (converted to the nearest ns; finite, |t| < 9.2e9). */
ATTH_API atth_result atth_filter_push_s(atth_filter *filter, double t_s, const double *gyro, const double *accel,
                                        const double *mag, uint32_t flags);

/* Time unit of atth_filter_push_n()'s t array. */
enum { ATTH_TIME_S = 0, ATTH_TIME_NS = 1 };

/* [inst] Processes n samples in order, exactly as n atth_filter_push() calls would (but through the
 * plugin's batch entry, which costs less per sample). t[n]: times in seconds (ATTH_TIME_S) or nanoseconds
 * (ATTH_TIME_NS, integer values; exact up to 2^53 ns, about 104 days). gyro, accel, mag: n x 3 row-major
 * arrays (sample i at [3i .. 3i+2]) or NULL when the sensor is absent. flags: n words or NULL, each as the
 * `flags` of atth_filter_push() for its sample (NULL: every non-NULL array is used for every sample).
 * Outputs, each optional (NULL): q_out[4n] the attitude after each sample (w, x, y, z; NaN where the filter
 * has none yet), status_out[n] its ATT_ST_* bits. *processed (may be NULL) = the number of samples done;
 * the call stops at the first error, which it returns (the samples before it were processed, and the last
 * output is theirs). Returns ATT_OK or an error as atth_filter_push() (warnings are only in status_out). */
ATTH_API atth_result atth_filter_push_n(atth_filter *filter, uint32_t n, const double *t, uint32_t time_unit,
                                        const double *gyro, const double *accel, const double *mag,
                                        const uint32_t *flags, double *q_out, uint32_t *status_out,
                                        uint32_t *processed);

/* [inst] The attitude after the last processed sample, q[4] = (w, x, y, z), unit, q_world_from_body.
 * ATTH_E_NO_ESTIMATE if the filter has none (no sample yet, or still waiting for the data it initialises
 * from: see ATT_ST_UNINITIALIZED in the status). */
ATTH_API atth_result atth_filter_attitude(const atth_filter *filter, double q[4]);

/* [inst] The gyro bias estimate after the last sample, b[3] in rad/s, body frame. ATTH_E_NO_ESTIMATE if
 * the filter did not output one (filters without ATT_CAP_OUT_GYRO_BIAS, or with the bias estimation off). */
ATTH_API atth_result atth_filter_gyro_bias(const atth_filter *filter, double b[3]);

/* [inst] The attitude-error covariance after the last sample, cov[9] in rad^2, row-major 3x3, of the small
 * world-frame rotation vector e with q_true = exp(e/2) (x) q. ATTH_E_NO_ESTIMATE if the filter did not
 * output one (filters without ATT_CAP_OUT_COVARIANCE). */
ATTH_API atth_result atth_filter_covariance(const atth_filter *filter, double cov[9]);

/* [inst] The ATT_ST_* status bits of the last output (skipped or rejected sensors, uninitialised,
 * converging, recovered, rest) and its time in ns (either pointer may be NULL). ATTH_E_NO_ESTIMATE before
 * the first sample after atth_filter_init(). */
ATTH_API atth_result atth_filter_status(const atth_filter *filter, uint32_t *status, int64_t *t_ns);

/* ---------------------------------------------------------------------------------------------------- */
/* Recordings, scores and graphs (API version 2): the data as the `attitude` program reads it, scored     */
/* with its metrics.                                                                                      */

/* [any] Reads a BROAD trial (`path`: a .mat file of the benchmark, or a .csv with its .meta.json), as a graph
 * input of type broad does: samples on the trial's clock, the optical ground truth per sample, the
 * movement phases as the scored samples. On success *out is a new recording (free it with
 * atth_recording_free()); on failure *out is NULL. Errors: ATT_E_INVALID_ARG (NULL argument),
 * ATTH_E_NOT_FOUND (no such file), ATTH_E_LOAD (the file is not a valid trial: the message names the file
 * and the field). */
ATTH_API atth_result atth_recording_read_broad(const char *path, atth_recording **out);

/* [any] Builds one recording of the smartphone benchmark as a graph input of type tyrex does with its
 * defaults: `root` the dataset folder (manifest.csv, android/, ios/, qualisys/), `wmm` the folder of the
 * World Magnetic Model .COF files, `name` the recording (as in the manifest), rate_hz the grid (100 in the
 * benchmark; > 0). The sensors are calibrated with the benchmark's own calibration recordings, resampled
 * on the grid and aligned with the motion-capture truth, which is expressed in the filters' world frame
 * through atth_recording_output_rotation(). *out as atth_recording_read_broad(). Errors: ATT_E_INVALID_ARG,
 * ATTH_E_NOT_FOUND (no such recording under root: the message lists how many there are), ATTH_E_LOAD (a
 * file that cannot be read, named in the message). */
ATTH_API atth_result atth_recording_read_tyrex(const char *root, const char *wmm, const char *name, double rate_hz,
                                               atth_recording **out);

/* [any] Frees a recording (NULL is ignored). */
ATTH_API void atth_recording_free(atth_recording *recording);

/* [rec] The number of samples (0 and the message set if recording is NULL). */
ATTH_API uint64_t atth_recording_size(const atth_recording *recording);

/* [rec] The recording's name and its nominal rate in Hz (0 if irregular). The string is owned by the
 * recording. NULL / 0 if recording is NULL. */
ATTH_API const char *atth_recording_name(const atth_recording *recording);
ATTH_API double atth_recording_rate_hz(const atth_recording *recording);

/* [rec] Its properties (dataset, license, citation, motion, device, ...): their number, and the i-th key
 * and value (sorted by key; strings owned by the recording). ATTH_E_NOT_FOUND for i out of range. */
ATTH_API uint32_t atth_recording_info_count(const atth_recording *recording);
ATTH_API atth_result atth_recording_info_at(const atth_recording *recording, uint32_t i, const char **key,
                                            const char **value);

/* [rec] Copies the samples out, each array optional (NULL) and the caller's, n = atth_recording_size():
 * t_ns[n] (ns), gyro[3n] (rad/s), accel[3n] (m/s^2), mag[3n] (uT), row-major, NaN where the sample lacks
 * the sensor; flags[n] the ATT_S_* bits of each sample (which sensors it holds, and the quasi-static flags
 * of the input's detectors); truth[4n] the ground truth q_world_from_body (w, x, y, z) in the truth's world
 * frame, NaN where unknown; scored[n] 1 for the samples the metrics score, else 0. Errors:
 * ATT_E_INVALID_ARG (recording is NULL). */
ATTH_API atth_result atth_recording_copy(const atth_recording *recording, int64_t *t_ns, double *gyro, double *accel,
                                         double *mag, uint32_t *flags, double *truth, uint8_t *scored);

/* [rec] The rotation q[4] applied on the left of every estimate before it is compared with the truth (the
 * filters' world frame -> the truth's, e.g. magnetic -> true north); identity for BROAD. And the reference
 * vectors the program gives filters at initialisation when the recording has them (mag_ref[3] uT and
 * *gravity m/s^2 in the filters' world frame; ATTH_E_NO_ESTIMATE if it has none). */
ATTH_API atth_result atth_recording_output_rotation(const atth_recording *recording, double q[4]);
ATTH_API atth_result atth_recording_reference(const atth_recording *recording, double mag_ref[3], double *gravity);

/* [any] The metrics the program scores with: their number, and the i-th id (e.g. "total_rmse",
 * "heading_rmse"; static strings) and its unit ("deg"); both NULL for i out of range. */
ATTH_API uint32_t atth_metric_count(void);
ATTH_API const char *atth_metric_id(uint32_t i);
ATTH_API const char *atth_metric_unit(uint32_t i);

/* [rec] Scores estimates against the recording's truth exactly as a graph's metrics sink does: q_est[4n]
 * (w, x, y, z, q_world_from_body in the filters' world frame, n = atth_recording_size(); a NaN row is not
 * scored) is rotated by atth_recording_output_rotation() and compared with the truth over the scored
 * samples. remove_offset != 0 first removes the estimates' mean earth-frame error (the metrics sink's
 * remove_offset). values[capacity] receives the metrics in atth_metric_id() order (capacity may exceed
 * atth_metric_count(); the rest is untouched); NaN where a metric has nothing to score. *scored (may be
 * NULL) = the number of samples scored (0: every value is NaN). Errors: ATT_E_INVALID_ARG (NULL argument,
 * n different from the recording's size, capacity < atth_metric_count()). */
ATTH_API atth_result atth_recording_score(const atth_recording *recording, const double *q_est, uint64_t n,
                                          int remove_offset, double *values, uint32_t capacity, uint64_t *scored);

/* [any] Runs a graph file as `attitude run GRAPH -o output_dir -j threads` does (output_dir NULL or "":
 * results/<experiment> under the working folder; threads 0: the graph's): plugins from the graph's
 * plugin_paths, ATTITUDE_PLUGIN_PATH and atth_default_plugin_dir(); the output folder checked before any
 * job; every output file written. *run_json (may be NULL) receives the run's run.json text (the jobs, their
 * scores, the files written: read the tables from them), allocated by the library: free it with
 * atth_free(). Errors: ATT_E_INVALID_ARG (a graph that does not parse or resolve, or an output folder that
 * cannot be written: the message holds every problem, one a line; nothing ran), ATT_E_INTERNAL (the run
 * had failures: a recording that could not be read, a job that failed; *run_json is still set and every
 * other job ran; the message lists the problems). Prints nothing. */
ATTH_API atth_result atth_run_graph(const char *graph_path, const char *output_dir, uint32_t threads, char **run_json);

/* [any] Frees a string this library allocated for the caller (atth_run_graph()'s run_json); NULL is ignored. */
ATTH_API void atth_free(void *p);

#ifdef __cplusplus
}
#endif
#endif /* ATTITUDE_HOST_H */
