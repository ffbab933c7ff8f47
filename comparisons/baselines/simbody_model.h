// SPDX-License-Identifier: BSD-3-Clause
// The pendulum and the planar chain of comparisons/problems/ as Simbody systems: N bobs of mass
// m joined by massless rods of length l, the first to a pivot at the origin, gravity g along −y
// (the pendulum is the chain with N = 1), with the model's own m, l, g and N.
//
//   kCartesian: N particles (MobilizedBody::Translation of a point mass, q = its position in
//               Ground) and N Constraint::Rod — the Cartesian DAE dlm integrates, with a third
//               coordinate z that starts and stays at 0 (every rod force lies in the plane).
//   kPin:       N MobilizedBody::Pin about z, link i hinged at bob i − 1, its bob a point mass
//               at (0, −l, 0) in its frame; q_i is the angle relative to link i − 1, no
//               constraints.
//
// StateFrom and ToCartesian convert between Simbody's state and dlm's (x, y) (x = (p₁ₓ, p₁ᵧ, …),
// y likewise), so that dlm's errors and violations apply to both forms unchanged.
#ifndef DLM_COMPARISONS_BASELINES_SIMBODY_MODEL_H_
#define DLM_COMPARISONS_BASELINES_SIMBODY_MODEL_H_

#include <Simbody.h>

#include <vector>

#include "dlm/mechanical_system.h"

namespace dlm {

class SimbodyModel {
 public:
  enum class Form { kCartesian, kPin };

  // From a Pendulum or a Chain (Error(kIllInput) for any other model); `system` is read here
  // only. Builds the system and realizes its topology.
  SimbodyModel(const MechanicalSystem& system, Form form);
  SimbodyModel(const SimbodyModel&) = delete;
  SimbodyModel& operator=(const SimbodyModel&) = delete;

  const SimTK::MultibodySystem& system() const { return system_; }
  int links() const { return links_; }
  Form form() const { return form_; }

  // The default state at time t with the bobs at x moving with y. kPin: link i's angle is
  // θᵢ − θᵢ₋₁ with θᵢ = atan2(dₓ, −dᵧ), d = pᵢ − pᵢ₋₁, and its rate (dₓ ẇᵧ − dᵧ ẇₓ)/|d|² less
  // the parent's, w = yᵢ − yᵢ₋₁; Error(kIllInput) unless |d| = l and d·w = 0 to 1e-8 (a tree of
  // pins has no state off the constraints).
  SimTK::State StateFrom(double t, ConstVectorRef x, ConstVectorRef y) const;
  // The bobs' positions and velocities in the plane of a state realized to Stage::Velocity.
  void ToCartesian(const SimTK::State& state, VectorRef x, VectorRef y) const;

 private:
  int links_ = 0;
  double m_ = 0.0, l_ = 0.0, g_ = 0.0;
  Form form_;
  SimTK::MultibodySystem system_;
  SimTK::SimbodyMatterSubsystem matter_;
  SimTK::GeneralForceSubsystem forces_;
  std::vector<SimTK::MobilizedBody> bobs_;  // link i's body (kPin) or particle i (kCartesian)
};

}  // namespace dlm

#endif  // DLM_COMPARISONS_BASELINES_SIMBODY_MODEL_H_
