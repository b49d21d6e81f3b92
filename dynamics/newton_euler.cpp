#include "dynamics/newton_euler.h"

#include <cmath>

#include "core/error.h"

namespace sagitta::dynamics {

void ValidateChain(const ChainInput& in) {
  const std::size_t n = in.time_s.size();
  SAGITTA_CHECK(!in.segments.empty(), "chain has no segments");
  SAGITTA_CHECK(in.segments.size() <= 4, "chain has more than 4 segments");
  SAGITTA_CHECK(in.foot_load.size() == n, "foot_load size ", in.foot_load.size(), " != ", n);
  for (const SegmentTrack& s : in.segments) {
    SAGITTA_CHECK(s.frames.size() == n, "segment ", s.name, " has ", s.frames.size(), " frames, ",
                  "expected ", n);
    if (!(s.mass_kg >= 0.0) || !std::isfinite(s.mass_kg)) {
      throw InputError(Cat("segment ", s.name, ": mass_kg = ", s.mass_kg, ": must be >= 0"));
    }
    if (!(s.inertia_kgm2 >= 0.0) || !std::isfinite(s.inertia_kgm2)) {
      throw InputError(
          Cat("segment ", s.name, ": inertia_kgm2 = ", s.inertia_kgm2, ": must be >= 0"));
    }
    for (std::size_t i = 0; i < n; ++i) {
      const SegmentState& f = s.frames[i];
      SAGITTA_CHECK(f.com.allFinite() && f.com_acc.allFinite() && f.proximal.allFinite() &&
                        f.distal.allFinite() && std::isfinite(f.alpha) && std::isfinite(f.omega),
                    "segment ", s.name, " frame ", i, " has a non-finite value");
    }
  }
}

ChainLoads NewtonEulerFootUp(const ChainInput& in) {
  ValidateChain(in);
  const std::size_t n = in.time_s.size();
  const std::size_t nseg = in.segments.size();
  const bool has_hat = in.segments.back().name == "hat";
  const std::size_t njoints = has_hat ? nseg - 1 : nseg;
  const Vec2 g(0.0, -in.gravity);

  ChainLoads out;
  out.joints.assign(njoints, std::vector<JointLoad>(n));
  if (has_hat) out.hat_residual.resize(n);

  for (std::size_t i = 0; i < n; ++i) {
    // Load applied to the current segment at its distal end, expressed as force and moment about
    // the origin (so no application point is needed): for the foot, the ground load.
    Vec2 fd = in.foot_load[i].force;
    double md0 = in.foot_load[i].moment_origin;
    for (std::size_t k = 0; k < nseg; ++k) {
      const SegmentTrack& seg = in.segments[k];
      const SegmentState& s = seg.frames[i];
      // Newton: m a = R_p + F_d + m g.
      const Vec2 rp = seg.mass_kg * (s.com_acc - g) - fd;
      // Euler about the CM: I α = M_p + (p − c) × R_p + (M_d0 − c × F_d).
      const double md_cm = md0 - Cross(s.com, fd);
      const double mp = seg.inertia_kgm2 * s.alpha - Cross(s.proximal - s.com, rp) - md_cm;
      if (k < njoints) {
        out.joints[k][i] = JointLoad{rp, mp};
        // Reaction on the next segment up at its distal joint (this joint): −R_p, −M_p, at p.
        fd = -rp;
        md0 = -mp + Cross(s.proximal, -rp);
      } else {
        // ½HAT: the unbalanced load the rest of the body applies, about its CM.
        out.hat_residual[i] = JointLoad{rp, seg.inertia_kgm2 * s.alpha - md_cm};
      }
    }
  }
  return out;
}

}  // namespace sagitta::dynamics
