// SPDX-License-Identifier: BSD-3-Clause
// Andrews' squeezing mechanism: mass matrix, forces, energy and the registry entry.
#include "problems/andrews.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "dlm/error.h"

namespace dlm {

const std::array<double, 7> kAndrewsQ0 = {
    -0.0617138900142764496358948458001, 0.0,
    0.455279819163070380255912382449,   0.222668390165885884674473185609,
    0.487364979543842550225598953530,   -0.222668390165885884674473185609,
    1.23054744454982119249735015568};
const std::array<double, 7> kAndrewsQddot0 = {
    14222.4439199541138705911625887, -10666.8329399655854029433719415, 0.0, 0.0, 0.0, 0.0, 0.0};
const std::array<double, 6> kAndrewsLambda0Collection = {
    98.5668703962410896057654982170, -6.12268834425566265503114393122, 0.0, 0.0, 0.0, 0.0};

Andrews::Andrews(const AndrewsParameters& p) : AutoDiffMechanicalSystem(7, 6), p_(p) {
  const double positive[] = {p.m1, p.m2, p.m3, p.m4, p.m5, p.m6, p.m7, p.I1,
                             p.I2, p.I3, p.I4, p.I5, p.I6, p.I7, p.c0};
  bool ok = std::isfinite(p.mom);
  for (double v : positive) ok = ok && v > 0.0 && std::isfinite(v);
  if (!ok) {
    std::ostringstream os;
    os << "andrews: expected positive finite masses, inertias and c0 and a finite mom; got c0 = "
       << p.c0 << ", mom = " << p.mom;
    throw Error(ReturnCode::kIllInput, os.str());
  }
}

void Andrews::Mass(double, ConstVectorRef q, MatrixRef M) const {
  const double cTheta = std::cos(q[1]), sPhi = std::sin(q[3]), sOmega = std::sin(q[5]);
  const double eea = p_.e - p_.ea, zffa = p_.zf - p_.fa;
  M.setZero();
  M(0, 0) = p_.m1 * p_.ra * p_.ra +
            p_.m2 * (p_.rr * p_.rr - 2.0 * p_.da * p_.rr * cTheta + p_.da * p_.da) + p_.I1 + p_.I2;
  M(0, 1) = M(1, 0) = p_.m2 * (p_.da * p_.da - p_.da * p_.rr * cTheta) + p_.I2;
  M(1, 1) = p_.m2 * p_.da * p_.da + p_.I2;
  M(2, 2) = p_.m3 * (p_.sa * p_.sa + p_.sb * p_.sb) + p_.I3;
  M(3, 3) = p_.m4 * eea * eea + p_.I4;
  M(3, 4) = M(4, 3) = p_.m4 * (eea * eea + p_.zt * eea * sPhi) + p_.I4;
  M(4, 4) = p_.m4 * (p_.zt * p_.zt + 2.0 * p_.zt * eea * sPhi + eea * eea) +
            p_.m5 * (p_.ta * p_.ta + p_.tb * p_.tb) + p_.I4 + p_.I5;
  M(5, 5) = p_.m6 * zffa * zffa + p_.I6;
  M(5, 6) = M(6, 5) = p_.m6 * (zffa * zffa - p_.u * zffa * sOmega) + p_.I6;
  M(6, 6) = p_.m6 * (zffa * zffa - 2.0 * p_.u * zffa * sOmega + p_.u * p_.u) +
            p_.m7 * (p_.ua * p_.ua + p_.ub * p_.ub) + p_.I6 + p_.I7;
}

void Andrews::Forces(double, ConstVectorRef q, ConstVectorRef v, VectorRef f) const {
  const double sTheta = std::sin(q[1]), cgamma = std::cos(q[2]), sgamma = std::sin(q[2]);
  const double cPhi = std::cos(q[3]), cOmega = std::cos(q[5]);
  const double bd = v[0], Td = v[1], Pd = v[3], dd = v[4], Od = v[5], ed = v[6];
  const double xd = p_.sd * cgamma + p_.sc * sgamma + p_.xb;
  const double yd = p_.sd * sgamma - p_.sc * cgamma + p_.yb;
  const double Lsp = std::hypot(xd - p_.xc, yd - p_.yc);
  const double F = -p_.c0 * (Lsp - p_.l0) / Lsp;
  const double Fx = F * (xd - p_.xc), Fy = F * (yd - p_.yc);
  const double eea = p_.e - p_.ea, zffa = p_.zf - p_.fa;
  f[0] = p_.mom - p_.m2 * p_.da * p_.rr * Td * (Td + 2.0 * bd) * sTheta;
  f[1] = p_.m2 * p_.da * p_.rr * bd * bd * sTheta;
  f[2] = Fx * (p_.sc * cgamma - p_.sd * sgamma) + Fy * (p_.sd * cgamma + p_.sc * sgamma);
  f[3] = p_.m4 * p_.zt * eea * dd * dd * cPhi;
  f[4] = -p_.m4 * p_.zt * eea * Pd * (Pd + 2.0 * dd) * cPhi;
  f[5] = -p_.m6 * p_.u * zffa * ed * ed * cOmega;
  f[6] = p_.m6 * p_.u * zffa * Od * (Od + 2.0 * ed) * cOmega;
}

namespace {

// sin and cos of an angle, and of a sum by the addition formulas.
struct SinCos {
  double s, c;
};
SinCos Of(double angle) { return {std::sin(angle), std::cos(angle)}; }
SinCos Sum(const SinCos& a, const SinCos& b) {
  return {a.s * b.c + a.c * b.s, a.c * b.c - a.s * b.s};
}

}  // namespace

// Fills every requested output from one set of sines and cosines; the formulas are those of
// Mass, Forces and EvalP (and its derivatives, in the header), written once per quantity.
void Andrews::Evaluate(double, ConstVectorRef q, ConstVectorRef v,
                       const EvaluationOutputs& out) const {
  const SinCos b = Of(q[0]), T = Of(q[1]), g = Of(q[2]), P = Of(q[3]), dl = Of(q[4]),
               O = Of(q[5]), ep = Of(q[6]);
  const SinCos bT = Sum(b, T), Pd = Sum(P, dl), Oe = Sum(O, ep);
  const double eea = p_.e - p_.ea, zffa = p_.zf - p_.fa;
  if (out.M) {
    Eigen::Map<Eigen::Matrix<double, 7, 7>> M(out.M);
    M.setZero();
    M(0, 0) = p_.m1 * p_.ra * p_.ra +
              p_.m2 * (p_.rr * p_.rr - 2.0 * p_.da * p_.rr * T.c + p_.da * p_.da) + p_.I1 + p_.I2;
    M(0, 1) = M(1, 0) = p_.m2 * (p_.da * p_.da - p_.da * p_.rr * T.c) + p_.I2;
    M(1, 1) = p_.m2 * p_.da * p_.da + p_.I2;
    M(2, 2) = p_.m3 * (p_.sa * p_.sa + p_.sb * p_.sb) + p_.I3;
    M(3, 3) = p_.m4 * eea * eea + p_.I4;
    M(3, 4) = M(4, 3) = p_.m4 * (eea * eea + p_.zt * eea * P.s) + p_.I4;
    M(4, 4) = p_.m4 * (p_.zt * p_.zt + 2.0 * p_.zt * eea * P.s + eea * eea) +
              p_.m5 * (p_.ta * p_.ta + p_.tb * p_.tb) + p_.I4 + p_.I5;
    M(5, 5) = p_.m6 * zffa * zffa + p_.I6;
    M(5, 6) = M(6, 5) = p_.m6 * (zffa * zffa - p_.u * zffa * O.s) + p_.I6;
    M(6, 6) = p_.m6 * (zffa * zffa - 2.0 * p_.u * zffa * O.s + p_.u * p_.u) +
              p_.m7 * (p_.ua * p_.ua + p_.ub * p_.ub) + p_.I6 + p_.I7;
  }
  const double bd = v[0], Td = v[1], gd = v[2], Pdot = v[3], dd = v[4], Od = v[5], ed = v[6];
  if (out.f) {
    const double xd = p_.sd * g.c + p_.sc * g.s + p_.xb;
    const double yd = p_.sd * g.s - p_.sc * g.c + p_.yb;
    const double Lsp = std::hypot(xd - p_.xc, yd - p_.yc);
    const double F = -p_.c0 * (Lsp - p_.l0) / Lsp;
    const double Fx = F * (xd - p_.xc), Fy = F * (yd - p_.yc);
    double* f = out.f;
    f[0] = p_.mom - p_.m2 * p_.da * p_.rr * Td * (Td + 2.0 * bd) * T.s;
    f[1] = p_.m2 * p_.da * p_.rr * bd * bd * T.s;
    f[2] = Fx * (p_.sc * g.c - p_.sd * g.s) + Fy * (p_.sd * g.c + p_.sc * g.s);
    f[3] = p_.m4 * p_.zt * eea * dd * dd * P.c;
    f[4] = -p_.m4 * p_.zt * eea * Pdot * (Pdot + 2.0 * dd) * P.c;
    f[5] = -p_.m6 * p_.u * zffa * ed * ed * O.c;
    f[6] = p_.m6 * p_.u * zffa * Od * (Od + 2.0 * ed) * O.c;
  }
  const double cx = p_.rr * b.c - p_.d * bT.c, cy = p_.rr * b.s - p_.d * bT.s;
  if (out.P) {
    double* g6 = out.P;
    g6[0] = cx - p_.ss * g.s - p_.xb;
    g6[1] = cy + p_.ss * g.c - p_.yb;
    g6[2] = cx - p_.e * Pd.s - p_.zt * dl.c - p_.xa;
    g6[3] = cy + p_.e * Pd.c - p_.zt * dl.s - p_.ya;
    g6[4] = cx - p_.zf * Oe.c - p_.u * ep.s - p_.xa;
    g6[5] = cy - p_.zf * Oe.s + p_.u * ep.c - p_.ya;
  }
  if (out.C) {
    Eigen::Map<Matrix, 0, Eigen::OuterStride<>> C(out.C, 6, 7,
                                                  Eigen::OuterStride<>(out.ld_C > 0 ? out.ld_C : 6));
    C.setZero();
    const double cx_b = -p_.rr * b.s + p_.d * bT.s, cx_T = p_.d * bT.s;
    const double cy_b = p_.rr * b.c - p_.d * bT.c, cy_T = -p_.d * bT.c;
    for (int r = 0; r < 6; r += 2) {
      C(r, 0) = cx_b, C(r, 1) = cx_T;
      C(r + 1, 0) = cy_b, C(r + 1, 1) = cy_T;
    }
    C(0, 2) = -p_.ss * g.c;
    C(1, 2) = -p_.ss * g.s;
    C(2, 3) = -p_.e * Pd.c;
    C(2, 4) = -p_.e * Pd.c + p_.zt * dl.s;
    C(3, 3) = -p_.e * Pd.s;
    C(3, 4) = -p_.e * Pd.s - p_.zt * dl.c;
    C(4, 5) = p_.zf * Oe.s;
    C(4, 6) = p_.zf * Oe.s - p_.u * ep.c;
    C(5, 5) = -p_.zf * Oe.c;
    C(5, 6) = -p_.zf * Oe.c - p_.u * ep.s;
  }
  if (out.d) std::fill(out.d, out.d + 6, 0.0);  // scleronomic
  if (out.acc) {
    const double wb = bd * bd, wbT = (bd + Td) * (bd + Td), wg = gd * gd;
    const double wPd = (Pdot + dd) * (Pdot + dd), wd = dd * dd;
    const double wOe = (Od + ed) * (Od + ed), we = ed * ed;
    const double ax = -p_.rr * b.c * wb + p_.d * bT.c * wbT;
    const double ay = -p_.rr * b.s * wb + p_.d * bT.s * wbT;
    double* a = out.acc;
    a[0] = ax + p_.ss * g.s * wg;
    a[1] = ay - p_.ss * g.c * wg;
    a[2] = ax + p_.e * Pd.s * wPd + p_.zt * dl.c * wd;
    a[3] = ay - p_.e * Pd.c * wPd + p_.zt * dl.s * wd;
    a[4] = ax + p_.zf * Oe.c * wOe + p_.u * ep.s * we;
    a[5] = ay + p_.zf * Oe.s * wOe - p_.u * ep.c * we;
  }
}

// The derivatives of the formulas of Evaluate (see the header), one set of sines and cosines.
// Longer than ~80 lines: each block is one matrix of TangentOutputs, entry by entry.
void Andrews::EvaluateTangents(double, ConstVectorRef q, ConstVectorRef v,
                               const TangentOutputs& out) const {
  const SinCos b = Of(q[0]), T = Of(q[1]), g = Of(q[2]), P = Of(q[3]), dl = Of(q[4]),
               O = Of(q[5]), ep = Of(q[6]);
  const SinCos bT = Sum(b, T), Pd = Sum(P, dl), Oe = Sum(O, ep);
  const double eea = p_.e - p_.ea, zffa = p_.zf - p_.fa;
  const double k2 = p_.m2 * p_.da * p_.rr, k4 = p_.m4 * p_.zt * eea, k6 = p_.m6 * p_.u * zffa;
  using Map7 = Eigen::Map<Eigen::Matrix<double, 7, 7>>;
  if (out.K) {
    // ∂(M a)/∂q − ∂f/∂q: columns Θ (M00, M01, f0, f1), γ (the spring), Φ (M34, M44, f3, f4)
    // and Ω (M56, M66, f5, f6).
    const double* a = out.a;
    Map7 K(out.K);
    K.setZero();
    K(0, 1) = k2 * T.s * (2.0 * a[0] + a[1]) + k2 * v[1] * (v[1] + 2.0 * v[0]) * T.c;
    K(1, 1) = k2 * T.s * a[0] - k2 * v[0] * v[0] * T.c;
    const double xd = p_.sd * g.c + p_.sc * g.s + p_.xb, yd = p_.sd * g.s - p_.sc * g.c + p_.yb;
    const double xd1 = p_.sc * g.c - p_.sd * g.s, yd1 = p_.sd * g.c + p_.sc * g.s;
    const double dx = xd - p_.xc, dy = yd - p_.yc, Lsp = std::hypot(dx, dy);
    const double F = -p_.c0 * (Lsp - p_.l0) / Lsp, S = dx * xd1 + dy * yd1;
    const double S1 = xd1 * xd1 + yd1 * yd1 - dx * (xd - p_.xb) - dy * (yd - p_.yb);
    const double F1 = -p_.c0 * p_.l0 * S / (Lsp * Lsp * Lsp);
    K(2, 2) = -(F1 * S + F * S1);
    K(3, 3) = k4 * P.c * a[4] + k4 * v[4] * v[4] * P.s;
    K(4, 3) = k4 * P.c * (a[3] + 2.0 * a[4]) - k4 * v[3] * (v[3] + 2.0 * v[4]) * P.s;
    K(5, 5) = -k6 * O.c * a[6] - k6 * v[6] * v[6] * O.s;
    K(6, 5) = -k6 * O.c * (a[5] + 2.0 * a[6]) + k6 * v[5] * (v[5] + 2.0 * v[6]) * O.s;
  }
  if (out.f_y) {
    Map7 D(out.f_y);
    D.setZero();
    D(0, 0) = -2.0 * k2 * v[1] * T.s;
    D(0, 1) = -k2 * (2.0 * v[1] + 2.0 * v[0]) * T.s;
    D(1, 0) = 2.0 * k2 * v[0] * T.s;
    D(3, 4) = 2.0 * k4 * v[4] * P.c;
    D(4, 3) = -k4 * (2.0 * v[3] + 2.0 * v[4]) * P.c;
    D(4, 4) = -2.0 * k4 * v[3] * P.c;
    D(5, 6) = -2.0 * k6 * v[6] * O.c;
    D(6, 5) = k6 * (2.0 * v[5] + 2.0 * v[6]) * O.c;
    D(6, 6) = 2.0 * k6 * v[5] * O.c;
  }
  if (out.H) {
    // Σ w_r ∂²g_r/∂q²: the rows with cx (1, 3, 5) and cy (2, 4, 6) share the β, Θ block.
    const double* w = out.w;
    const double wx = w[0] + w[2] + w[4], wy = w[1] + w[3] + w[5];
    const double bb = wx * (-p_.rr * b.c + p_.d * bT.c) + wy * (-p_.rr * b.s + p_.d * bT.s);
    const double bTh = wx * p_.d * bT.c + wy * p_.d * bT.s;
    const double PP = w[2] * p_.e * Pd.s - w[3] * p_.e * Pd.c;
    const double OO = w[4] * p_.zf * Oe.c + w[5] * p_.zf * Oe.s;
    Map7 H(out.H);
    H.setZero();
    H(0, 0) = bb;
    H(0, 1) = H(1, 0) = H(1, 1) = bTh;
    H(2, 2) = w[0] * p_.ss * g.s - w[1] * p_.ss * g.c;
    H(3, 3) = H(3, 4) = H(4, 3) = PP;
    H(4, 4) = PP + w[2] * p_.zt * dl.c + w[3] * p_.zt * dl.s;
    H(5, 5) = H(5, 6) = H(6, 5) = OO;
    H(6, 6) = OO + w[4] * p_.u * ep.s - w[5] * p_.u * ep.c;
  }
  if (out.G) {
    // Row r: (∂²g_r/∂q² q̇)ᵀ.
    Eigen::Map<Eigen::Matrix<double, 6, 7>> G(out.G);
    G.setZero();
    const double wbT = v[0] + v[1], wPd = v[3] + v[4], wOe = v[5] + v[6];
    for (int r = 0; r < 6; r += 2) {
      G(r, 0) = -p_.rr * b.c * v[0] + p_.d * bT.c * wbT;
      G(r, 1) = p_.d * bT.c * wbT;
      G(r + 1, 0) = -p_.rr * b.s * v[0] + p_.d * bT.s * wbT;
      G(r + 1, 1) = p_.d * bT.s * wbT;
    }
    G(0, 2) = p_.ss * g.s * v[2];
    G(1, 2) = -p_.ss * g.c * v[2];
    G(2, 3) = p_.e * Pd.s * wPd;
    G(2, 4) = p_.e * Pd.s * wPd + p_.zt * dl.c * v[4];
    G(3, 3) = -p_.e * Pd.c * wPd;
    G(3, 4) = -p_.e * Pd.c * wPd + p_.zt * dl.s * v[4];
    G(4, 5) = p_.zf * Oe.c * wOe;
    G(4, 6) = p_.zf * Oe.c * wOe + p_.u * ep.s * v[6];
    G(5, 5) = p_.zf * Oe.s * wOe;
    G(5, 6) = p_.zf * Oe.s * wOe - p_.u * ep.c * v[6];
  }
}

double Andrews::SpringLength(double gamma) const {
  const double xd = p_.sd * std::cos(gamma) + p_.sc * std::sin(gamma) + p_.xb;
  const double yd = p_.sd * std::sin(gamma) - p_.sc * std::cos(gamma) + p_.yb;
  return std::hypot(xd - p_.xc, yd - p_.yc);
}

double Andrews::Energy(ConstVectorRef x, ConstVectorRef y) const {
  Matrix M(7, 7);
  Mass(0.0, x, M);
  const double stretch = SpringLength(x[2]) - p_.l0;
  return 0.5 * y.dot(M * y) + 0.5 * p_.c0 * stretch * stretch;
}

ProblemSpec AndrewsProblem() {
  ProblemSpec spec;
  spec.name = "andrews";
  spec.description =
      "Andrews' squeezing mechanism (IVP Test Set 'andrews'; docs/problems.md section 3): seven "
      "planar rigid bodies, x = (beta, Theta, gamma, Phi, delta, Omega, epsilon), y likewise, "
      "configuration-dependent M(q), forces f(q, qdot) with the driving torque mom on beta and "
      "the spring c0 on body 3, six holonomic loop constraints g1..g6 (C and Cdot*y by automatic "
      "differentiation); the collection's lambda is minus dlm's. Start: the collection's "
      "consistent q0 at rest, interval [0, 0.03]. Step (measured, rk4 with the discrete "
      "multiplier): stable up to h = 1.5e-3 (2e-3 gives a wrong motion, 3e-3 blows up); the "
      "error falls at order 4, about 1e-6 at h = 1e-4 and 1e-10 at h = 1e-5 (beta(0.03) = "
      "15.81077120, |beta| grows to 16), so runs to the reference's 9-10 digits use h = 1e-5 and "
      "self-convergence studies h = 1e-5 .. 2.5e-6. References: the collection's "
      "qddot(0), lambda(0) (a transcription check), the energy identity "
      "E(t) = E(0) + mom (beta(t) - beta(0)) with E = 1/2 qdot^T M qdot + 1/2 c0 (Lsp - l0)^2, "
      "and self-convergence; the published reference solution holds only 9-10 digits.";
  spec.parameters = {{"mom", 33e-3, "driving torque on beta [N m]"},
                     {"c0", 4530.0, "spring stiffness [N/m]"}};
  spec.make = [](const ParameterValues& v) {
    AndrewsParameters p;
    p.mom = v.at("mom");
    p.c0 = v.at("c0");
    ProblemInstance instance;
    instance.mechanical = std::make_unique<Andrews>(p);
    instance.x0 = Eigen::Map<const Vector>(kAndrewsQ0.data(), 7);
    instance.y0 = Vector::Zero(7);
    return instance;
  };
  return spec;
}

}  // namespace dlm
