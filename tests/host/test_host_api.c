/*
 * Unit tests of the C host API (attitude/host.h), compiled as C99 with -Wall -Wextra -Wpedantic -Werror.
 *
 * usage: host_api_tests TEST PLUGIN_DIR TEST_PLUGIN_DIR
 *   PLUGIN_DIR       the build tree's plugin folder (madgwick.so, gyro.so, ekf.so, ...)
 *   TEST_PLUGIN_DIR  the test plugins (sdk_probe.so and the misbehaving ones of tests/plugins)
 *
 * Each test is one CTest case. Reference values come from the math of the filters used:
 *   - test.sdk-probe integrates the gyro to first order from identity: each step multiplies by
 *     normalize(1, w dt/2), a rotation by 2 atan(|w| dt / 2) about w; the first sample after init has dt = 0.
 *   - gyro integrates exactly, q <- q (x) exp((w - b) dt / 2): a constant rate about z turns the yaw by
 *     (w - b) dt per step, to rounding.
 */
#define _XOPEN_SOURCE 700 /* realpath, setenv, pthreads */
#include <attitude/host.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int g_failures = 0;
static const char *g_plugin_dir = "";
static const char *g_test_plugin_dir = "";

#define CHECK(cond)                                                                                      \
  do {                                                                                                   \
    if (!(cond)) {                                                                                       \
      fprintf(stderr, "%s:%d: CHECK(%s) failed; atth_last_error(): \"%s\"\n", __FILE__, __LINE__, #cond, \
              atth_last_error());                                                                        \
      ++g_failures;                                                                                      \
    }                                                                                                    \
  } while (0)

/* The call returns `code`; on an error code, the thread's message must contain `text` (if not NULL). */
#define CHECK_RC(call, code, text)                                                                                \
  do {                                                                                                            \
    const atth_result rc_ = (call), code_ = (code);                                                               \
    if (rc_ != code_) {                                                                                           \
      fprintf(stderr, "%s:%d: %s returned %s (%d), expected %s; atth_last_error(): \"%s\"\n", __FILE__, __LINE__, \
              #call, atth_result_name(rc_), (int)rc_, atth_result_name(code_), atth_last_error());                \
      ++g_failures;                                                                                               \
    } else if ((text) != NULL && strstr(atth_last_error(), (text) ? (text) : "") == NULL) {                       \
      fprintf(stderr, "%s:%d: %s: message \"%s\" does not contain \"%s\"\n", __FILE__, __LINE__, #call,           \
              atth_last_error(), (text) ? (text) : "");                                                           \
      ++g_failures;                                                                                               \
    } else if (code_ == 0 && atth_last_error()[0] != '\0') {                                                      \
      fprintf(stderr, "%s:%d: %s succeeded but left the message \"%s\"\n", __FILE__, __LINE__, #call,             \
              atth_last_error());                                                                                 \
      ++g_failures;                                                                                               \
    }                                                                                                             \
  } while (0)

#define CHECK_NEAR(a, b, tol)                                                                                   \
  do {                                                                                                          \
    const double a_ = (a), b_ = (b);                                                                            \
    if (!(fabs(a_ - b_) <= (tol))) {                                                                            \
      fprintf(stderr, "%s:%d: %s = %.17g, expected %s = %.17g within %g\n", __FILE__, __LINE__, #a, a_, #b, b_, \
              (double)(tol));                                                                                   \
      ++g_failures;                                                                                             \
    }                                                                                                           \
  } while (0)

static const char *plugin(const char *dir, const char *name) {
  static char buf[4096];
  snprintf(buf, sizeof buf, "%s/%s.so", dir, name);
  return buf;
}

static atth_host *open_file_or_die(const char *dir, const char *name) {
  atth_host *h = NULL;
  if (atth_open_file(plugin(dir, name), &h) != ATT_OK || !h) {
    fprintf(stderr, "cannot open %s: %s\n", plugin(dir, name), atth_last_error());
    exit(1);
  }
  return h;
}

static atth_filter *create_or_die(atth_host *h, const char *id) {
  atth_filter *f = NULL;
  if (atth_filter_create(h, id, ATT_FRAME_ENU, 0.0, &f) != ATT_OK || !f) {
    fprintf(stderr, "cannot create %s: %s\n", id, atth_last_error());
    exit(1);
  }
  return f;
}

static int contains(const char *s, const char *part) {
  return s && strstr(s, part) != NULL;
}

/* ---------------------------------------------------------------------------------------------------- */

static void test_library_info(void) {
  CHECK(atth_api_version() == ATTH_API_VERSION);
  CHECK(strlen(atth_version_string()) > 0);
  CHECK(strcmp(atth_result_name(ATT_OK), "ATT_OK") == 0);
  CHECK(strcmp(atth_result_name(ATT_E_TIME), "ATT_E_TIME") == 0);
  CHECK(strcmp(atth_result_name(ATTH_E_NOT_FOUND), "ATTH_E_NOT_FOUND") == 0);
  CHECK(strcmp(atth_result_name(ATTH_E_LOAD), "ATTH_E_LOAD") == 0);
  CHECK(strcmp(atth_result_name(ATTH_E_NO_ESTIMATE), "ATTH_E_NO_ESTIMATE") == 0);
  CHECK(strcmp(atth_last_error(), "") == 0);
}

/* One file: its filter, descriptor and parameters as madgwick.cpp declares them (beta 0.08 rad/s, the
 * seed paper's value; two enumerations). */
static void test_open_file_and_list(void) {
  atth_host *h = NULL;
  const att_filter_desc *d;
  const att_param_desc *p;
  CHECK_RC(atth_open_file(plugin(g_plugin_dir, "madgwick"), &h), ATT_OK, NULL);
  CHECK(h != NULL);
  CHECK(atth_filter_count(h) == 1);
  CHECK(atth_problem_count(h) == 0);
  CHECK(atth_problem(h, 0) == NULL);
  d = atth_filter_desc_at(h, 0);
  CHECK(d != NULL && strcmp(d->id, "madgwick") == 0);
  CHECK(atth_filter_desc_at(h, 1) == NULL);
  CHECK(contains(atth_filter_file_at(h, 0), "madgwick.so"));
  CHECK(atth_filter_file_at(h, 1) == NULL);
  CHECK(atth_find_filter(h, "madgwick") == d);
  CHECK(atth_find_filter(h, "madgwik") == NULL);
  CHECK(contains(atth_last_error(), "did you mean 'madgwick'"));
  p = atth_find_param(d, "beta");
  CHECK(p != NULL && p->type == ATT_PARAM_F64 && p->count == 1 && strcmp(p->unit, "rad/s") == 0);
  CHECK(p != NULL && p->default_value[0] == 0.08);
  p = atth_find_param(d, "mag_reference_scale");
  CHECK(p != NULL && p->type == ATT_PARAM_ENUM && strcmp(p->enum_labels[1], "half") == 0);
  CHECK(atth_find_param(d, "nope") == NULL);
  atth_close(h);
}

/* The default search: no folders, no environment, and the build tree's plugin folder is found next to
 * libattitude_host (which lives in <build>/lib, the plugins in <build>/lib/attitude/plugins). */
static void test_open_search_default(void) {
  atth_host *h = NULL;
  uint32_t i, n;
  int found_madgwick = 0, found_gyro = 0, found_c = 0;
  CHECK(getenv("ATTITUDE_PLUGIN_PATH") == NULL);
  CHECK_RC(atth_open(NULL, &h), ATT_OK, NULL);
  n = atth_filter_count(h);
  for (i = 0; i < n; ++i) {
    const att_filter_desc *d = atth_filter_desc_at(h, i);
    if (strcmp(d->id, "madgwick") == 0) found_madgwick = 1;
    if (strcmp(d->id, "gyro") == 0) found_gyro = 1;
    if (strcmp(d->id, "c_complementary") == 0) found_c = 1;
    CHECK(strncmp(atth_filter_file_at(h, i), atth_default_plugin_dir(), strlen(atth_default_plugin_dir())) == 0);
  }
  CHECK(found_madgwick && found_gyro && found_c);
  for (i = 0; i < atth_problem_count(h); ++i) fprintf(stderr, "problem: %s\n", atth_problem(h, i));
  CHECK(atth_problem_count(h) == 0);
  {
    char a[4096], b[4096];
    CHECK(realpath(atth_default_plugin_dir(), a) != NULL);
    CHECK(realpath(g_plugin_dir, b) != NULL);
    CHECK(strcmp(a, b) == 0);
  }
  atth_close(h);
}

/* Extra folders come first; rejected files are problems naming the file, not failures; the environment
 * variable is searched too. */
static void test_open_search_folders(void) {
  atth_host *h = NULL;
  uint32_t i;
  int probe = 0, no_entry = 0, bad_version = 0, bad_default = 0;
  char both[8192];
  snprintf(both, sizeof both, "/nonexistent/folder:%s", g_test_plugin_dir);
  CHECK_RC(atth_open(both, &h), ATT_OK, NULL);
  CHECK(atth_find_filter(h, "test.sdk-probe") != NULL);
  CHECK(atth_find_filter(h, "sdk-probe") != NULL); /* the part after the last '.' */
  CHECK(atth_find_filter(h, "madgwick") != NULL);  /* the default folder is still searched */
  for (i = 0; i < atth_problem_count(h); ++i) {
    const char *m = atth_problem(h, i);
    if (contains(m, "no_entry.so") && contains(m, "attitude_negotiate")) no_entry = 1;
    if (contains(m, "bad_version.so") && contains(m, "negotiate")) bad_version = 1;
    if (contains(m, "default_out_of_range.so") && contains(m, "default")) bad_default = 1;
  }
  CHECK(no_entry && bad_version && bad_default);
  for (i = 0; i < atth_filter_count(h); ++i)
    if (strcmp(atth_filter_desc_at(h, i)->id, "test.sdk-probe") == 0) probe = 1;
  CHECK(probe);
  atth_close(h);

  CHECK(setenv("ATTITUDE_PLUGIN_PATH", g_test_plugin_dir, 1) == 0);
  CHECK_RC(atth_open("", &h), ATT_OK, NULL);
  CHECK(atth_find_filter(h, "test.sdk-probe") != NULL);
  atth_close(h);
  CHECK(unsetenv("ATTITUDE_PLUGIN_PATH") == 0);
  CHECK_RC(atth_open(NULL, &h), ATT_OK, NULL);
  CHECK(atth_find_filter(h, "test.sdk-probe") == NULL);
  atth_close(h);
}

/* A file the loader rejects fails atth_open_file() with ATTH_E_LOAD and a message naming the file and the
 * reason; *out is NULL. */
static void test_open_file_errors(void) {
  atth_host *h = (atth_host *)&h; /* not NULL: the call must reset it */
  CHECK_RC(atth_open_file("/nonexistent/plugin.so", &h), ATTH_E_LOAD, "/nonexistent/plugin.so");
  CHECK(h == NULL);
  CHECK_RC(atth_open_file(plugin(g_test_plugin_dir, "no_entry"), &h), ATTH_E_LOAD, "attitude_negotiate");
  CHECK(contains(atth_last_error(), "no_entry.so"));
  CHECK_RC(atth_open_file(plugin(g_test_plugin_dir, "bad_version"), &h), ATTH_E_LOAD, "interface version");
  CHECK_RC(atth_open_file(plugin(g_test_plugin_dir, "default_out_of_range"), &h), ATTH_E_LOAD, "default 5");
  CHECK_RC(atth_open_file(plugin(g_test_plugin_dir, "duplicate_id"), &h), ATTH_E_LOAD, "used twice");
  CHECK(h == NULL);
  CHECK_RC(atth_open_file(NULL, &h), ATT_E_INVALID_ARG, "path is NULL");
  CHECK_RC(atth_open_file(plugin(g_plugin_dir, "madgwick"), NULL), ATT_E_INVALID_ARG, "out is NULL");
  CHECK_RC(atth_open(NULL, NULL), ATT_E_INVALID_ARG, "out is NULL");
}

/* NULL handles and pointers: clear codes and messages, no crash. */
static void test_null_handles(void) {
  double v[9];
  uint32_t st, n = 7;
  atth_filter *f = (atth_filter *)&f;
  atth_init init;
  atth_close(NULL);
  atth_filter_destroy(NULL);
  atth_init_defaults(NULL);
  CHECK(atth_filter_count(NULL) == 0 && contains(atth_last_error(), "host is NULL"));
  CHECK(atth_problem_count(NULL) == 0);
  CHECK(atth_problem(NULL, 0) == NULL);
  CHECK(atth_filter_desc_at(NULL, 0) == NULL);
  CHECK(atth_filter_file_at(NULL, 0) == NULL);
  CHECK(atth_find_filter(NULL, "madgwick") == NULL && contains(atth_last_error(), "host is NULL"));
  CHECK(atth_find_param(NULL, "beta") == NULL && contains(atth_last_error(), "desc is NULL"));
  CHECK(atth_filter_desc(NULL) == NULL);
  CHECK_RC(atth_filter_create(NULL, "madgwick", ATT_FRAME_ENU, 0.0, &f), ATT_E_INVALID_ARG, "host is NULL");
  CHECK(f == NULL);
  CHECK_RC(atth_filter_set(NULL, "beta", 0.1), ATT_E_INVALID_ARG, "filter is NULL");
  CHECK_RC(atth_filter_set_values(NULL, "beta", v, 1), ATT_E_INVALID_ARG, "filter is NULL");
  CHECK_RC(atth_filter_set_text(NULL, "beta", "0.1"), ATT_E_INVALID_ARG, "filter is NULL");
  CHECK_RC(atth_filter_get(NULL, "beta", v, 1, &n), ATT_E_INVALID_ARG, "filter is NULL");
  atth_init_defaults(&init);
  CHECK_RC(atth_filter_init(NULL, &init), ATT_E_INVALID_ARG, "filter is NULL");
  CHECK_RC(atth_filter_push(NULL, 0, v, v, v, 0), ATT_E_INVALID_ARG, "filter is NULL");
  CHECK_RC(atth_filter_push_s(NULL, 0.0, v, v, v, 0), ATT_E_INVALID_ARG, "filter is NULL");
  CHECK_RC(atth_filter_push_n(NULL, 1, v, ATTH_TIME_S, v, v, v, NULL, NULL, NULL, &n), ATT_E_INVALID_ARG,
           "filter is NULL");
  CHECK(n == 0);
  CHECK_RC(atth_filter_attitude(NULL, v), ATT_E_INVALID_ARG, "filter is NULL");
  CHECK_RC(atth_filter_gyro_bias(NULL, v), ATT_E_INVALID_ARG, "filter is NULL");
  CHECK_RC(atth_filter_covariance(NULL, v), ATT_E_INVALID_ARG, "filter is NULL");
  CHECK_RC(atth_filter_status(NULL, &st, NULL), ATT_E_INVALID_ARG, "filter is NULL");
  {
    atth_host *h = open_file_or_die(g_plugin_dir, "madgwick");
    atth_filter *g = create_or_die(h, "madgwick");
    CHECK_RC(atth_filter_create(h, NULL, ATT_FRAME_ENU, 0.0, &f), ATT_E_INVALID_ARG, "filter_id is NULL");
    CHECK_RC(atth_filter_create(h, "madgwick", ATT_FRAME_ENU, 0.0, NULL), ATT_E_INVALID_ARG, "out is NULL");
    CHECK_RC(atth_filter_set(g, NULL, 0.1), ATT_E_INVALID_ARG, "key is NULL");
    CHECK_RC(atth_filter_set_values(g, "beta", NULL, 1), ATT_E_INVALID_ARG, "values is NULL");
    CHECK_RC(atth_filter_set_text(g, "beta", NULL), ATT_E_INVALID_ARG, "text is NULL");
    CHECK_RC(atth_filter_get(g, "beta", NULL, 1, NULL), ATT_E_INVALID_ARG, "values is NULL");
    CHECK_RC(atth_filter_init(g, NULL), ATT_OK, NULL);
    CHECK_RC(atth_filter_push_n(g, 1, NULL, ATTH_TIME_S, v, v, v, NULL, NULL, NULL, NULL), ATT_E_INVALID_ARG,
             "t is NULL");
    CHECK_RC(atth_filter_attitude(g, NULL), ATT_E_INVALID_ARG, "q is NULL");
    atth_filter_destroy(g);
    atth_close(h);
  }
}

/* Creation: by exact id or suffix, unknown ids with a suggestion, frames and rates checked. */
static void test_create_errors(void) {
  atth_host *h = NULL;
  atth_filter *f = (atth_filter *)&f;
  char both[8192];
  snprintf(both, sizeof both, "%s", g_test_plugin_dir);
  CHECK_RC(atth_open(both, &h), ATT_OK, NULL);
  CHECK_RC(atth_filter_create(h, "madgwik", ATT_FRAME_ENU, 0.0, &f), ATTH_E_NOT_FOUND, "did you mean 'madgwick'");
  CHECK(f == NULL);
  CHECK_RC(atth_filter_create(h, "madgwick", 7u, 0.0, &f), ATT_E_UNSUPPORTED, "world frame 7");
  CHECK_RC(atth_filter_create(h, "c_complementary", ATT_FRAME_NED, 0.0, &f), ATT_E_UNSUPPORTED, "ENU only");
  CHECK_RC(atth_filter_create(h, "madgwick", ATT_FRAME_ENU, -1.0, &f), ATT_E_INVALID_ARG, "nominal_rate_hz");
  CHECK_RC(atth_filter_create(h, "madgwick", ATT_FRAME_NED, 100.0, &f), ATT_OK, NULL);
  CHECK(f != NULL && strcmp(atth_filter_desc(f)->id, "madgwick") == 0);
  atth_filter_destroy(f);
  CHECK_RC(atth_filter_create(h, "sdk-probe", ATT_FRAME_ENU, 0.0, &f), ATT_OK, NULL);
  CHECK(f != NULL && strcmp(atth_filter_desc(f)->id, "test.sdk-probe") == 0);
  /* The filter outlives its host. */
  atth_close(h);
  CHECK_RC(atth_filter_init(f, NULL), ATT_OK, NULL);
  {
    const double g[3] = {0.0, 0.0, 0.5};
    CHECK_RC(atth_filter_push(f, 0, g, NULL, NULL, 0), ATT_OK, NULL);
  }
  atth_filter_destroy(f);
}

/* Parameters of every type, by value and by text; bad keys and values change nothing. */
static void test_params(void) {
  atth_host *h = open_file_or_die(g_test_plugin_dir, "sdk_probe");
  atth_filter *f = create_or_die(h, "test.sdk-probe");
  double v[3] = {0, 0, 0};
  uint32_t n = 0;
  /* defaults, from sdk_probe.cpp */
  CHECK_RC(atth_filter_get(f, "gain", v, 3, &n), ATT_OK, NULL);
  CHECK(n == 1 && v[0] == 0.5);
  CHECK_RC(atth_filter_get(f, "mode", v, 1, &n), ATT_OK, NULL);
  CHECK(v[0] == 1.0); /* "b" */
  /* real */
  CHECK_RC(atth_filter_set(f, "gain", 0.25), ATT_OK, NULL);
  CHECK_RC(atth_filter_set(f, "gain", 2.0), ATT_E_OUT_OF_RANGE, "outside [0, 1]");
  CHECK_RC(atth_filter_set(f, "gain", NAN), ATT_E_OUT_OF_RANGE, "not finite");
  CHECK_RC(atth_filter_set_text(f, "gain", "abc"), ATT_E_OUT_OF_RANGE, "'abc': expected a finite number");
  CHECK_RC(atth_filter_set_text(f, "gain", "0.5x"), ATT_E_OUT_OF_RANGE, "'0.5x': expected a finite number");
  CHECK_RC(atth_filter_get(f, "gain", v, 1, NULL), ATT_OK, NULL);
  CHECK(v[0] == 0.25);
  CHECK_RC(atth_filter_set_text(f, "gain", " 1e-1 "), ATT_OK, NULL);
  CHECK_RC(atth_filter_get(f, "gain", v, 1, NULL), ATT_OK, NULL);
  CHECK(v[0] == 0.1);
  /* integer */
  CHECK_RC(atth_filter_set(f, "count", 2.5), ATT_E_OUT_OF_RANGE, "not an integer");
  CHECK_RC(atth_filter_set(f, "count", 11.0), ATT_E_OUT_OF_RANGE, "outside [1, 10]");
  CHECK_RC(atth_filter_set_text(f, "count", "7"), ATT_OK, NULL);
  CHECK_RC(atth_filter_get(f, "count", v, 1, NULL), ATT_OK, NULL);
  CHECK(v[0] == 7.0);
  /* enumeration, by label and by index */
  CHECK_RC(atth_filter_set_text(f, "mode", "c"), ATT_OK, NULL);
  CHECK_RC(atth_filter_get(f, "mode", v, 1, NULL), ATT_OK, NULL);
  CHECK(v[0] == 2.0);
  CHECK_RC(atth_filter_set_text(f, "mode", "z"), ATT_E_OUT_OF_RANGE, "'z' is not one of: a, b, c");
  CHECK_RC(atth_filter_set(f, "mode", 3.0), ATT_E_OUT_OF_RANGE, "outside [0, 2]");
  CHECK_RC(atth_filter_set(f, "mode", 0.0), ATT_OK, NULL);
  CHECK_RC(atth_filter_get(f, "mode", v, 1, NULL), ATT_OK, NULL);
  CHECK(v[0] == 0.0);
  /* boolean */
  CHECK_RC(atth_filter_set_text(f, "flag", "true"), ATT_OK, NULL);
  CHECK_RC(atth_filter_get(f, "flag", v, 1, NULL), ATT_OK, NULL);
  CHECK(v[0] == 1.0);
  CHECK_RC(atth_filter_set_text(f, "flag", "maybe"), ATT_E_OUT_OF_RANGE,
           "'maybe': expected true or false (true, false, yes, no, on, off, 1 or 0)");
  /* the words a graph file accepts, in any case */
  CHECK_RC(atth_filter_set_text(f, "flag", "Off"), ATT_OK, NULL);
  CHECK_RC(atth_filter_get(f, "flag", v, 1, NULL), ATT_OK, NULL);
  CHECK(v[0] == 0.0);
  CHECK_RC(atth_filter_set_text(f, "flag", "yes"), ATT_OK, NULL);
  CHECK_RC(atth_filter_get(f, "flag", v, 1, NULL), ATT_OK, NULL);
  CHECK(v[0] == 1.0);
  CHECK_RC(atth_filter_set_text(f, "flag", "2"), ATT_E_OUT_OF_RANGE, "expected true or false");
  CHECK_RC(atth_filter_set(f, "flag", 0.5), ATT_E_OUT_OF_RANGE, "not an integer");
  /* vector */
  CHECK_RC(atth_filter_set(f, "offset", 0.1), ATT_E_INVALID_ARG, "atth_filter_set_values");
  {
    const double o[3] = {0.1, -0.2, 0.3};
    CHECK_RC(atth_filter_set_values(f, "offset", o, 3), ATT_OK, NULL);
    CHECK_RC(atth_filter_set_values(f, "offset", o, 2), ATT_E_INVALID_ARG, "2 value(s) given, it has 3");
  }
  CHECK_RC(atth_filter_get(f, "offset", v, 2, &n), ATT_E_INVALID_ARG, "capacity is 2");
  CHECK(n == 3);
  CHECK_RC(atth_filter_get(f, "offset", v, 3, &n), ATT_OK, NULL);
  CHECK(v[0] == 0.1 && v[1] == -0.2 && v[2] == 0.3);
  CHECK_RC(atth_filter_set_text(f, "offset", "[0.5, 0, -0.5]"), ATT_OK, NULL);
  CHECK_RC(atth_filter_get(f, "offset", v, 3, NULL), ATT_OK, NULL);
  CHECK(v[0] == 0.5 && v[1] == 0.0 && v[2] == -0.5);
  CHECK_RC(atth_filter_set_text(f, "offset", "1,2"), ATT_E_OUT_OF_RANGE, "gives 2 value(s), it has 3");
  CHECK_RC(atth_filter_set_text(f, "offset", "0,0,2"), ATT_E_OUT_OF_RANGE, "[2]: 2 is outside [-1, 1]");
  /* unknown key */
  CHECK_RC(atth_filter_set(f, "gian", 0.1), ATTH_E_NOT_FOUND, "no parameter 'gian' (did you mean 'gain'?)");
  CHECK_RC(atth_filter_get(f, "gian", v, 1, NULL), ATTH_E_NOT_FOUND, "'gian'");
  /* after init: runtime parameters only */
  CHECK_RC(atth_filter_init(f, NULL), ATT_OK, NULL);
  CHECK_RC(atth_filter_set(f, "count", 3.0), ATT_E_BAD_STATE, "before the first initialize (not a runtime parameter)");
  CHECK_RC(atth_filter_set(f, "gain", 0.75), ATT_OK, NULL);
  CHECK_RC(atth_filter_get(f, "count", v, 1, NULL), ATT_OK, NULL);
  CHECK(v[0] == 7.0);
  atth_filter_destroy(f);
  atth_close(h);
}

/* Calls in the wrong order get ATT_E_BAD_STATE / ATTH_E_NO_ESTIMATE; a time that does not increase is the
 * plugin's ATT_E_TIME and leaves the last output as it was. */
static void test_order_of_calls(void) {
  atth_host *h = open_file_or_die(g_test_plugin_dir, "sdk_probe");
  atth_filter *f = create_or_die(h, "test.sdk-probe");
  const double g[3] = {0.0, 0.0, 1.0};
  const double t[2] = {0.0, 0.01};
  double q[4];
  uint32_t st = 99u, done = 99u;
  int64_t tn = -1;
  CHECK_RC(atth_filter_push(f, 0, g, NULL, NULL, 0), ATT_E_BAD_STATE, "atth_filter_init");
  CHECK_RC(atth_filter_push_n(f, 2, t, ATTH_TIME_S, g, NULL, NULL, NULL, NULL, NULL, &done), ATT_E_BAD_STATE,
           "atth_filter_init");
  CHECK(done == 0);
  CHECK_RC(atth_filter_attitude(f, q), ATTH_E_NO_ESTIMATE, "no sample since atth_filter_init()");
  CHECK_RC(atth_filter_status(f, &st, &tn), ATTH_E_NO_ESTIMATE, NULL);
  CHECK_RC(atth_filter_init(f, NULL), ATT_OK, NULL);
  CHECK_RC(atth_filter_attitude(f, q), ATTH_E_NO_ESTIMATE, NULL);
  CHECK_RC(atth_filter_push(f, 1000, g, NULL, NULL, 0), ATT_OK, NULL);
  CHECK_RC(atth_filter_push(f, 2000, g, NULL, NULL, 0), ATT_OK, NULL);
  CHECK_RC(atth_filter_push(f, 2000, g, NULL, NULL, 0), ATT_E_TIME, "ATT_E_TIME");
  CHECK_RC(atth_filter_status(f, &st, &tn), ATT_OK, NULL);
  CHECK(tn == 2000);
  CHECK_RC(atth_filter_attitude(f, q), ATT_OK, NULL);
  /* one step of 1000 ns at 1 rad/s about z: angle 2 atan(1e-6 / 2) */
  CHECK_NEAR(q[3], sin(atan(0.5e-6)), 1e-15);
  /* init again: the output is gone and time restarts */
  CHECK_RC(atth_filter_init(f, NULL), ATT_OK, NULL);
  CHECK_RC(atth_filter_attitude(f, q), ATTH_E_NO_ESTIMATE, NULL);
  CHECK_RC(atth_filter_push(f, 0, g, NULL, NULL, 0), ATT_OK, NULL);
  CHECK_RC(atth_filter_attitude(f, q), ATT_OK, NULL);
  CHECK(q[0] == 1.0 && q[3] == 0.0);
  atth_filter_destroy(f);
  atth_close(h);
}

/* The probe's first-order integration of a constant rate w about z at 100 Hz: after samples 0..N-1 the yaw
 * is (N-1) * 2 atan(w dt / 2) (sample 0 has dt = 0). One sample at a time in s and in ns, and arrays in s
 * and in ns, must give bitwise the same attitudes (the times convert to the same ns). */
static void test_push_forms_agree(void) {
  enum { N = 1000 };
  const double w = 0.5, dt = 0.01;
  static double t_s[N], t_ns[N], gyro[3 * N], q_arr[4 * N], q_arr_ns[4 * N];
  static uint32_t st_arr[N];
  double q_one[4], q_s[4], q_last[4];
  const double half = (N - 1) * atan(0.5 * w * dt); /* half of the total angle */
  atth_host *h = open_file_or_die(g_test_plugin_dir, "sdk_probe");
  atth_filter *f = create_or_die(h, "test.sdk-probe");
  uint32_t done = 0;
  int k;
  for (k = 0; k < N; ++k) {
    t_s[k] = k * dt;
    t_ns[k] = (double)k * 1e7;
    gyro[3 * k] = 0.0;
    gyro[3 * k + 1] = 0.0;
    gyro[3 * k + 2] = w;
  }
  CHECK_RC(atth_filter_init(f, NULL), ATT_OK, NULL);
  for (k = 0; k < N; ++k)
    CHECK_RC(atth_filter_push(f, (int64_t)k * 10000000, gyro + 3 * k, NULL, NULL, 0), ATT_OK, NULL);
  CHECK_RC(atth_filter_attitude(f, q_one), ATT_OK, NULL);
  CHECK_NEAR(q_one[0], cos(half), 1e-12);
  CHECK_NEAR(q_one[3], sin(half), 1e-12);
  CHECK(q_one[1] == 0.0 && q_one[2] == 0.0);

  CHECK_RC(atth_filter_init(f, NULL), ATT_OK, NULL);
  for (k = 0; k < N; ++k) CHECK_RC(atth_filter_push_s(f, t_s[k], gyro + 3 * k, NULL, NULL, 0), ATT_OK, NULL);
  CHECK_RC(atth_filter_attitude(f, q_s), ATT_OK, NULL);
  CHECK(memcmp(q_one, q_s, sizeof q_s) == 0);

  CHECK_RC(atth_filter_init(f, NULL), ATT_OK, NULL);
  CHECK_RC(atth_filter_push_n(f, N, t_s, ATTH_TIME_S, gyro, NULL, NULL, NULL, q_arr, st_arr, &done), ATT_OK, NULL);
  CHECK(done == N);
  CHECK(memcmp(q_one, q_arr + 4 * (N - 1), sizeof q_one) == 0);
  CHECK_RC(atth_filter_attitude(f, q_last), ATT_OK, NULL);
  CHECK(memcmp(q_one, q_last, sizeof q_one) == 0);
  CHECK(st_arr[0] == 0 && st_arr[N - 1] == 0);
  /* the k-th output is the yaw after k steps */
  CHECK_NEAR(q_arr[4 * 500 + 3], sin(500 * atan(0.5 * w * dt)), 1e-12);

  CHECK_RC(atth_filter_init(f, NULL), ATT_OK, NULL);
  CHECK_RC(atth_filter_push_n(f, N, t_ns, ATTH_TIME_NS, gyro, NULL, NULL, NULL, q_arr_ns, NULL, NULL), ATT_OK, NULL);
  CHECK(memcmp(q_arr, q_arr_ns, sizeof q_arr) == 0);
  atth_filter_destroy(f);
  atth_close(h);
}

/* Initial conditions reach the plugin: the gyro plugin started at yaw0 with a bias b about z, fed the
 * rate w about z from t0 = 0 (ATT_I_TIME, so the first sample already integrates dt), integrates exactly:
 * yaw = yaw0 + (w - b) N dt. Bad initial values are refused. */
static void test_init(void) {
  enum { N = 200 };
  const double w = 0.5, b = 0.1, dt = 0.01, yaw0 = 0.3;
  atth_host *h = open_file_or_die(g_plugin_dir, "gyro");
  atth_filter *f = create_or_die(h, "gyro");
  atth_init init;
  const double g[3] = {0.0, 0.0, w};
  double q[4];
  int k;
  atth_init_defaults(&init);
  CHECK(init.size == sizeof init && init.valid == 0);
  init.valid = ATT_I_ATTITUDE | ATT_I_GYRO_BIAS | ATT_I_TIME;
  init.q0[0] = cos(0.5 * yaw0);
  init.q0[3] = sin(0.5 * yaw0);
  init.gyro_bias[2] = b;
  init.t_ns = 0;
  CHECK_RC(atth_filter_init(f, &init), ATT_OK, NULL);
  for (k = 1; k <= N; ++k) CHECK_RC(atth_filter_push_s(f, k * dt, g, NULL, NULL, 0), ATT_OK, NULL);
  CHECK_RC(atth_filter_attitude(f, q), ATT_OK, NULL);
  CHECK_NEAR(2.0 * atan2(q[3], q[0]), yaw0 + (w - b) * N * dt, 1e-12);

  /* refused: */
  {
    atth_init bad = init;
    bad.size = 0;
    CHECK_RC(atth_filter_init(f, &bad), ATT_E_INVALID_ARG, "atth_init_defaults");
    bad = init;
    bad.valid |= 1u << 20;
    CHECK_RC(atth_filter_init(f, &bad), ATT_E_INVALID_ARG, "unknown bits");
    bad = init;
    bad.q0[0] = 2.0;
    CHECK_RC(atth_filter_init(f, &bad), ATT_E_INVALID_ARG, "unit quaternion");
    CHECK_RC(atth_filter_push_s(f, 10.0, g, NULL, NULL, 0), ATT_E_BAD_STATE, "the last one failed");
    atth_init_defaults(&bad);
    bad.valid = ATT_I_MAG_REF;
    CHECK_RC(atth_filter_init(f, &bad), ATT_E_INVALID_ARG, "magnetic field");
    bad.valid = ATT_I_GRAVITY;
    bad.gravity = -9.81;
    CHECK_RC(atth_filter_init(f, &bad), ATT_E_INVALID_ARG, "gravity");
    bad.gravity = 9.81;
    bad.valid = ATT_I_GRAVITY | ATT_I_MAG_REF;
    bad.mag_ref[1] = 22.0;
    bad.mag_ref[2] = -41.0;
    CHECK_RC(atth_filter_init(f, &bad), ATT_OK, NULL);
  }
  atth_filter_destroy(f);
  atth_close(h);
}

/* Outputs: Madgwick outputs a gyro bias when zeta > 0 and no covariance; the EKF outputs a symmetric
 * covariance with a positive diagonal; sensors left out are reported skipped; bad flags are refused. */
static void test_outputs_and_flags(void) {
  char both[8192];
  atth_host *h = NULL;
  atth_filter *m = NULL, *e = NULL;
  const double g[3] = {0.01, -0.02, 0.03}, a[3] = {0.0, 0.0, 9.81}, mg[3] = {0.0, 22.0, -41.0};
  double v[9];
  uint32_t st = 0;
  int k, i, j;
  snprintf(both, sizeof both, "%s", g_plugin_dir);
  CHECK_RC(atth_open(both, &h), ATT_OK, NULL);
  CHECK_RC(atth_filter_create(h, "madgwick", ATT_FRAME_ENU, 100.0, &m), ATT_OK, NULL);
  CHECK_RC(atth_filter_set(m, "zeta_start_s", 0.0), ATT_OK, NULL);
  CHECK_RC(atth_filter_init(m, NULL), ATT_OK, NULL);
  for (k = 0; k < 10; ++k) CHECK_RC(atth_filter_push_s(m, k * 0.01, g, a, mg, 0), ATT_OK, NULL);
  CHECK_RC(atth_filter_gyro_bias(m, v), ATT_OK, NULL);
  CHECK(isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]));
  CHECK_RC(atth_filter_covariance(m, v), ATTH_E_NO_ESTIMATE, "does not output one");
  CHECK_RC(atth_filter_set(m, "zeta", 0.0), ATT_OK, NULL); /* runtime parameter */
  CHECK_RC(atth_filter_push_s(m, 0.1, g, a, mg, 0), ATT_OK, NULL);
  CHECK_RC(atth_filter_gyro_bias(m, v), ATTH_E_NO_ESTIMATE, "no gyro bias");
  /* a NULL magnetometer, or one left out by the sensor bits, is skipped */
  CHECK_RC(atth_filter_push_s(m, 0.11, g, a, NULL, 0), ATT_OK, NULL);
  CHECK_RC(atth_filter_status(m, &st, NULL), ATT_OK, NULL);
  CHECK((st & ATT_ST_MAG_SKIPPED) && !(st & ATT_ST_ACCEL_SKIPPED) && !(st & ATT_ST_GYRO_SKIPPED));
  CHECK_RC(atth_filter_push_s(m, 0.12, g, a, mg, ATT_S_GYRO | ATT_S_ACCEL), ATT_OK, NULL);
  CHECK_RC(atth_filter_status(m, &st, NULL), ATT_OK, NULL);
  CHECK(st & ATT_ST_MAG_SKIPPED);
  CHECK_RC(atth_filter_push_s(m, 0.13, g, a, mg, ATT_S_QSF_KNOWN | ATT_S_QSF_ACC), ATT_OK, NULL);
  CHECK_RC(atth_filter_status(m, &st, NULL), ATT_OK, NULL);
  CHECK(!(st & ATT_ST_MAG_SKIPPED));
  /* held readings (revision 3): accepted with their vectors */
  CHECK_RC(atth_filter_push_s(m, 0.135, g, a, mg, ATT_S_GYRO_HELD | ATT_S_ACCEL_HELD | ATT_S_MAG_HELD), ATT_OK, NULL);
  /* refused flags */
  CHECK_RC(atth_filter_push_s(m, 0.14, g, a, NULL, ATT_S_MAG), ATT_E_INVALID_ARG,
           "flags name mag but its vector is NULL");
  CHECK_RC(atth_filter_push_s(m, 0.14, g, a, mg, 1u << 20), ATT_E_INVALID_ARG, "unknown or unsupported flag bits");
  CHECK_RC(atth_filter_push_s(m, 0.14, g, a, NULL, ATT_S_MAG_HELD), ATT_E_INVALID_ARG,
           "flags mark mag held (ATT_S_*_HELD) but the sample has no mag reading");
  CHECK_RC(atth_filter_push_s(m, 0.14, g, NULL, mg, ATT_S_GYRO | ATT_S_MAG | ATT_S_ACCEL_HELD), ATT_E_INVALID_ARG,
           "flags mark accel held");
  CHECK_RC(atth_filter_push_s(m, 0.14, g, a, mg, ATT_S_DEVICE_ATTITUDE), ATT_E_INVALID_ARG, "unsupported");
  CHECK_RC(atth_filter_push_s(m, NAN, g, a, mg, 0), ATT_E_INVALID_ARG, "t is not finite");
  CHECK_RC(atth_filter_push_s(m, 1e10, g, a, mg, 0), ATT_E_INVALID_ARG, "int64 ns range");
  /* nothing usable: the plugin's warning passes through */
  CHECK_RC(atth_filter_push_s(m, 0.15, NULL, NULL, NULL, 0), ATT_W_SAMPLE_IGNORED, NULL);

  CHECK_RC(atth_filter_create(h, "ekf", ATT_FRAME_ENU, 100.0, &e), ATT_OK, NULL);
  CHECK_RC(atth_filter_init(e, NULL), ATT_OK, NULL);
  for (k = 0; k < 50; ++k) CHECK(atth_filter_push_s(e, k * 0.01, g, a, mg, 0) >= 0);
  CHECK_RC(atth_filter_covariance(e, v), ATT_OK, NULL);
  for (i = 0; i < 3; ++i) {
    CHECK(v[4 * i] > 0.0);
    for (j = 0; j < 3; ++j) CHECK_NEAR(v[3 * i + j], v[3 * j + i], 1e-12 * (fabs(v[0]) + fabs(v[4]) + fabs(v[8])));
  }
  atth_filter_destroy(e);
  atth_filter_destroy(m);
  atth_close(h);
}

/* push_n stops at the first bad sample: the samples before it are processed and the last output is
 * theirs. */
static void test_push_n_errors(void) {
  enum { N = 10 };
  double t[N], gyro[3 * N], q[4 * N];
  uint32_t flags[N], done = 99u, st;
  int64_t tn = 0;
  int k;
  atth_host *h = open_file_or_die(g_test_plugin_dir, "sdk_probe");
  atth_filter *f = create_or_die(h, "test.sdk-probe");
  for (k = 0; k < N; ++k) {
    t[k] = k * 0.01;
    gyro[3 * k] = gyro[3 * k + 1] = 0.0;
    gyro[3 * k + 2] = 1.0;
    flags[k] = 0u;
  }
  CHECK_RC(atth_filter_init(f, NULL), ATT_OK, NULL);
  CHECK_RC(atth_filter_push_n(f, 0, NULL, ATTH_TIME_S, NULL, NULL, NULL, NULL, NULL, NULL, &done), ATT_OK, NULL);
  CHECK(done == 0);
  CHECK_RC(atth_filter_push_n(f, N, t, 2u, gyro, NULL, NULL, NULL, NULL, NULL, &done), ATT_E_INVALID_ARG,
           "time_unit 2");
  /* time going backwards at sample 5: the plugin's ATT_E_TIME after samples 0..4 */
  t[5] = 0.035;
  CHECK_RC(atth_filter_push_n(f, N, t, ATTH_TIME_S, gyro, NULL, NULL, NULL, q, NULL, &done), ATT_E_TIME, "sample 5");
  CHECK(done == 5);
  CHECK_RC(atth_filter_status(f, &st, &tn), ATT_OK, NULL);
  CHECK(tn == 40000000);
  /* a non-finite time at sample 3: samples 0..2 (t = 0, 0.01, 0.02) run first */
  CHECK_RC(atth_filter_init(f, NULL), ATT_OK, NULL);
  t[5] = 0.05;
  t[3] = NAN;
  CHECK_RC(atth_filter_push_n(f, N, t, ATTH_TIME_S, gyro, NULL, NULL, NULL, q, NULL, &done), ATT_E_INVALID_ARG, "t[3]");
  CHECK(done == 3);
  CHECK_RC(atth_filter_status(f, &st, &tn), ATT_OK, NULL);
  CHECK(tn == 20000000);
  t[3] = 0.03;
  /* ns that are not integers (t[0] = 0 is one, t[1] = 0.01 is not) */
  CHECK_RC(atth_filter_init(f, NULL), ATT_OK, NULL);
  CHECK_RC(atth_filter_push_n(f, N, t, ATTH_TIME_NS, gyro, NULL, NULL, NULL, q, NULL, &done), ATT_E_INVALID_ARG,
           "not a finite integer");
  CHECK(done == 1);
  /* per-sample flags naming an absent sensor */
  CHECK_RC(atth_filter_init(f, NULL), ATT_OK, NULL);
  flags[2] = ATT_S_ACCEL;
  CHECK_RC(atth_filter_push_n(f, N, t, ATTH_TIME_S, gyro, NULL, NULL, flags, q, NULL, &done), ATT_E_INVALID_ARG,
           "flags[2]");
  CHECK(done == 2);
  /* per-sample flags leaving the gyro out of sample 2 only; QSF bits alone keep every array */
  {
    double acc[3 * N];
    uint32_t status[N];
    for (k = 0; k < 3 * N; ++k) acc[k] = 0.0;
    flags[2] = ATT_S_ACCEL;
    flags[3] = ATT_S_QSF_KNOWN;
    CHECK_RC(atth_filter_init(f, NULL), ATT_OK, NULL);
    CHECK_RC(atth_filter_push_n(f, N, t, ATTH_TIME_S, gyro, acc, NULL, flags, q, status, &done), ATT_OK, NULL);
    CHECK(done == N);
    CHECK((status[2] & ATT_ST_GYRO_SKIPPED) && !(status[1] & ATT_ST_GYRO_SKIPPED) &&
          !(status[3] & ATT_ST_GYRO_SKIPPED));
  }
  atth_filter_destroy(f);
  atth_close(h);
}

/* The guards of the runner's instance hold here too: a write past the output struct, a non-unit attitude and
 * an exception crossing the C interface stop the call with ATT_E_INTERNAL after the 100 good samples. */
static void test_hostile_plugins(void) {
  static const struct {
    const char *id, *text;
    uint32_t done; /* samples push_n reports done */
  } cases[] = {{"test.hostile-overflow", "wrote past the end of its output struct", 100u},
               {"test.hostile-nonunit", "non-finite or non-unit attitude", 100u},
               {"test.hostile-throw", "thrown across the C boundary", 0u}};
  atth_host *h = open_file_or_die(g_test_plugin_dir, "hostile");
  size_t k;
  for (k = 0; k < sizeof cases / sizeof cases[0]; ++k) {
    atth_filter *f = create_or_die(h, cases[k].id);
    const double g[3] = {0.0, 0.0, 0.0};
    double t[101], gy[3 * 101];
    uint32_t done = 99u;
    int i;
    for (i = 0; i < 101; ++i) {
      t[i] = 0.01 * i;
      gy[3 * i] = gy[3 * i + 1] = gy[3 * i + 2] = 0.0;
    }
    CHECK_RC(atth_filter_init(f, NULL), ATT_OK, NULL);
    for (i = 0; i < 100; ++i) CHECK_RC(atth_filter_push_s(f, t[i], g, NULL, NULL, 0), ATT_OK, NULL);
    CHECK_RC(atth_filter_push_s(f, 1.0, g, NULL, NULL, 0), ATT_E_INTERNAL, cases[k].text);
    CHECK_RC(atth_filter_init(f, NULL), ATT_OK, NULL);
    CHECK_RC(atth_filter_push_n(f, 101, t, ATTH_TIME_S, gy, NULL, NULL, NULL, NULL, NULL, &done), ATT_E_INTERNAL,
             cases[k].text);
    CHECK(done == cases[k].done);
    atth_filter_destroy(f);
  }
  atth_close(h);
}

/* Exceptions inside the plugin stay inside it: ATT_E_INTERNAL with its message; sdk::Error carries its code. */
static void test_plugin_errors(void) {
  atth_host *h = open_file_or_die(g_test_plugin_dir, "sdk_probe");
  atth_filter *f = create_or_die(h, "test.sdk-probe");
  const double g[3] = {0.0, 0.0, 1.0};
  double t[4] = {0.0, 0.01, 0.02, 0.03}, gy[12] = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
  uint32_t done = 0;
  CHECK_RC(atth_filter_set(f, "throw_at_s", 0.02), ATT_OK, NULL);
  CHECK_RC(atth_filter_init(f, NULL), ATT_OK, NULL);
  CHECK_RC(atth_filter_push_s(f, 0.0, g, NULL, NULL, 0), ATT_OK, NULL);
  CHECK_RC(atth_filter_push_s(f, 0.02, g, NULL, NULL, 0), ATT_E_INTERNAL, "thrown on purpose");
  CHECK_RC(atth_filter_set(f, "throw_at_s", 1e9), ATT_OK, NULL);
  CHECK_RC(atth_filter_set(f, "fail_at_s", 0.02), ATT_OK, NULL);
  CHECK_RC(atth_filter_init(f, NULL), ATT_OK, NULL);
  CHECK_RC(atth_filter_push_n(f, 4, t, ATTH_TIME_S, gy, NULL, NULL, NULL, NULL, NULL, &done), ATT_E_NUMERIC,
           "failed on purpose");
  CHECK(done == 2);
  atth_filter_destroy(f);
  atth_close(h);
}

/* Two filters on two threads give what they give on one; each thread has its own last error. */
struct job {
  atth_filter *f;
  double q[4];
  int ok;
};
static void *run_job(void *arg) {
  struct job *j = (struct job *)arg;
  const double g[3] = {0.1, 0.2, 0.3};
  int k;
  j->ok = atth_filter_init(j->f, NULL) == ATT_OK;
  for (k = 0; k < 2000; ++k) j->ok &= atth_filter_push(j->f, (int64_t)k * 1000000, g, NULL, NULL, 0) == ATT_OK;
  j->ok &= atth_filter_attitude(j->f, j->q) == ATT_OK;
  j->ok &= atth_filter_set(j->f, "gain", 5.0) == ATT_E_OUT_OF_RANGE; /* this thread's error */
  j->ok &= contains(atth_last_error(), "gain");
  return NULL;
}
static void test_threads(void) {
  atth_host *h = open_file_or_die(g_test_plugin_dir, "sdk_probe");
  struct job a, b, c;
  pthread_t ta, tb;
  a.f = create_or_die(h, "test.sdk-probe");
  b.f = create_or_die(h, "test.sdk-probe");
  c.f = create_or_die(h, "test.sdk-probe");
  CHECK_RC(atth_filter_set(c.f, "nope", 1.0), ATTH_E_NOT_FOUND, "nope");
  CHECK(pthread_create(&ta, NULL, run_job, &a) == 0);
  CHECK(pthread_create(&tb, NULL, run_job, &b) == 0);
  CHECK(pthread_join(ta, NULL) == 0);
  CHECK(pthread_join(tb, NULL) == 0);
  CHECK(contains(atth_last_error(), "'nope'")); /* untouched by the other threads */
  run_job(&c);
  CHECK(a.ok && b.ok && c.ok);
  CHECK(memcmp(a.q, c.q, sizeof a.q) == 0 && memcmp(b.q, c.q, sizeof b.q) == 0);
  atth_filter_destroy(a.f);
  atth_filter_destroy(b.f);
  atth_filter_destroy(c.f);
  atth_close(h);
}

/* API version 2: the BROAD trial of the repository read as a graph reads it, scored with the program's metrics.
 * An estimate q_est = Rz(10 deg) (x) q_true has the earth-frame error Rz(10 deg): 10 deg of heading and none
 * of inclination (2 acos sqrt(w^2 + z^2) of a rounding-level 1 - eps: up to ~2e-6 deg). */
static void test_recordings(void) {
  const char *trial = ATTITUDE_SOURCE_DIR "/datasets/broad/01_undisturbed_slow_rotation_A.mat";
  atth_recording *rec = NULL;
  uint64_t n, i, scored = 0, n_scored = 0;
  uint32_t k, m = atth_metric_count(), total = m, heading = m, inclination = m;
  double *truth, *est, values[64], q0[4];
  uint8_t *mask;
  const char *key, *value;
  int has_license = 0;
  CHECK_RC(atth_recording_read_broad(NULL, &rec), ATT_E_INVALID_ARG, "path is NULL");
  CHECK_RC(atth_recording_read_broad("/nonexistent/trial.mat", &rec), ATTH_E_NOT_FOUND, "/nonexistent/trial.mat");
  CHECK(rec == NULL);
  CHECK_RC(atth_recording_read_broad(trial, &rec), ATT_OK, NULL);
  if (!rec) return;
  n = atth_recording_size(rec);
  CHECK(n > 1000);
  CHECK(strcmp(atth_recording_name(rec), "01_undisturbed_slow_rotation_A") == 0);
  for (k = 0; k < atth_recording_info_count(rec); ++k) {
    CHECK_RC(atth_recording_info_at(rec, k, &key, &value), ATT_OK, NULL);
    if (strcmp(key, "license") == 0) has_license = strcmp(value, "CC-BY-4.0") == 0;
  }
  CHECK(has_license);
  CHECK_RC(atth_recording_info_at(rec, 9999, &key, &value), ATTH_E_NOT_FOUND, "out of range");
  CHECK_RC(atth_recording_output_rotation(rec, q0), ATT_OK, NULL);
  CHECK(q0[0] == 1 && q0[1] == 0 && q0[2] == 0 && q0[3] == 0);
  CHECK_RC(atth_recording_reference(rec, NULL, NULL), ATTH_E_NO_ESTIMATE, "no reference");
  for (k = 0; k < m; ++k) {
    if (strcmp(atth_metric_id(k), "total_rmse") == 0) total = k;
    if (strcmp(atth_metric_id(k), "heading_rmse") == 0) heading = k;
    if (strcmp(atth_metric_id(k), "inclination_rmse") == 0) inclination = k;
    CHECK(strcmp(atth_metric_unit(k), "deg") == 0);
  }
  CHECK(atth_metric_id(m) == NULL && total < m && heading < m && inclination < m && m <= 64);
  truth = malloc(4 * n * sizeof *truth);
  est = malloc(4 * n * sizeof *est);
  mask = malloc(n);
  CHECK_RC(atth_recording_copy(rec, NULL, NULL, NULL, NULL, NULL, truth, mask), ATT_OK, NULL);
  for (i = 0; i < n; ++i) {
    const double c = cos(5.0 * M_PI / 180.0), s = sin(5.0 * M_PI / 180.0); /* Rz(10 deg) */
    const double *g = truth + 4 * i;
    double *q = est + 4 * i;
    q[0] = c * g[0] - s * g[3];
    q[1] = c * g[1] - s * g[2];
    q[2] = c * g[2] + s * g[1];
    q[3] = c * g[3] + s * g[0];
    if (mask[i] && !isnan(g[0])) ++n_scored;
  }
  CHECK_RC(atth_recording_score(rec, truth, n, 0, values, 64, &scored), ATT_OK, NULL);
  CHECK(scored == n_scored && values[total] < 2e-6);
  CHECK_RC(atth_recording_score(rec, est, n, 0, values, 64, &scored), ATT_OK, NULL);
  CHECK(fabs(values[total] - 10.0) < 1e-9 && fabs(values[heading] - 10.0) < 1e-9 && values[inclination] < 2e-6);
  CHECK_RC(atth_recording_score(rec, est, n, 1, values, 64, &scored), ATT_OK, NULL);
  CHECK(values[total] < 2e-6); /* the constant offset removed */
  CHECK_RC(atth_recording_score(rec, est, n - 1, 0, values, 64, NULL), ATT_E_INVALID_ARG, "estimates for a recording");
  CHECK_RC(atth_recording_score(rec, est, n, 0, values, m - 1, NULL), ATT_E_INVALID_ARG, "capacity");
  free(truth);
  free(est);
  free(mask);
  atth_recording_free(rec);
  atth_recording_free(NULL);
  CHECK(atth_recording_size(NULL) == 0 && contains(atth_last_error(), "recording is NULL"));
  {
    char *json = (char *)1;
    CHECK_RC(atth_run_graph("/nonexistent/graph.yaml", NULL, 0, &json), ATT_E_INVALID_ARG, "/nonexistent/graph.yaml");
    CHECK(json == NULL);
    atth_free(NULL);
  }
}

int main(int argc, char **argv) {
  static const struct {
    const char *name;
    void (*fn)(void);
  } tests[] = {{"library_info", test_library_info},
               {"open_file_and_list", test_open_file_and_list},
               {"open_search_default", test_open_search_default},
               {"open_search_folders", test_open_search_folders},
               {"open_file_errors", test_open_file_errors},
               {"null_handles", test_null_handles},
               {"create_errors", test_create_errors},
               {"params", test_params},
               {"order_of_calls", test_order_of_calls},
               {"push_forms_agree", test_push_forms_agree},
               {"init", test_init},
               {"outputs_and_flags", test_outputs_and_flags},
               {"push_n_errors", test_push_n_errors},
               {"plugin_errors", test_plugin_errors},
               {"hostile_plugins", test_hostile_plugins},
               {"threads", test_threads},
               {"recordings", test_recordings}};
  size_t i;
  if (argc == 2 && strcmp(argv[1], "--list") == 0) {
    for (i = 0; i < sizeof tests / sizeof tests[0]; ++i) printf("%s\n", tests[i].name);
    return 0;
  }
  if (argc != 4) {
    fprintf(stderr, "usage: %s TEST PLUGIN_DIR TEST_PLUGIN_DIR | --list\n", argv[0]);
    return 2;
  }
  g_plugin_dir = argv[2];
  g_test_plugin_dir = argv[3];
  for (i = 0; i < sizeof tests / sizeof tests[0]; ++i) {
    if (strcmp(argv[1], tests[i].name) == 0) {
      tests[i].fn();
      if (g_failures) fprintf(stderr, "%s: %d check(s) failed\n", tests[i].name, g_failures);
      return g_failures ? 1 : 0;
    }
  }
  fprintf(stderr, "unknown test '%s'\n", argv[1]);
  return 2;
}
