// attitude/plugin_frame.hpp: the world-frame adapter. A filter computes in one frame of its own (ENU
// here: x east, y north, z up) and the host asks for ENU or NED (ATT_FRAME_*, in CreateContext). A
// WorldFrame converts at the edges: what initialize() is given (attitude, field) on the way in, the
// attitude on the way out. The conversions are exact rotations by q_ned_from_enu (a half-turn about the
// north-east diagonal), so an ENU filter's NED output is the rotation of its ENU output, bit for bit.
// (Covariances: attitude/plugin_eigen.hpp, cov_to_enu / cov_from_enu.)
//
//   explicit MyFilter(const sdk::CreateContext &ctx) : world_(ctx.world_frame) {}
//   ... state.q = world_.to_enu(pm::q4(init.q0));            // initialize()
//   ... out.q = pm::to_att(world_.from_enu(state.q));        // update()
#ifndef ATTITUDE_PLUGIN_FRAME_HPP
#define ATTITUDE_PLUGIN_FRAME_HPP

#include <attitude/plugin.h>

#include <attitude/plugin_math.hpp>
#include <cstdint>

namespace attitude::sdk {

class WorldFrame {
 public:
  explicit WorldFrame(uint32_t world_frame) : frame_(world_frame) {}

  uint32_t id() const { return frame_; }  // ATT_FRAME_ENU or ATT_FRAME_NED
  bool ned() const { return frame_ == ATT_FRAME_NED; }

  // q_world_from_body <-> q_enu_from_body.
  pm::Q to_enu(const pm::Q &q) const { return ned() ? pm::conj(pm::q_ned_from_enu()) * q : q; }
  pm::Q from_enu(const pm::Q &q) const { return ned() ? pm::q_ned_from_enu() * q : q; }
  // A world-frame vector (e.g. the given field, ATT_I_MAG_REF) <-> its ENU coordinates.
  pm::V3 to_enu(const pm::V3 &v) const { return ned() ? pm::rotate(pm::conj(pm::q_ned_from_enu()), v) : v; }
  pm::V3 from_enu(const pm::V3 &v) const { return ned() ? pm::rotate(pm::q_ned_from_enu(), v) : v; }

 private:
  uint32_t frame_;
};

}  // namespace attitude::sdk

#endif  // ATTITUDE_PLUGIN_FRAME_HPP
