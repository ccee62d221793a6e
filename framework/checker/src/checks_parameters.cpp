// Instance and parameter checks: create in every frame, parameters read back, ranges refused, runtime
// parameters changed while running.
#include <attitude/core/number_text.hpp>
#include <attitude/hosting/plugin_registry.hpp>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "checks_support.hpp"

namespace attitude::check_detail {

namespace {

std::vector<double> legal_values(const att_param_desc &p) {
  std::vector<double> v{p.min_value, p.max_value, p.default_value[0]};
  if (p.type == ATT_PARAM_ENUM)
    for (double k = p.min_value; k <= p.max_value; k += 1.0) v.push_back(k);
  return v;
}
std::vector<double> defaults(const att_param_desc &p) {
  return std::vector<double>(p.default_value, p.default_value + p.count);
}
bool same_values(const std::vector<double> &a, const std::vector<double> &b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](double x, double y) { return x == y; });
}
std::string values_text(const std::vector<double> &v) {
  std::string s;
  for (double x : v) s += (s.empty() ? "" : ", ") + format_number(x);
  return v.size() == 1 ? s : "[" + s + "]";
}

}  // namespace

std::string check_create(Ctx &c) {
  const att_filter_desc *d = c.d;
  { Instance a(c.L, d); }
  // NULL info (ENU, unknown rate).
  {
    att_filter *f = nullptr;
    char err[256] = "";
    const att_result r = c.L.lib->create(d->id, nullptr, &f, err, sizeof err);
    if (r != ATT_OK || !f)
      fail("create with info NULL returned " + code(r) + ": " + std::string(err, strnlen(err, sizeof err)));
    const std::string why = table_problem(f, d);
    if (!why.empty()) fail(why);
    const char *e = f->last_error(f);
    if (!e) fail("last_error() of a fresh instance returned NULL (must be \"\")");
    f->destroy(f);
  }
  // Unknown id, unknown world frame, NED without the capability.
  auto refused = [&](const std::string &id, uint32_t frame, const std::string &what) {
    const att_create_info ci = create_info(frame);
    att_filter *f = reinterpret_cast<att_filter *>(&c);  // not NULL: the plugin must set it to NULL
    char err[256];
    std::memset(err, 'x', sizeof err);
    const att_result r = c.L.lib->create(id.c_str(), &ci, &f, err, sizeof err);
    if (r == ATT_OK) {
      if (f && f != reinterpret_cast<att_filter *>(&c)) f->destroy(f);
      fail("create(" + what + ") succeeded, expected ATT_E_UNSUPPORTED");
    }
    if (r != ATT_E_UNSUPPORTED) fail("create(" + what + ") returned " + code(r) + ", expected ATT_E_UNSUPPORTED");
    if (f != nullptr) fail("create(" + what + ") failed but did not set *out to NULL");
    if (!std::memchr(err, '\0', sizeof err))
      fail("create(" + what + ") failed without a NUL-terminated message in the error buffer");
    if (err[0] == '\0') fail("create(" + what + ") failed with an empty message");
  };
  refused(std::string(d->id) + "x1", ATT_FRAME_ENU, std::string("'") + d->id + "x1'");
  refused(d->id, 7, "world_frame 7");
  std::string ned = "NED refused (no ATT_CAP_FRAME_NED)";
  if (d->capabilities & ATT_CAP_FRAME_NED) {
    Instance n(c.L, d, ATT_FRAME_NED);
    ned = "NED accepted";
  } else {
    refused(d->id, ATT_FRAME_NED, "world_frame NED without ATT_CAP_FRAME_NED");
  }
  // Several live instances, destroyed out of order.
  {
    auto a = std::make_unique<Instance>(c.L, d);
    auto b = std::make_unique<Instance>(c.L, d);
    auto e = std::make_unique<Instance>(c.L, d);
    b.reset();
    a.reset();
    e.reset();
  }
  return "instance table complete (info given and NULL); '" + std::string(d->id) +
         "x1' and world frame 7 refused with ATT_E_UNSUPPORTED; " + ned;
}

// The values every parameter must accept: min, max, default, and for enums every label.
std::string check_parameters(Ctx &c) {
  Instance f(c.L, c.d);
  std::size_t sets = 0;
  std::set<uint32_t> ids;
  for (uint32_t i = 0; i < c.d->param_count; ++i) {
    const att_param_desc &p = c.d->params[i];
    ids.insert(p.id);
    const std::vector<double> def = defaults(p);
    if (!same_values(f.get(p), def))
      fail(std::string("'") + p.key + "': a new instance reads " + values_text(f.get(p)) + ", not its default " +
           values_text(def));
    if (p.flags & ATT_PF_READONLY) {
      const att_result r = f.set(p.id, def);
      if (r >= 0) fail(std::string("'") + p.key + "' is read-only but set_param returned " + code(r));
      continue;
    }
    for (double v : legal_values(p)) {
      const std::vector<double> vals(p.count, v);
      const att_result r = f.set(p.id, vals);
      if (r != ATT_OK)
        fail(std::string("'") + p.key + "' = " + values_text(vals) + " (inside [min, max]) refused: " + code(r) + ": " +
             f.error());
      const std::vector<double> got = f.get(p);
      if (!same_values(got, vals))
        fail(std::string("'") + p.key + "': set " + values_text(vals) + ", get returned " + values_text(got));
      ++sets;
    }
    if (f.set(p.id, def) != ATT_OK) fail(std::string("'") + p.key + "': its default was refused: " + f.error());
    // Wrong count.
    std::vector<double> more(p.count + 1, def[0]);
    const att_result r = f.set(p.id, more);
    if (r != ATT_E_INVALID_ARG)
      fail(std::string("'") + p.key + "': set_param with count " + std::to_string(p.count + 1) + " returned " +
           code(r) + ", expected ATT_E_INVALID_ARG");
  }
  uint32_t unknown = 0;
  while (ids.count(unknown)) ++unknown;
  unknown += 1000;
  while (ids.count(unknown)) ++unknown;
  double v = 0;
  att_result r = f.raw()->set_param(f.raw(), unknown, &v, 1);
  if (r != ATT_E_UNSUPPORTED)
    fail("set_param of unknown id " + std::to_string(unknown) + " returned " + code(r) +
         ", expected ATT_E_UNSUPPORTED");
  if (f.error().empty()) fail("set_param of an unknown id failed with an empty last_error()");
  r = f.raw()->get_param(f.raw(), unknown, &v, 1);
  if (r != ATT_E_UNSUPPORTED)
    fail("get_param of unknown id " + std::to_string(unknown) + " returned " + code(r) +
         ", expected ATT_E_UNSUPPORTED");
  return std::to_string(c.d->param_count) + " parameter(s), " + std::to_string(sets) +
         " in-range values set and read back exactly; unknown id and wrong count refused";
}

std::string check_parameter_ranges(Ctx &c) {
  Instance f(c.L, c.d);
  std::size_t tried = 0;
  const double inf = std::numeric_limits<double>::infinity();
  for (uint32_t i = 0; i < c.d->param_count; ++i) {
    const att_param_desc &p = c.d->params[i];
    if (p.flags & ATT_PF_READONLY) continue;
    std::vector<double> bad{std::nextafter(p.min_value, -inf),
                            std::nextafter(p.max_value, inf),
                            p.min_value - 1.0,
                            p.max_value + 1.0,
                            std::numeric_limits<double>::quiet_NaN(),
                            inf,
                            -inf};
    if (p.type != ATT_PARAM_F64 && p.min_value + 0.5 <= p.max_value) bad.push_back(p.min_value + 0.5);
    const std::vector<double> def = defaults(p);
    for (double b : bad) {
      if (b >= p.min_value && b <= p.max_value && (p.type == ATT_PARAM_F64 || b == std::floor(b))) continue;
      std::vector<double> vals = def;
      vals.back() = b;
      const att_result r = f.set(p.id, vals);
      if (r != ATT_E_OUT_OF_RANGE)
        fail(std::string("'") + p.key + "' = " + values_text(vals) + " (range [" + format_number(p.min_value) + ", " +
             format_number(p.max_value) + "], " + param_type_name(p.type) + ") returned " + code(r) +
             ", expected ATT_E_OUT_OF_RANGE");
      if (f.error().empty()) fail(std::string("'") + p.key + "': refused with an empty last_error()");
      const std::vector<double> got = f.get(p);
      if (!same_values(got, def))
        fail(std::string("'") + p.key + "': a refused value changed it to " + values_text(got));
      ++tried;
    }
  }
  return std::to_string(tried) + " out-of-range or ill-typed values refused with ATT_E_OUT_OF_RANGE, values unchanged";
}

std::string check_runtime_parameters(Ctx &c) {
  Instance f(c.L, c.d);
  f.init();
  const auto &s = data().samples;
  run_updates(f, s, 0, 10);
  std::size_t runtime = 0, fixed = 0;
  for (uint32_t i = 0; i < c.d->param_count; ++i) {
    const att_param_desc &p = c.d->params[i];
    if (p.flags & ATT_PF_READONLY) continue;
    const std::vector<double> def = defaults(p);
    if (p.flags & ATT_PF_RUNTIME) {
      const std::vector<double> mx(p.count, p.max_value);
      for (const auto &v : {mx, def}) {
        const att_result r = f.set(p.id, v);
        if (r != ATT_OK)
          fail(std::string("runtime parameter '") + p.key + "' = " + values_text(v) +
               " refused after initialize(): " + code(r) + ": " + f.error());
        if (!same_values(f.get(p), v))
          fail(std::string("runtime parameter '") + p.key + "': set after initialize() but get returned " +
               values_text(f.get(p)));
      }
      ++runtime;
    } else {
      std::vector<double> other(p.count, def[0] == p.max_value ? p.min_value : p.max_value);
      for (const auto &v : {def, other}) {
        const att_result r = f.set(p.id, v);
        if (r != ATT_E_BAD_STATE)
          fail(std::string("parameter '") + p.key + "' (no ATT_PF_RUNTIME) = " + values_text(v) +
               " after initialize() returned " + code(r) + ", expected ATT_E_BAD_STATE");
        if (!same_values(f.get(p), def))
          fail(std::string("parameter '") + p.key + "' changed after initialize() although refused");
      }
      ++fixed;
    }
  }
  // Still refused after another initialize().
  f.init();
  for (uint32_t i = 0; i < c.d->param_count; ++i) {
    const att_param_desc &p = c.d->params[i];
    if ((p.flags & (ATT_PF_READONLY | ATT_PF_RUNTIME)) == 0 && f.set(p.id, defaults(p)) != ATT_E_BAD_STATE)
      fail(std::string("parameter '") + p.key + "' (no ATT_PF_RUNTIME) accepted after a second initialize()");
  }
  return std::to_string(fixed) + " construction-time parameter(s) refused with ATT_E_BAD_STATE, " +
         std::to_string(runtime) + " runtime parameter(s) accepted, after initialize()";
}

}  // namespace attitude::check_detail
