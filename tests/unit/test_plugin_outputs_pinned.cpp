// Every project filter's outputs, bit for bit, on deterministic synthetic inputs: a regression pin for
// refactorings that must not change any result (the SDK helpers of issue 14). Each case runs one filter in
// one world frame, from the data or from a given attitude (with covariance and field), over a recording that
// exercises the paths the filters share: rotation, noise, gyro bias, an external acceleration, a magnet, and
// samples whose gyro, accelerometer or magnetometer is missing. The hash is FNV-1a over every output's
// status, valid bits, quaternion and (where valid) covariance and gyro bias.
//
// The pinned values are the outputs of the code as it was before the refactoring (commit 6401379); they
// are a record of behaviour, not a correctness claim (the per-filter tests hold those). A deliberate
// change of a filter's results updates its line here, said so in the commit. The values were recorded
// with GCC (Release, x86-64 SSE2, no -ffast-math, no FMA contraction); IEEE double arithmetic should give
// the same bits under another compiler with the same settings, but a compiler whose results differ
// shows here first: renaudin's NED cases do (see compiler_dependent()).
#include <attitude/core/synthetic.hpp>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>

#include "support.hpp"

using namespace attitude;
using namespace attitude::test;

namespace {

uint64_t fnv1a(uint64_t h, const void *data, std::size_t n) {
  const auto *p = static_cast<const unsigned char *>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  return h;
}

uint64_t hash_outputs(const std::vector<att_output> &outs) {
  uint64_t h = 14695981039346656037ull;
  for (const att_output &o : outs) {
    h = fnv1a(h, &o.status, sizeof o.status);
    h = fnv1a(h, &o.valid, sizeof o.valid);
    if (o.valid & ATT_O_ATTITUDE) {
      const double q[4] = {o.q.w, o.q.x, o.q.y, o.q.z};
      h = fnv1a(h, q, sizeof q);
    }
    if (o.valid & ATT_O_COVARIANCE) h = fnv1a(h, o.cov, sizeof o.cov);
    if (o.valid & ATT_O_GYRO_BIAS) {
      const double b[3] = {o.gyro_bias.x, o.gyro_bias.y, o.gyro_bias.z};
      h = fnv1a(h, b, sizeof b);
    }
  }
  return h;
}

Recording pinned_recording(bool with_mag) {
  SyntheticSpec spec;
  spec.q0 = from_euler_zyx(0.7, 0.2, -0.1);
  spec.segments = {{2.0, Vec3(0, 0, 0)}, {3.0, Vec3(0.3, -0.2, 0.9)}, {2.0, Vec3(-1.5, 0.4, 0.2)},
                   {1.0, Vec3(0, 0, 0)}, {3.0, Vec3(0.1, 1.1, -0.6)}, {2.0, Vec3(0, 0, 0)}};
  spec.gyro_noise = 0.01;
  spec.accel_noise = 0.08;
  spec.mag_noise = 0.6;
  spec.gyro_bias = Vec3(0.004, -0.003, 0.002);
  spec.external_accel = [](double t) { return (t > 5.0 && t < 6.0) ? Vec3(2.0, -1.0, 0.5) : Vec3::Zero(); };
  spec.mag_disturbance = [](double t) { return (t > 9.0 && t < 10.0) ? Vec3(60.0, -40.0, 30.0) : Vec3::Zero(); };
  spec.seed = 14;
  spec.with_mag = with_mag;
  Recording r = synthesize(spec);
  // Gaps: a few samples without gyro, without accelerometer, and (with a magnetometer) without it.
  for (std::size_t i = 150; i < r.samples.size(); i += 97) r.samples[i].valid &= ~uint32_t(ATT_S_GYRO);
  for (std::size_t i = 170; i < r.samples.size(); i += 89) r.samples[i].valid &= ~uint32_t(ATT_S_ACCEL);
  for (std::size_t i = 190; i < r.samples.size(); i += 83) r.samples[i].valid &= ~uint32_t(ATT_S_MAG);
  return r;
}

// The pinned hashes, by "<filter> <frame> <start> <stream>[ <params>]".
const std::map<std::string, uint64_t> &pinned() {
  static const std::map<std::string, uint64_t> m = {
      {"c_complementary enu data mag", 0xdef93f050240ebcaull},
      {"c_complementary enu data nomag", 0xdef93f050240ebcaull},
      {"c_complementary enu given mag", 0x75733eb65503b89eull},
      {"c_complementary enu given nomag", 0x75733eb65503b89eull},
      {"choukroun enu data mag", 0xa828b3cd1f8d30bbull},
      {"choukroun enu data nomag", 0xd5f555260c81d114ull},
      {"choukroun enu given mag", 0x085d1250700a1809ull},
      {"choukroun enu given nomag", 0x7c57c8e57f27af3full},
      {"choukroun ned data mag", 0xfc0875ecec4bd4aeull},
      {"choukroun ned data nomag", 0xad09b984df86f468ull},
      {"choukroun ned given mag", 0x3c312b56b4a62d44ull},
      {"choukroun ned given nomag", 0xcee1c5fc12cea02cull},
      {"ekf enu data mag", 0x2c5fdc690d5a0b80ull},
      {"ekf enu data nomag", 0x82cc6b1f9488a11dull},
      {"ekf enu given mag", 0x56408e24bc138628ull},
      {"ekf enu given nomag", 0x730351e169857b32ull},
      {"ekf ned data mag", 0x5d0df4374a5194ddull},
      {"ekf ned data nomag", 0xffe588afb4b3a252ull},
      {"ekf ned given mag", 0xf8b83bb623701cc6ull},
      {"ekf ned given nomag", 0xbce25cba66147d92ull},
      {"fourati enu data mag", 0xdcf6db76b850fb2full},
      {"fourati enu data nomag", 0xe10eff22a8b2cbccull},
      {"fourati enu given mag", 0xeec61f299fc58d07ull},
      {"fourati enu given nomag", 0x3a821926214f1be6ull},
      {"fourati ned data mag", 0x902d17e73274140bull},
      {"fourati ned data nomag", 0x3989162e35c285d2ull},
      {"fourati ned given mag", 0x83369d2a2158dd95ull},
      {"fourati ned given nomag", 0x831b003167e34dfaull},
      {"gyro enu data mag", 0xb1108a41a3ce669cull},
      {"gyro enu data nomag", 0x8e4d712f6d9e0260ull},
      {"gyro enu given mag", 0x5e29031eac310f0bull},
      {"gyro enu given nomag", 0x5e29031eac310f0bull},
      {"gyro ned data mag", 0xa2abbad421b0453eull},
      {"gyro ned data nomag", 0xe8f432363ee5b940ull},
      {"gyro ned given mag", 0xe4178917c08b086full},
      {"gyro ned given nomag", 0xe4178917c08b086full},
      {"madgwick enu data mag", 0xc91f6620eebaafb2ull},
      {"madgwick enu data nomag", 0x985d4bb52faaff4eull},
      {"madgwick enu given mag", 0x4dcbca2e20de0f4eull},
      {"madgwick enu given nomag", 0x0f73560553780232ull},
      {"madgwick ned data mag", 0x4f33d3cd6d0aafe2ull},
      {"madgwick ned data nomag", 0x5720dae95e01193aull},
      {"madgwick ned given mag", 0xfe6b0ae0dfb4e31bull},
      {"madgwick ned given nomag", 0x9390f822542731cbull},
      {"mahony enu data mag", 0xad40a991bd9b8fadull},
      {"mahony enu data nomag", 0x563a95270ba8ae03ull},
      {"mahony enu given mag", 0xbd279412ff331e13ull},
      {"mahony enu given nomag", 0x2a524609596a8287ull},
      {"mahony ned data mag", 0x759373f3d108b556ull},
      {"mahony ned data nomag", 0x61e8de64ee38895cull},
      {"mahony ned given mag", 0x67f856f40adcd93bull},
      {"mahony ned given nomag", 0x4e32e72a578d1899ull},
      {"martin enu data mag", 0x71bf56a081b7447bull},
      {"martin enu data nomag", 0xfe215d38d0e26c77ull},
      {"martin enu given mag", 0x8835e0e1d193908eull},
      {"martin enu given nomag", 0xff1a7bf8bd6afd83ull},
      {"martin ned data mag", 0x649daae1e9e54b39ull},
      {"martin ned data nomag", 0x80eccb0319d74787ull},
      {"martin ned given mag", 0x9e6ba7e43fff95e8ull},
      {"martin ned given nomag", 0xb03878dc8eb53eb8ull},
      {"mekf enu data mag", 0xb3785d2287535e91ull},
      {"mekf enu data nomag", 0xb87560be433381e1ull},
      {"mekf enu given mag", 0xd662a7c8643268e2ull},
      {"mekf enu given nomag", 0xfee42089e8117f31ull},
      {"mekf ned data mag", 0x206fc18a6bd7c228ull},
      {"mekf ned data nomag", 0x47f3ac3777791518ull},
      {"mekf ned given mag", 0x5c181575a2562479ull},
      {"mekf ned given nomag", 0xabb42f93a664ec66ull},
      {"renaudin enu data mag", 0xd1845f453fe837a8ull},
      {"renaudin enu data nomag", 0xb2034fb2da56c4a4ull},
      {"renaudin enu given mag", 0x4007a0f3759339f8ull},
      {"renaudin enu given nomag", 0xe9697ca9461adaf6ull},
      {"renaudin ned data mag", 0xca77a596bedaf71aull},
      {"renaudin ned data nomag", 0x8cbad10106b5466cull},
      {"renaudin ned given mag", 0x8eef6df5bf232bceull},
      {"renaudin ned given nomag", 0x8b2272edc64bde9cull},
      {"robust enu data mag", 0x430be03909feab6cull},
      {"robust enu data nomag", 0x6a024891f6fd77f3ull},
      {"robust enu given mag", 0xf4d8a7cda517340cull},
      {"robust enu given nomag", 0xa9dd9aa37a449965ull},
      {"robust ned data mag", 0xe4c6034e0b4528c0ull},
      {"robust ned data nomag", 0x4c0a6630492d5972ull},
      {"robust ned given mag", 0xf57c2ce61a6e3d12ull},
      {"robust ned given nomag", 0x728ccfa84d0625f4ull},
      {"robust enu data mag hard_iron_prior=0", 0xc9f4169c2174ff8cull},
      {"robust enu data nomag hard_iron_prior=0", 0xac1cfbf1674c61e9ull},
      {"robust enu given mag hard_iron_prior=0", 0xfe493bf25a0940f7ull},
      {"robust enu given nomag hard_iron_prior=0", 0x402a6a78578782d1ull},
      {"robust ned data mag hard_iron_prior=0", 0xe8b9e7f24b56bfedull},
      {"robust ned data nomag hard_iron_prior=0", 0x5813e34814477ee7ull},
      {"robust ned given mag hard_iron_prior=0", 0x6c6d305dfe23a292ull},
      {"robust ned given nomag hard_iron_prior=0", 0x3b978793cccf89dbull},
      {"robust enu data mag bias_max_rate=0.2", 0xc28cdfe49d5a30b6ull},
      {"robust enu data nomag bias_max_rate=0.2", 0xf3bbe6c4dec71dcbull},
      {"robust enu given mag bias_max_rate=0.2", 0xdb23b133180babd1ull},
      {"robust enu given nomag bias_max_rate=0.2", 0xfad27a91db153cbbull},
      {"robust ned data mag bias_max_rate=0.2", 0x6cb603a7cfdaa72full},
      {"robust ned data nomag bias_max_rate=0.2", 0x2e0de27008e032eaull},
      {"robust ned given mag bias_max_rate=0.2", 0xeec03c0f5f42e7f6ull},
      {"robust ned given nomag bias_max_rate=0.2", 0x03b73064a476dd02ull},
      {"robust enu data mag mag_reject_noise=0", 0x47f618136a971ae6ull},
      {"robust enu data nomag mag_reject_noise=0", 0xf3bbe6c4dec71dcbull},
      {"robust enu given mag mag_reject_noise=0", 0xc08d97c886e85faaull},
      {"robust enu given nomag mag_reject_noise=0", 0xfad27a91db153cbbull},
      {"robust ned data mag mag_reject_noise=0", 0xf50a492f6d7f5f5eull},
      {"robust ned data nomag mag_reject_noise=0", 0x2e0de27008e032eaull},
      {"robust ned given mag mag_reject_noise=0", 0x659e35089a99daa9ull},
      {"robust ned given nomag mag_reject_noise=0", 0x03b73064a476dd02ull},
      {"robust enu data mag update_every=0", 0xb24af6616047c12bull},
      {"robust enu data nomag update_every=0", 0xbff82ccfe4c477c7ull},
      {"robust enu given mag update_every=0", 0x56a44fe905c5fa98ull},
      {"robust enu given nomag update_every=0", 0xb694a3e98bb2035eull},
      {"robust ned data mag update_every=0", 0xa4cef7e11ec53c44ull},
      {"robust ned data nomag update_every=0", 0x30ea0421991adf1bull},
      {"robust ned given mag update_every=0", 0xa310ab7c36815e97ull},
      {"robust ned given nomag update_every=0", 0x3aed8c43661a91acull},
      {"robust-smoother enu data mag", 0xc64fd461c4590ba1ull},
      {"robust-smoother enu data nomag", 0xd7dcc0e4ef4d9ec1ull},
      {"robust-smoother enu given mag", 0xf6e3111ca4a8b4c9ull},
      {"robust-smoother enu given nomag", 0x4db2575ed75497ceull},
      {"robust-smoother ned data mag", 0x651ba6b3e7476d5bull},
      {"robust-smoother ned data nomag", 0x3a0f9ab4b5f4fff4ull},
      {"robust-smoother ned given mag", 0x61249651756ec4caull},
      {"robust-smoother ned given nomag", 0x6e26dbff71776aa0ull},
      {"triad enu data mag", 0x773c69019db5abcbull},
      {"triad enu data nomag", 0xed907ce04f57301full},
      {"triad enu given mag", 0x773c69019db5abcbull},
      {"triad enu given nomag", 0x896691d283b61752ull},
      {"triad ned data mag", 0x0c6f5c474f85621full},
      {"triad ned data nomag", 0xed907ce04f57301full},
      {"triad ned given mag", 0x0c6f5c474f85621full},
      {"triad ned given nomag", 0x490c8615cb7b872eull},
      {"vqf enu data mag", 0x6fabe633c711599cull},
      {"vqf enu data nomag", 0xefedb8b7a619a1aeull},
      {"vqf enu given mag", 0xcd6270c212f26f1bull},
      {"vqf enu given nomag", 0x8844a636964be06cull},
      {"vqf ned data mag", 0x0ab663877311a32aull},
      {"vqf ned data nomag", 0xd340090e549bd7deull},
      {"vqf ned given mag", 0x82dbba5566808132ull},
      {"vqf ned given nomag", 0xf31e601094247992ull},
      {"ekf enu data mag propagation=exact", 0xfa85a2365931b794ull},
      {"ekf enu data nomag propagation=exact", 0xae15c87975393fb3ull},
      {"ekf enu given mag propagation=exact", 0x641ae0bb61938b41ull},
      {"ekf enu given nomag propagation=exact", 0x2013bd688cee2631ull},
      {"ekf ned data mag propagation=exact", 0xa30c2fd178b74b73ull},
      {"ekf ned data nomag propagation=exact", 0x1d29f95fb7f87ffaull},
      {"ekf ned given mag propagation=exact", 0xdc87fe3acec0bce6ull},
      {"ekf ned given nomag propagation=exact", 0xe29417adef45d49aull},
      {"ekf enu data mag propagation=first_order_raw,jacobian=long", 0x5d6ea29e564888d1ull},
      {"ekf enu data nomag propagation=first_order_raw,jacobian=long", 0x49f3f885fc1a09c4ull},
      {"ekf enu given mag propagation=first_order_raw,jacobian=long", 0x13214d1ef5e2ab66ull},
      {"ekf enu given nomag propagation=first_order_raw,jacobian=long", 0x93b5f0164f4bb16dull},
      {"ekf ned data mag propagation=first_order_raw,jacobian=long", 0x2db5a888cc5fdd17ull},
      {"ekf ned data nomag propagation=first_order_raw,jacobian=long", 0xcc3ead26dc207d70ull},
      {"ekf ned given mag propagation=first_order_raw,jacobian=long", 0x4c0b088bf251b439ull},
      {"ekf ned given nomag propagation=first_order_raw,jacobian=long", 0xc209e6c17c361d81ull},
      {"ekf enu data mag residual=es", 0x3158d6cec7bbcd39ull},
      {"ekf enu data nomag residual=es", 0x326a69591c1e2ddaull},
      {"ekf enu given mag residual=es", 0x7a9e06362b6b4155ull},
      {"ekf enu given nomag residual=es", 0xae6c26b2fba920b7ull},
      {"ekf ned data mag residual=es", 0x7d29286fd1997f9bull},
      {"ekf ned data nomag residual=es", 0x634d86b915c32cadull},
      {"ekf ned given mag residual=es", 0xe23367aaaa49faa4ull},
      {"ekf ned given nomag residual=es", 0xb817ead0c1c28884ull},
      {"choukroun enu data mag process_noise=continuous", 0xa828b3cd1f8d30bbull},
      {"choukroun enu data nomag process_noise=continuous", 0xd5f555260c81d114ull},
      {"choukroun enu given mag process_noise=continuous", 0x085d1250700a1809ull},
      {"choukroun enu given nomag process_noise=continuous", 0x7c57c8e57f27af3full},
      {"choukroun ned data mag process_noise=continuous", 0xfc0875ecec4bd4aeull},
      {"choukroun ned data nomag process_noise=continuous", 0xad09b984df86f468ull},
      {"choukroun ned given mag process_noise=continuous", 0x3c312b56b4a62d44ull},
      {"choukroun ned given nomag process_noise=continuous", 0xcee1c5fc12cea02cull},
      {"choukroun enu data mag pseudo_measurement=projected", 0x048aeffae0268269ull},
      {"choukroun enu data nomag pseudo_measurement=projected", 0x59b4eb63e50239ceull},
      {"choukroun enu given mag pseudo_measurement=projected", 0x2caa4d36a9c35fc6ull},
      {"choukroun enu given nomag pseudo_measurement=projected", 0x0c75575de8501042ull},
      {"choukroun ned data mag pseudo_measurement=projected", 0x8f0674623f06effaull},
      {"choukroun ned data nomag pseudo_measurement=projected", 0x17a5db58b7b5465dull},
      {"choukroun ned given mag pseudo_measurement=projected", 0xd7e2d2bb72d59b47ull},
      {"choukroun ned given nomag pseudo_measurement=projected", 0x890087d558056627ull},
  };
  return m;
}

// The hashes are GCC's (x86-64, the Release build). renaudin converts its NED covariances through its own
// rotation matrix of q_ned_from_enu, whose entries are 1 + 2^-52 rather than 1, and its four NED cases hash
// differently under Clang -O1 already; in the sanitizer build (Clang -O1 with AddressSanitizer and
// UndefinedBehaviorSanitizer) 132 of the 140 differ (measured), the compilers rounding Eigen's kernels
// differently. So they are asserted in GCC builds only: tools/bootstrap.sh test runs this case in its
// Release step, `quick` in its build.
bool compiler_dependent(const std::string &key) {
#if defined(__clang__)
  (void)key;
  return true;
#else
  (void)key;
  return false;
#endif
}

struct Variant {
  std::string filter;
  std::map<std::string, double> params;
  std::string label;
};

}  // namespace

TEST_CASE("every project filter's outputs are pinned bit for bit on synthetic input", "[filter][pinned]") {
  const Recording with_mag = pinned_recording(true), without_mag = pinned_recording(false);
  const Quat q0 = from_euler_zyx(0.65, 0.25, -0.05);  // near the truth, not at it

  std::vector<Variant> variants;
  for (const auto &f : plugins().filters()) {
    if (f.desc->capabilities & ATT_CAP_USES_DEVICE_ATTITUDE) continue;  // no device attitude here
    variants.push_back({f.desc->id, {}, ""});
  }
  // The alternatives of the filters whose update has several paths.
  variants.push_back({"ekf", {{"propagation", 1}}, "propagation=exact"});
  variants.push_back({"ekf", {{"propagation", 2}, {"jacobian", 1}}, "propagation=first_order_raw,jacobian=long"});
  variants.push_back({"ekf", {{"residual", 1}}, "residual=es"});
  variants.push_back({"choukroun", {{"process_noise", 1}}, "process_noise=continuous"});
  variants.push_back({"choukroun", {{"pseudo_measurement", 1}}, "pseudo_measurement=projected"});
  // robust with its measurement updates at every sample (its default before update_every 0.02 s) and no heading
  // random walk while the field is rejected (its default before mag_reject_noise 0.03): the hashes of that
  // code, unchanged; with update_every 0.02 s alone (the defaults before mag_reject_noise); and with the
  // defaults before the bias was learnt in motion (bias_max_rate 0.2, init_attitude_sigma 0.1, mag_clip 0.7); and
  // with the defaults before the online hard-iron estimate (hard_iron_prior 0, and the noise inflations chosen
  // with it at their earlier acc_inflation 0.5, mag_inflation 25). Each carries the earlier values too (the hard
  // iron off in all of them), so that its hashes stay the ones recorded then.
  const std::map<std::string, double> before_bias = {{"bias_max_rate", 0.2}, {"init_attitude_sigma", 0.1},
                                                     {"mag_clip", 0.7},      {"hard_iron_prior", 0.0},
                                                     {"acc_inflation", 0.5}, {"mag_inflation", 25.0}};
  auto with_before_bias = [&](std::map<std::string, double> p) {
    p.insert(before_bias.begin(), before_bias.end());
    return p;
  };
  variants.push_back({"robust", with_before_bias({{"update_every", 0}, {"mag_reject_noise", 0}}), "update_every=0"});
  variants.push_back({"robust", with_before_bias({{"mag_reject_noise", 0}}), "mag_reject_noise=0"});
  variants.push_back({"robust", before_bias, "bias_max_rate=0.2"});
  variants.push_back(
      {"robust", {{"hard_iron_prior", 0.0}, {"acc_inflation", 0.5}, {"mag_inflation", 25.0}}, "hard_iron_prior=0"});

  int checked = 0, missing = 0, skipped = 0;
  for (const Variant &v : variants) {
    const FilterEntry &entry = filter(v.filter);
    for (const uint32_t frame : {uint32_t(ATT_FRAME_ENU), uint32_t(ATT_FRAME_NED)}) {
      if (frame == ATT_FRAME_NED && !(entry.desc->capabilities & ATT_CAP_FRAME_NED)) continue;
      for (const bool given : {false, true}) {
        for (const bool mag : {true, false}) {
          att_init_info init = make_init_info();
          if (given) {
            // q0, covariance and field in the run's world frame (NED: the rotation of the ENU values).
            const Quat ned_from_enu(0.0, std::sqrt(0.5), std::sqrt(0.5), 0.0);
            const Quat q = frame == ATT_FRAME_NED ? ned_from_enu * q0 : q0;
            Vec3 field(0.0, 22.0, -41.0);
            if (frame == ATT_FRAME_NED) field = ned_from_enu * field;
            init.valid = ATT_I_ATTITUDE | ATT_I_COVARIANCE | ATT_I_MAG_REF;
            init.q0 = to_att(q.normalized());
            const double c[9] = {0.004, 0.0005, 0.0, 0.0005, 0.003, 0.0002, 0.0, 0.0002, 0.02};
            std::memcpy(init.cov0, c, sizeof c);
            init.mag_ref = {field.x(), field.y(), field.z()};
          }
          const std::string key = v.filter + (frame == ATT_FRAME_NED ? " ned" : " enu") + (given ? " given" : " data") +
                                  (mag ? " mag" : " nomag") + (v.label.empty() ? "" : " " + v.label);
          INFO(key);
          FilterInstance f = make_filter(v.filter, v.params, frame);
          std::vector<att_output> outs;
          run_filter(f, mag ? with_mag : without_mag, &init, &outs);
          const uint64_t h = hash_outputs(outs);
          if (compiler_dependent(key)) {
            ++skipped;
            continue;
          }
          const auto it = pinned().find(key);
          if (it == pinned().end()) {
            std::printf("      {\"%s\", 0x%016llxull},\n", key.c_str(), static_cast<unsigned long long>(h));
            ++missing;
            continue;
          }
          CHECK(h == it->second);
          ++checked;
        }
      }
    }
  }
  if (skipped) WARN(skipped << " pinned cases not asserted: their hashes are GCC's (see compiler_dependent)");
  CHECK(missing == 0);
  CHECK(checked + skipped == static_cast<int>(pinned().size()));
}
