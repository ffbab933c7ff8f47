// SPDX-License-Identifier: BSD-3-Clause
// The pendulum and the chain as Simbody systems (simbody_model.h).
#include "baselines/simbody_model.h"

#include <cmath>
#include <sstream>

#include "dlm/error.h"
#include "problems/chain.h"
#include "problems/pendulum.h"

namespace dlm {
namespace {

struct ChainParameters {
  int links;
  double m, l, g;
};

ChainParameters ParametersOf(const MechanicalSystem& system) {
  if (const auto* p = dynamic_cast<const Pendulum*>(&system)) return {1, p->m(), p->l(), p->g()};
  if (const auto* c = dynamic_cast<const Chain*>(&system)) {
    return {c->links(), c->m(), c->l(), c->g()};
  }
  throw Error(ReturnCode::kIllInput,
              "the Simbody solvers model the pendulum and the chain only (--problem pendulum, "
              "--problem chain)");
}

}  // namespace

SimbodyModel::SimbodyModel(const MechanicalSystem& system, Form form)
    : form_(form), matter_(system_), forces_(system_) {
  const ChainParameters p = ParametersOf(system);
  links_ = p.links;
  m_ = p.m;
  l_ = p.l;
  g_ = p.g;
  using SimTK::Vec3;
  SimTK::Force::Gravity(forces_, matter_, Vec3(0, -g_, 0));
  bobs_.reserve(links_);
  if (form_ == Form::kCartesian) {
    // A point mass: no rotational inertia, three translations.
    const SimTK::Body::Rigid particle(SimTK::MassProperties(m_, Vec3(0), SimTK::Inertia(0)));
    for (int i = 0; i < links_; ++i) {
      bobs_.push_back(SimTK::MobilizedBody::Translation(matter_.updGround(), SimTK::Transform(),
                                                        particle, SimTK::Transform()));
      SimTK::MobilizedBody& inner = i == 0 ? matter_.updGround() : bobs_[i - 1];
      SimTK::Constraint::Rod(inner, Vec3(0), bobs_[i], Vec3(0), l_);
    }
  } else {
    // Link i: the frame at its hinge, the bob at (0, −l, 0); hinged at the parent's bob.
    const Vec3 bob(0, -l_, 0);
    const SimTK::Body::Rigid link(SimTK::MassProperties(m_, bob, SimTK::Inertia(bob, m_)));
    for (int i = 0; i < links_; ++i) {
      SimTK::MobilizedBody& parent = i == 0 ? matter_.updGround() : bobs_[i - 1];
      const SimTK::Transform hinge = i == 0 ? SimTK::Transform() : SimTK::Transform(bob);
      bobs_.push_back(SimTK::MobilizedBody::Pin(parent, hinge, link, SimTK::Transform()));
    }
  }
  system_.realizeTopology();
}

SimTK::State SimbodyModel::StateFrom(double t, ConstVectorRef x, ConstVectorRef y) const {
  if (x.size() != 2 * links_ || y.size() != 2 * links_) {
    std::ostringstream os;
    os << "the Simbody model has " << links_ << " bobs: x and y need " << 2 * links_
       << " entries, got " << x.size() << " and " << y.size();
    throw Error(ReturnCode::kIllInput, os.str());
  }
  SimTK::State state = system_.getDefaultState();
  state.setTime(t);
  double theta_parent = 0.0, rate_parent = 0.0;
  for (int i = 0; i < links_; ++i) {
    const SimTK::MobilizedBody& body = bobs_[i];
    if (form_ == Form::kCartesian) {
      for (int k = 0; k < 2; ++k) {
        body.setOneQ(state, k, x[2 * i + k]);
        body.setOneU(state, k, y[2 * i + k]);
      }
      continue;
    }
    const double dx = x[2 * i] - (i > 0 ? x[2 * i - 2] : 0.0);
    const double dy = x[2 * i + 1] - (i > 0 ? x[2 * i - 1] : 0.0);
    const double wx = y[2 * i] - (i > 0 ? y[2 * i - 2] : 0.0);
    const double wy = y[2 * i + 1] - (i > 0 ? y[2 * i - 1] : 0.0);
    const double length = std::hypot(dx, dy);
    const double along = (dx * wx + dy * wy) / length;
    if (std::abs(length - l_) > 1e-8 * l_ ||
        std::abs(along) > 1e-8 * std::max(1.0, std::hypot(wx, wy))) {
      std::ostringstream os;
      os << "simbody-pin: the start is off rod " << i << " (length " << length << " for l = " << l_
         << ", velocity along the rod " << along
         << "); a tree of pin joints has no state off the constraints: use simbody-cartesian";
      throw Error(ReturnCode::kIllInput, os.str());
    }
    const double theta = std::atan2(dx, -dy);
    const double rate = (dx * wy - dy * wx) / (length * length);
    body.setOneQ(state, 0, theta - theta_parent);
    body.setOneU(state, 0, rate - rate_parent);
    theta_parent = theta;
    rate_parent = rate;
  }
  return state;
}

void SimbodyModel::ToCartesian(const SimTK::State& state, VectorRef x, VectorRef y) const {
  const SimTK::Vec3 bob = form_ == Form::kPin ? SimTK::Vec3(0, -l_, 0) : SimTK::Vec3(0);
  for (int i = 0; i < links_; ++i) {
    const SimTK::Vec3 p = bobs_[i].findStationLocationInGround(state, bob);
    const SimTK::Vec3 v = bobs_[i].findStationVelocityInGround(state, bob);
    x[2 * i] = p[0];
    x[2 * i + 1] = p[1];
    y[2 * i] = v[0];
    y[2 * i + 1] = v[1];
  }
}

}  // namespace dlm
