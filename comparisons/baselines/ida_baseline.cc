// This file implements IdaBaseline (ida_baseline.h): the DAE residual of the three formulations
// built from a MechanicalSystem, the consistent start values from the classical multiplier, the
// difference-quotient sparse Jacobian with a probed, fixed CSC pattern for KLU, the step-scaled
// error weights, and the IDA run loop (one step per IDASolve call, t_end a stop time, outputs
// interpolated or at stop times).
#include "baselines/ida_baseline.h"

#include <ida/ida.h>
#include <ida/ida_ls.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <memory>
#include <sstream>
#include <utility>

#include "dlm/error.h"
#include "dlm/mechanical_rhs.h"
#include "dlm/multiplier_options.h"
#include "dlm/serial_vector_ops.h"
#include "dlm/sparse_mechanical_rhs.h"
#include "dlm/sundials_flags.h"
#include "dlm/sundials_handles.h"

namespace dlm {

const char* ToString(IdaFormulation formulation) {
  switch (formulation) {
    case IdaFormulation::kIndex3:
      return "ida-index3";
    case IdaFormulation::kIndex2:
      return "ida-index2";
    case IdaFormulation::kGgl:
      return "ida-ggl";
  }
  return "unknown";
}

bool FromString(const std::string& name, IdaFormulation* formulation) {
  for (IdaFormulation f :
       {IdaFormulation::kIndex3, IdaFormulation::kIndex2, IdaFormulation::kGgl}) {
    if (name == ToString(f)) {
      *formulation = f;
      return true;
    }
  }
  return false;
}

std::vector<std::string> IdaFormulationNames() {
  return {ToString(IdaFormulation::kIndex3), ToString(IdaFormulation::kIndex2),
          ToString(IdaFormulation::kGgl)};
}

bool IdaOptions::IsValid(std::string* why) const {
  std::ostringstream os;
  auto positive = [](double v) { return v > 0.0 && std::isfinite(v); };
  auto non_negative = [](double v) { return v >= 0.0 && std::isfinite(v); };
  if (!positive(rtol)) {
    os << "rtol = " << rtol << ": expected a positive finite number";
  } else if (!positive(atol)) {
    os << "atol = " << atol << ": expected a positive finite number";
  } else if (!non_negative(multiplier_atol)) {
    os << "multiplier_atol = " << multiplier_atol
       << ": expected 0 (same as atol) or a positive finite number";
  } else if (formulation == IdaFormulation::kIndex3 && exclude_index3_velocities && !suppress_alg) {
    os << "exclude_index3_velocities needs suppress_alg = true (IDA leaves out of the error "
          "test exactly the components its id vector marks 0, the multipliers included)";
  } else if (max_order < 1 || max_order > 5) {
    os << "max_order = " << max_order << ": expected 1 … 5 (BDF orders of IDA)";
  } else if (max_steps <= 0) {
    os << "max_steps = " << max_steps << ": expected a positive number";
  } else if (!non_negative(initial_step)) {
    os << "initial_step = " << initial_step << ": expected 0 (automatic) or a positive number";
  } else if (!non_negative(max_step)) {
    os << "max_step = " << max_step << ": expected 0 (unlimited) or a positive number";
  } else if (linear_solver != "dense" && linear_solver != "klu") {
    os << "linear_solver = \"" << linear_solver << "\": expected \"dense\" or \"klu\"";
  } else {
    return true;
  }
  *why = os.str();
  return false;
}

// Model evaluations and scratch storage, sized once in the constructor.
struct IdaBaseline::Workspace {
  Matrix M;                     // n×n, M(x) (dense path only)
  Matrix J;                     // nk×n, [C; A] (dense path only)
  // Declared structure (sparse path only): J's pattern and values, M's diagonal blocks.
  std::vector<std::pair<std::int64_t, std::int64_t>> jac_entries;  // (row, column) of J
  std::vector<double> jac_values;   // values of jac_entries at the current x
  int block = 0;                    // b, the size of M's diagonal blocks
  std::vector<double> mass_blocks;  // n/b blocks of b×b, column-major
  Vector f;                     // n, B + F
  Vector P;                     // m
  Vector d;                     // m, −P_t
  Vector b;                     // nv
  Vector V;                     // nk, [C y − d; A y − b]
  std::vector<double> u_pert;   // nu, perturbed state for difference quotients
  std::vector<double> F_pert;   // nu, residual there
  std::vector<double> inc;      // nu, increments of the difference quotients
  std::vector<double> weights;  // nu, error weights
  std::vector<double> atol;     // nu, absolute tolerances
  std::vector<double> scale;    // nu, h-power of each weight (0: none, 1: h, 2: h²)
  bool mass_ready = false;      // M holds the constant mass matrix
};

// The fixed CSC pattern of the KLU Jacobian and where each block's values go.
struct IdaBaseline::SparsePattern {
  std::vector<sunindextype> col_ptr;  // nu + 1
  std::vector<sunindextype> row_ind;  // nnz
  std::vector<double> values;         // nnz
  // Column groups of the x, y columns (indices 0 … 2n−1) that share a residual evaluation.
  std::vector<std::vector<int>> groups;
  // For each x, y column: the (row, position) pairs filled by its difference quotient.
  std::vector<std::vector<std::pair<int, long>>> fd_entries;
  std::vector<long> x_diag;  // n: position of (i, i), i < n (c_j I)
  std::vector<long> mass;    // n×n, column-major: position of (n+i, n+j) for M(i,j), or −1
  std::vector<long> lambda;  // nk×n, column-major: position of (n+j, 2n+i) for −J(i,j), or −1
  std::vector<long> mu;      // m×n, column-major: position of (j, 2n+nk+i) for −C(i,j), or −1
  // Declared structure: the positions of the exactly known blocks, entry by entry.
  std::vector<long> mass_entries;    // n·b, like mass_blocks: position of (n+βb+a, n+βb+c)
  std::vector<long> lambda_entries;  // per J entry (r, c): position of (n+c, 2n+r), −J(r,c)
  std::vector<long> mu_entries;      // per J entry (r, c), r < m (GGL): (c, 2n+nk+r), or −1
  std::vector<long> P_entries;       // per J entry (r, c), r < m: position of ∂P_r/∂x_c = C(r,c)
                                     // in the P row (index 3, GGL), or −1
};

namespace {

using IdaHandle = internal::MemoryHandle<IDAFree>;  // the deleters of sundials_handles.h
using internal::LinearSolverHandle;
using internal::MatrixHandle;

// The package's flag names, through the shared helper (sundials_flags.h).
std::string FlagName(int flag) { return internal::FlagName(&IDAGetReturnFlagName, flag); }
void Check(int flag, const char* call) { internal::CheckFlag(flag, call, &IDAGetReturnFlagName); }

// A deterministic pseudo-random number in [−1, 1] (64-bit LCG) for the pattern probes.
double NextUniform(std::uint64_t* state) {
  *state = *state * 6364136223846793005ULL + 1442695040888963407ULL;
  return static_cast<double>(*state >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

// Throws Error(kNonFinite) naming the first non-finite residual component.
void CheckFinite(double t, const double* F, int size) {
  for (int i = 0; i < size; ++i) {
    if (!std::isfinite(F[i])) {
      std::ostringstream os;
      os << "at t = " << t << ": the IDA residual component " << i
         << " is not finite; the model produced a non-finite value";
      throw Error(ReturnCode::kNonFinite, os.str());
    }
  }
}

}  // namespace

IdaBaseline::IdaBaseline(const MechanicalSystem& system, const IdaOptions& options)
    : system_(system),
      options_(options),
      nq_(system.nq()),
      nc_(system.nc()),
      nv_(system.nv()),
      nk_(system.nc() + system.nv()),
      nu_(2 * system.nq() + system.nc() + system.nv() +
          (options.formulation == IdaFormulation::kGgl ? system.nc() : 0)),
      sparse_(options.use_declared_sparsity && system.HasSparseJacobian() &&
              system.MassBlockSize() > 0),
      work_(std::make_unique<Workspace>()),
      pattern_(std::make_unique<SparsePattern>()) {
  std::string why;
  if (!options_.IsValid(&why)) throw Error(ReturnCode::kIllInput, "IdaOptions: " + why);
  if (nq_ <= 0 || nc_ < 0 || nv_ < 0 || nk_ > nq_) {
    std::ostringstream os;
    os << "the model has nq = " << nq_ << " positions, nc = " << nc_
       << " holonomic and nv = " << nv_
       << " velocity-level constraints; expected nq > 0 and nc + nv <= nq";
    throw Error(ReturnCode::kIllInput, os.str());
  }
  Workspace& w = *work_;
  if (sparse_) {
    system_.JacobianPattern(&w.jac_entries);
    for (const auto& e : w.jac_entries) {
      if (e.first < 0 || e.first >= nk_ || e.second < 0 || e.second >= nq_) {
        std::ostringstream os;
        os << "the model's JacobianPattern has the entry (" << e.first << ", " << e.second
           << ") outside the " << nk_ << "x" << nq_ << " matrix J = [C; A]";
        throw Error(ReturnCode::kIllInput, os.str());
      }
    }
    w.jac_values.assign(w.jac_entries.size(), 0.0);
    w.block = system_.MassBlockSize();
    if (nq_ % w.block != 0) {
      throw Error(ReturnCode::kIllInput, "the model's MassBlockSize " + std::to_string(w.block) +
                                             " does not divide nq = " + std::to_string(nq_));
    }
    w.mass_blocks.assign(static_cast<size_t>(nq_) * w.block, 0.0);
  } else {
    w.M = Matrix::Zero(nq_, nq_);
    w.J = Matrix::Zero(nk_, nq_);
  }
  w.f = Vector::Zero(nq_);
  w.P = Vector::Zero(nc_);
  w.d = Vector::Zero(nc_);
  w.b = Vector::Zero(nv_);
  w.V = Vector::Zero(nk_);
  w.u_pert.assign(nu_, 0.0);
  w.F_pert.assign(nu_, 0.0);
  w.inc.assign(nu_, 0.0);
  w.weights.assign(nu_, 0.0);
  const double multiplier_atol =
      options_.multiplier_atol > 0.0 ? options_.multiplier_atol : options_.atol;
  w.atol.assign(nu_, multiplier_atol);
  std::fill(w.atol.begin(), w.atol.begin() + 2 * nq_, options_.atol);
  w.scale.assign(nu_, 0.0);
  if (options_.scale_by_step) {
    if (options_.formulation == IdaFormulation::kIndex3) {
      std::fill(w.scale.begin() + nq_, w.scale.begin() + 2 * nq_, 1.0);  // y: index 2
      std::fill(w.scale.begin() + 2 * nq_, w.scale.end(), 2.0);          // λ: index 3
    } else {
      std::fill(w.scale.begin() + 2 * nq_, w.scale.end(), 1.0);  // λ, μ: index 2
    }
  }
}

IdaBaseline::~IdaBaseline() = default;

void IdaBaseline::SubtractTimeTerms(double t, ConstVectorRef x) {
  Workspace& w = *work_;
  if (nc_ > 0) {
    system_.ConstraintTimeTerm(t, x, w.d);
    w.V.head(nc_) -= w.d;
  }
  if (nv_ > 0) {
    system_.VelocityConstraintRhs(t, x, w.b);
    w.V.tail(nv_) -= w.b;
  }
}

void IdaBaseline::ConstraintRows(double t, ConstVectorRef x, VectorRef rows) {
  const Vector& V = work_->V;
  switch (options_.formulation) {
    case IdaFormulation::kIndex3:
      if (nc_ > 0) system_.Constraint(t, x, rows.head(nc_));
      if (nv_ > 0) rows.segment(nc_, nv_) = V.tail(nv_);
      break;
    case IdaFormulation::kIndex2:
      rows = V;
      break;
    case IdaFormulation::kGgl:
      rows.head(nk_) = V;
      if (nc_ > 0) system_.Constraint(t, x, rows.tail(nc_));
      break;
  }
}

void IdaBaseline::Residual(double t, const double* u, const double* u_dot, double* F) {
  if (sparse_) {
    SparseResidual(t, u, u_dot, F);
    return;
  }
  Workspace& w = *work_;
  Eigen::Map<const Vector> x(u, nq_), y(u + nq_, nq_), lambda(u + 2 * nq_, nk_);
  Eigen::Map<const Vector> x_dot(u_dot, nq_), y_dot(u_dot + nq_, nq_);
  Eigen::Map<Vector> F_x(F, nq_), F_y(F + nq_, nq_), F_c(F + 2 * nq_, nu_ - 2 * nq_);

  if (!system_.HasConstantMass() || !w.mass_ready) {
    system_.Mass(t, x, w.M);
    w.mass_ready = system_.HasConstantMass();
  }
  system_.Forces(t, x, y, w.f);
  if (nc_ > 0) system_.ConstraintJacobian(t, x, w.J.topRows(nc_));
  if (nv_ > 0) system_.VelocityConstraintMatrix(t, x, w.J.bottomRows(nv_));

  // ẋ − y (− Cᵀμ) = 0 and M ẏ − (B + F) − Jᵀλ = 0.
  F_x = x_dot - y;
  if (options_.formulation == IdaFormulation::kGgl && nc_ > 0) {
    Eigen::Map<const Vector> mu(u + 2 * nq_ + nk_, nc_);
    F_x.noalias() -= w.J.topRows(nc_).transpose() * mu;
  }
  F_y.noalias() = w.M * y_dot;
  F_y -= w.f;
  F_y.noalias() -= w.J.transpose() * lambda;

  // The constraint rows: V = [C y − d; A y − b] where the formulation uses it.
  if (options_.formulation != IdaFormulation::kIndex3 || nv_ > 0) {
    w.V.noalias() = w.J * y;
    SubtractTimeTerms(t, x);
  }
  ConstraintRows(t, x, F_c);

  CheckFinite(t, F, nu_);
}

void IdaBaseline::SparseResidual(double t, const double* u, const double* u_dot, double* F) {
  Workspace& w = *work_;
  const int n = nq_, b = w.block;
  Eigen::Map<const Vector> x(u, n), y(u + n, n);
  const double* lambda = u + 2 * n;
  const double* mu = u + 2 * n + nk_;
  double* F_x = F;
  double* F_y = F + n;
  double* F_c = F + 2 * n;
  if (!system_.HasConstantMass() || !w.mass_ready) {
    system_.MassBlocks(t, x, w.mass_blocks.data());
    w.mass_ready = system_.HasConstantMass();
  }
  Eigen::Map<Vector> f_map(F_y, n);
  system_.Forces(t, x, y, f_map);  // F_y = f, then F_y = M ẏ − f below
  if (nk_ > 0) system_.JacobianValues(t, x, w.jac_values.data());

  // M ẏ − (B + F), block by block.
  for (int beta = 0; beta < n / b; ++beta) {
    const double* block = w.mass_blocks.data() + static_cast<size_t>(beta) * b * b;
    const double* y_dot = u_dot + n + beta * b;
    for (int a = 0; a < b; ++a) {
      double sum = 0.0;
      for (int c = 0; c < b; ++c) sum += block[c * b + a] * y_dot[c];
      F_y[beta * b + a] = sum - F_y[beta * b + a];
    }
  }
  for (int i = 0; i < n; ++i) F_x[i] = u_dot[i] - u[n + i];  // ẋ − y
  const bool ggl = options_.formulation == IdaFormulation::kGgl;
  const bool uses_V = options_.formulation != IdaFormulation::kIndex3 || nv_ > 0;
  if (uses_V) w.V.setZero();
  // − Jᵀλ, − Cᵀμ (GGL) and V = J y, one pass over the nonzeros of J.
  for (size_t e = 0; e < w.jac_entries.size(); ++e) {
    const int r = static_cast<int>(w.jac_entries[e].first);
    const int c = static_cast<int>(w.jac_entries[e].second);
    const double v = w.jac_values[e];
    F_y[c] -= v * lambda[r];
    if (ggl && r < nc_) F_x[c] -= v * mu[r];
    if (uses_V) w.V[r] += v * u[n + c];
  }
  if (uses_V) {
    SubtractTimeTerms(t, x);
  }
  Eigen::Map<Vector> constraint_rows(F_c, nu_ - 2 * n);
  ConstraintRows(t, x, constraint_rows);
  CheckFinite(t, F, nu_);
}

void IdaBaseline::Violations(double t, const double* u, double* max_P, double* max_V) {
  Workspace& w = *work_;
  Eigen::Map<const Vector> x(u, nq_), y(u + nq_, nq_);
  *max_P = 0.0;
  *max_V = 0.0;
  if (nk_ == 0) return;
  if (sparse_) {
    if (nc_ > 0) {
      system_.Constraint(t, x, w.P);
      *max_P = w.P.cwiseAbs().maxCoeff();
      system_.ConstraintTimeTerm(t, x, w.d);
    }
    if (nv_ > 0) system_.VelocityConstraintRhs(t, x, w.b);
    system_.JacobianValues(t, x, w.jac_values.data());
    w.V.setZero();
    for (size_t e = 0; e < w.jac_entries.size(); ++e) {
      w.V[w.jac_entries[e].first] += w.jac_values[e] * y[w.jac_entries[e].second];
    }
    if (nc_ > 0) w.V.head(nc_) -= w.d;
    if (nv_ > 0) w.V.tail(nv_) -= w.b;
    *max_V = w.V.cwiseAbs().maxCoeff();
    return;
  }
  if (nc_ > 0) {
    system_.Constraint(t, x, w.P);
    *max_P = w.P.cwiseAbs().maxCoeff();
    system_.ConstraintJacobian(t, x, w.J.topRows(nc_));
    system_.ConstraintTimeTerm(t, x, w.d);
  }
  if (nv_ > 0) {
    system_.VelocityConstraintMatrix(t, x, w.J.bottomRows(nv_));
    system_.VelocityConstraintRhs(t, x, w.b);
  }
  w.V.noalias() = w.J * y;
  if (nc_ > 0) w.V.head(nc_) -= w.d;
  if (nv_ > 0) w.V.tail(nv_) -= w.b;
  *max_V = w.V.cwiseAbs().maxCoeff();
}

void IdaBaseline::ProbePattern(double t0, const double* u0, const double* u_dot0) {
  if (sparse_) {
    DeclaredPattern(t0, u0, u_dot0);
    return;
  }
  const int n = nq_, nu = nu_, nxy = 2 * nq_;
  Workspace& w = *work_;
  SparsePattern& p = *pattern_;
  // dense[col * nu + row]: 1 where the entry is structurally nonzero.
  std::vector<char> dense(static_cast<size_t>(nu) * nu, 0);
  std::vector<char> fd(static_cast<size_t>(nxy) * nu, 0);  // difference-quotient part
  std::vector<char> mass(static_cast<size_t>(n) * n, 0);
  std::vector<char> jac(static_cast<size_t>(nk_) * n, 0);

  std::vector<double> u(u0, u0 + nu), u_dot(u_dot0, u_dot0 + nu), F(nu), F_pert(nu);
  std::uint64_t seed = 0x9E3779B97F4A7C15ULL;
  for (int probe = 0; probe < 3; ++probe) {
    if (probe > 0) {
      // A nearby generic point, so that entries vanishing at the start (at rest, at x₂ = 0,
      // with μ = 0) are found; the derivatives are perturbed too (M(x) ẏ).
      for (int j = 0; j < nu; ++j) {
        u[j] = u0[j] + 1e-3 * std::max(1.0, std::abs(u0[j])) * NextUniform(&seed);
        u_dot[j] = u_dot0[j] + 1e-3 * std::max(1.0, std::abs(u_dot0[j])) * NextUniform(&seed);
      }
    }
    Residual(t0, u.data(), u_dot.data(), F.data());
    for (int j = 0; j < nxy; ++j) {
      const double saved = u[j];
      const double inc = 1e-6 * std::max(1.0, std::abs(saved));
      u[j] = saved + inc;
      // A non-finite value here would be a dependence too; the residual then throws, which
      // fails the run with the model's message.
      Residual(t0, u.data(), u_dot.data(), F_pert.data());
      u[j] = saved;
      for (int i = 0; i < nu; ++i) {
        if (F_pert[i] != F[i]) fd[static_cast<size_t>(j) * nu + i] = 1;
      }
    }
    Eigen::Map<const Vector> x(u.data(), n);
    system_.Mass(t0, x, w.M);
    if (nc_ > 0) system_.ConstraintJacobian(t0, x, w.J.topRows(nc_));
    if (nv_ > 0) system_.VelocityConstraintMatrix(t0, x, w.J.bottomRows(nv_));
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        if (w.M(i, j) != 0.0) mass[static_cast<size_t>(j) * n + i] = 1;
      }
      for (int i = 0; i < nk_; ++i) {
        if (w.J(i, j) != 0.0) jac[static_cast<size_t>(j) * nk_ + i] = 1;
      }
    }
  }
  w.mass_ready = false;  // M was overwritten at the probe points

  auto at = [&](int row, int col) -> char& { return dense[static_cast<size_t>(col) * nu + row]; };
  for (int j = 0; j < nxy; ++j) {
    for (int i = 0; i < nu; ++i) {
      if (fd[static_cast<size_t>(j) * nu + i]) at(i, j) = 1;
    }
  }
  for (int i = 0; i < n; ++i) at(i, i) = 1;  // c_j I
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      if (mass[static_cast<size_t>(j) * n + i]) at(n + i, n + j) = 1;  // c_j M
    }
    for (int i = 0; i < nk_; ++i) {
      if (!jac[static_cast<size_t>(j) * nk_ + i]) continue;
      at(n + j, 2 * n + i) = 1;  // −Jᵀ
      if (options_.formulation == IdaFormulation::kGgl && i < nc_) {
        at(j, 2 * n + nk_ + i) = 1;  // −Cᵀ
      }
    }
  }

  // CSC, rows ascending within a column.
  p.col_ptr.assign(nu + 1, 0);
  p.row_ind.clear();
  std::vector<long> position(static_cast<size_t>(nu) * nu, -1);
  for (int j = 0; j < nu; ++j) {
    for (int i = 0; i < nu; ++i) {
      if (!at(i, j)) continue;
      position[static_cast<size_t>(j) * nu + i] = static_cast<long>(p.row_ind.size());
      p.row_ind.push_back(i);
    }
    p.col_ptr[j + 1] = static_cast<sunindextype>(p.row_ind.size());
  }
  p.values.assign(p.row_ind.size(), 0.0);
  auto pos = [&](int row, int col) { return position[static_cast<size_t>(col) * nu + row]; };

  p.fd_entries.assign(nxy, {});
  for (int j = 0; j < nxy; ++j) {
    for (int i = 0; i < nu; ++i) {
      if (fd[static_cast<size_t>(j) * nu + i]) p.fd_entries[j].emplace_back(i, pos(i, j));
    }
  }
  p.x_diag.resize(n);
  for (int i = 0; i < n; ++i) p.x_diag[i] = pos(i, i);
  p.mass.assign(static_cast<size_t>(n) * n, -1);
  p.lambda.assign(static_cast<size_t>(nk_) * n, -1);
  p.mu.assign(static_cast<size_t>(nc_) * n, -1);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) p.mass[static_cast<size_t>(j) * n + i] = pos(n + i, n + j);
    for (int i = 0; i < nk_; ++i) {
      p.lambda[static_cast<size_t>(j) * nk_ + i] = pos(n + j, 2 * n + i);
      if (options_.formulation == IdaFormulation::kGgl && i < nc_) {
        p.mu[static_cast<size_t>(j) * nc_ + i] = pos(j, 2 * n + nk_ + i);
      }
    }
  }

  GroupColumns();
  stats_.jacobian_nonzeros = static_cast<long>(p.row_ind.size());
}

void IdaBaseline::GroupColumns() {
  SparsePattern& p = *pattern_;
  const int nu = nu_, nxy = 2 * nq_;
  // Greedy grouping of the x, y columns: a column joins the first group none of whose columns
  // has a difference-quotient row in common with it.
  p.groups.clear();
  std::vector<std::vector<char>> used;
  for (int j = 0; j < nxy; ++j) {
    size_t g = 0;
    for (; g < p.groups.size(); ++g) {
      bool clash = false;
      for (const auto& entry : p.fd_entries[j]) {
        if (used[g][entry.first]) {
          clash = true;
          break;
        }
      }
      if (!clash) break;
    }
    if (g == p.groups.size()) {
      p.groups.emplace_back();
      used.emplace_back(nu, 0);
    }
    p.groups[g].push_back(j);
    for (const auto& entry : p.fd_entries[j]) used[g][entry.first] = 1;
  }
  stats_.jacobian_groups = static_cast<int>(p.groups.size());
}

void IdaBaseline::DeclaredPattern(double t0, const double* u0, const double* u_dot0) {
  const int n = nq_, nxy = 2 * nq_, b = work_->block;
  Workspace& w = *work_;
  SparsePattern& p = *pattern_;
  const bool ggl = options_.formulation == IdaFormulation::kGgl;
  const bool index3 = options_.formulation == IdaFormulation::kIndex3;
  // The rows of J at each position column, and the columns (support) of each row of J.
  std::vector<std::vector<int>> rows_at(n), support(nk_);
  for (const auto& e : w.jac_entries) {
    rows_at[e.second].push_back(static_cast<int>(e.first));
    support[e.first].push_back(static_cast<int>(e.second));
  }
  // columns[j]: the rows of column j of the IDA Jacobian; fd[j] (j < 2n): those that the
  // difference quotient of column j fills.
  std::vector<std::vector<int>> columns(nu_), fd(nxy);
  for (int k = 0; k < n; ++k) {
    for (int r : rows_at[k]) {
      // Row r of J depends on x only through the positions of its support (C = P_x: the Hessian
      // of P_r lives in support × support; assumed for the rows of A too).
      for (int j : support[r]) {
        fd[k].push_back(n + j);     // ∂(M ẏ − f − Jᵀλ)_j/∂x_k through Jᵀλ
        if (ggl && r < nc_) fd[k].push_back(j);  // ∂(Cᵀμ)_j/∂x_k
      }
      // V_r (index 2, GGL; index 3: the rows of A) by differences; the P rows get C exactly
      // (below): a forward difference of P errs by O(increment), and the Newton matrix of a
      // long chain amplifies that by the condition of C Cᵀ (∝ N²) until Newton diverges.
      if (!(index3 && r < nc_)) fd[k].push_back(2 * n + r);
      if (!(index3 && r < nc_)) fd[n + k].push_back(2 * n + r);  // ∂V_r/∂y_k = J(r, k)
    }
    fd[n + k].push_back(k);  // ∂(ẋ − y)_k/∂y_k = −1
  }
  // What the model does not declare: the dependence of the forces on x and y, and (when M is not
  // constant) of the mass blocks on x, probed at the start and two nearby points.
  std::vector<double> u(u0, u0 + nxy);
  std::uint64_t seed = 0x9E3779B97F4A7C15ULL;
  auto perturb = [&](int probe) {
    for (int j = 0; j < nxy; ++j) {
      u[j] = probe == 0 ? u0[j]
                        : u0[j] + 1e-3 * std::max(1.0, std::abs(u0[j])) * NextUniform(&seed);
    }
  };
  Vector f0(n), f1(n);
  bool forces_constant = true;
  for (int probe = 0; probe < 3 && forces_constant; ++probe) {
    perturb(probe);
    Eigen::Map<const Vector> x(u.data(), n), y(u.data() + n, n);
    system_.Forces(t0, x, y, probe == 0 ? f0 : f1);
    if (probe > 0 && f1 != f0) forces_constant = false;
  }
  std::vector<double> blocks0(w.mass_blocks.size()), blocks1(w.mass_blocks.size());
  for (int probe = 0; probe < 3; ++probe) {
    if (forces_constant && system_.HasConstantMass()) break;
    perturb(probe);
    Eigen::Map<Vector> x(u.data(), n), y(u.data() + n, n);
    system_.Forces(t0, x, y, f0);
    if (!system_.HasConstantMass()) system_.MassBlocks(t0, x, blocks0.data());
    for (int j = 0; j < nxy; ++j) {
      const double saved = u[j];
      u[j] = saved + 1e-6 * std::max(1.0, std::abs(saved));
      if (!forces_constant) {
        system_.Forces(t0, x, y, f1);
        for (int i = 0; i < n; ++i) {
          if (f1[i] != f0[i]) fd[j].push_back(n + i);
        }
      }
      if (j < n && !system_.HasConstantMass()) {
        system_.MassBlocks(t0, x, blocks1.data());
        for (size_t q = 0; q < blocks1.size(); ++q) {
          if (blocks1[q] != blocks0[q]) {
            const int beta = static_cast<int>(q / (b * b));
            fd[j].push_back(n + beta * b + static_cast<int>(q % b));  // row a of block β
          }
        }
      }
      u[j] = saved;
    }
  }
  for (int j = 0; j < nxy; ++j) {
    std::sort(fd[j].begin(), fd[j].end());
    fd[j].erase(std::unique(fd[j].begin(), fd[j].end()), fd[j].end());
  }
  // The rules above over-approximate (the chain's Hessian of |e|² couples only like coordinates):
  // keep the entries whose difference quotient is nonzero at the start or at one of two nearby
  // points, every component of u and u̇ perturbed (so that entries vanishing at rest or at
  // μ = 0 are kept). Grouped: the columns of a group share no structural row, so each change is
  // that of one column. O(groups · nnz) per point.
  p.fd_entries.assign(nxy, {});
  for (int j = 0; j < nxy; ++j) {
    for (int i : fd[j]) p.fd_entries[j].emplace_back(i, -1);
  }
  GroupColumns();
  std::vector<std::vector<char>> keep(nxy);
  for (int j = 0; j < nxy; ++j) keep[j].assign(fd[j].size(), 0);
  std::vector<double> uu(nu_), ud(nu_), F(nu_), F_pert(nu_);
  for (int probe = 0; probe < 3; ++probe) {
    for (int j = 0; j < nu_; ++j) {
      uu[j] = u0[j], ud[j] = u_dot0[j];
      if (probe > 0) {
        uu[j] += 1e-3 * std::max(1.0, std::abs(u0[j])) * NextUniform(&seed);
        ud[j] += 1e-3 * std::max(1.0, std::abs(u_dot0[j])) * NextUniform(&seed);
      }
    }
    Residual(t0, uu.data(), ud.data(), F.data());
    const std::vector<double> saved = uu;
    for (const std::vector<int>& group : p.groups) {
      for (int j : group) uu[j] += 1e-6 * std::max(1.0, std::abs(uu[j]));
      Residual(t0, uu.data(), ud.data(), F_pert.data());
      for (int j : group) {
        uu[j] = saved[j];
        for (size_t q = 0; q < fd[j].size(); ++q) {
          if (F_pert[fd[j][q]] != F[fd[j][q]]) keep[j][q] = 1;
        }
      }
    }
  }
  w.mass_ready = false;
  for (int j = 0; j < nxy; ++j) {
    size_t kept = 0;
    for (size_t q = 0; q < fd[j].size(); ++q) {
      if (keep[j][q]) fd[j][kept++] = fd[j][q];
    }
    fd[j].resize(kept);
    columns[j] = fd[j];
  }
  // The exactly known blocks: c_j I, c_j M (the mass blocks), −Jᵀ, −Cᵀ (GGL), C in the P rows.
  for (int k = 0; k < n; ++k) columns[k].push_back(k);
  const int P_row0 = index3 ? 2 * n : ggl ? 2 * n + nk_ : -1;
  if (P_row0 >= 0) {
    for (const auto& e : w.jac_entries) {
      if (e.first < nc_) columns[e.second].push_back(P_row0 + static_cast<int>(e.first));
    }
  }
  for (int k = 0; k < n; ++k) {
    const int first = k - k % b;
    for (int a = 0; a < b; ++a) columns[n + k].push_back(n + first + a);
  }
  for (int r = 0; r < nk_; ++r) {
    for (int j : support[r]) {
      columns[2 * n + r].push_back(n + j);
      if (ggl && r < nc_) columns[2 * n + nk_ + r].push_back(j);
    }
  }
  p.col_ptr.assign(nu_ + 1, 0);
  p.row_ind.clear();
  for (int j = 0; j < nu_; ++j) {
    std::vector<int>& rows = columns[j];
    std::sort(rows.begin(), rows.end());
    rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
    p.row_ind.insert(p.row_ind.end(), rows.begin(), rows.end());
    p.col_ptr[j + 1] = static_cast<sunindextype>(p.row_ind.size());
  }
  p.values.assign(p.row_ind.size(), 0.0);
  auto pos = [&](int row, int col) -> long {
    const auto begin = p.row_ind.begin() + p.col_ptr[col];
    const auto end = p.row_ind.begin() + p.col_ptr[col + 1];
    const auto it = std::lower_bound(begin, end, static_cast<sunindextype>(row));
    return (it != end && *it == row) ? static_cast<long>(it - p.row_ind.begin()) : -1;
  };
  p.fd_entries.assign(nxy, {});
  for (int j = 0; j < nxy; ++j) {
    for (int i : fd[j]) p.fd_entries[j].emplace_back(i, pos(i, j));
  }
  p.x_diag.resize(n);
  for (int i = 0; i < n; ++i) p.x_diag[i] = pos(i, i);
  p.mass_entries.assign(static_cast<size_t>(n) * b, -1);
  for (int beta = 0; beta < n / b; ++beta) {
    for (int c = 0; c < b; ++c) {
      for (int a = 0; a < b; ++a) {
        p.mass_entries[(static_cast<size_t>(beta) * b + c) * b + a] =
            pos(n + beta * b + a, n + beta * b + c);
      }
    }
  }
  p.lambda_entries.resize(w.jac_entries.size());
  p.mu_entries.assign(w.jac_entries.size(), -1);
  p.P_entries.assign(w.jac_entries.size(), -1);
  for (size_t e = 0; e < w.jac_entries.size(); ++e) {
    const int r = static_cast<int>(w.jac_entries[e].first);
    const int c = static_cast<int>(w.jac_entries[e].second);
    p.lambda_entries[e] = pos(n + c, 2 * n + r);
    if (ggl && r < nc_) p.mu_entries[e] = pos(c, 2 * n + nk_ + r);
    if (P_row0 >= 0 && r < nc_) p.P_entries[e] = pos(P_row0 + r, c);
  }
  GroupColumns();
  stats_.jacobian_nonzeros = static_cast<long>(p.row_ind.size());
}

void IdaBaseline::Jacobian(double t, double cj, const double* u, const double* u_dot,
                           const double* F) {
  Workspace& w = *work_;
  SparsePattern& p = *pattern_;
  const int n = nq_;
  double h = 0.0;
  if (ida_mem_ != nullptr) Check(IDAGetCurrentStep(ida_mem_, &h), "IDAGetCurrentStep");

  // IDA's own increment (idaLsDenseDQJac), from the error weights and h.
  std::vector<double>& weights = w.weights;
  Weights(u, weights.data());
  const double srur = std::sqrt(std::numeric_limits<double>::epsilon());
  for (int j = 0; j < 2 * n; ++j) {
    double inc =
        std::max(srur * std::max(std::abs(u[j]), std::abs(h * u_dot[j])), 1.0 / weights[j]);
    if (h * u_dot[j] < 0.0) inc = -inc;
    w.inc[j] = (u[j] + inc) - u[j];
  }

  std::fill(p.values.begin(), p.values.end(), 0.0);
  std::copy(u, u + nu_, w.u_pert.begin());
  for (const std::vector<int>& group : p.groups) {
    for (int j : group) w.u_pert[j] = u[j] + w.inc[j];
    Residual(t, w.u_pert.data(), u_dot, w.F_pert.data());
    ++residual_evals_;
    ++stats_.residual_evals_jacobian;
    for (int j : group) {
      const double inv = 1.0 / w.inc[j];
      for (const auto& entry : p.fd_entries[j]) {
        p.values[entry.second] += (w.F_pert[entry.first] - F[entry.first]) * inv;
      }
      w.u_pert[j] = u[j];
    }
  }

  // The exactly known blocks, at the unperturbed x.
  Eigen::Map<const Vector> x(u, n);
  if (sparse_) {
    if (!system_.HasConstantMass() || !w.mass_ready) {
      system_.MassBlocks(t, x, w.mass_blocks.data());
      w.mass_ready = system_.HasConstantMass();
    }
    if (nk_ > 0) system_.JacobianValues(t, x, w.jac_values.data());
    for (int i = 0; i < n; ++i) p.values[p.x_diag[i]] += cj;
    for (size_t q = 0; q < p.mass_entries.size(); ++q) {
      p.values[p.mass_entries[q]] += cj * w.mass_blocks[q];
    }
    for (size_t e = 0; e < w.jac_values.size(); ++e) {
      p.values[p.lambda_entries[e]] -= w.jac_values[e];
      if (p.mu_entries[e] >= 0) p.values[p.mu_entries[e]] -= w.jac_values[e];
      if (p.P_entries[e] >= 0) p.values[p.P_entries[e]] += w.jac_values[e];
    }
    return;
  }
  if (!system_.HasConstantMass() || !w.mass_ready) {
    system_.Mass(t, x, w.M);
    w.mass_ready = system_.HasConstantMass();
  }
  if (nc_ > 0) system_.ConstraintJacobian(t, x, w.J.topRows(nc_));
  if (nv_ > 0) system_.VelocityConstraintMatrix(t, x, w.J.bottomRows(nv_));
  for (int i = 0; i < n; ++i) p.values[p.x_diag[i]] += cj;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const long k = p.mass[static_cast<size_t>(j) * n + i];
      if (k >= 0) {
        p.values[k] += cj * w.M(i, j);
      } else if (w.M(i, j) != 0.0) {
        ++stats_.pattern_misses;
      }
    }
    for (int i = 0; i < nk_; ++i) {
      const long k = p.lambda[static_cast<size_t>(j) * nk_ + i];
      if (k >= 0) {
        p.values[k] -= w.J(i, j);
      } else if (w.J(i, j) != 0.0) {
        ++stats_.pattern_misses;
      }
      if (options_.formulation == IdaFormulation::kGgl && i < nc_) {
        const long km = p.mu[static_cast<size_t>(j) * nc_ + i];
        if (km >= 0) {
          p.values[km] -= w.J(i, j);
        } else if (w.J(i, j) != 0.0) {
          ++stats_.pattern_misses;
        }
      }
    }
  }
}

Matrix IdaBaseline::GeneratedJacobian(double t, double cj, ConstVectorRef u, ConstVectorRef u_dot) {
  CheckState(nu_, u, "u", "GeneratedJacobian");
  CheckState(nu_, u_dot, "u_dot", "GeneratedJacobian");
  const Vector u_copy = u, u_dot_copy = u_dot;
  Vector F(nu_);
  ProbePattern(t, u_copy.data(), u_dot_copy.data());
  Residual(t, u_copy.data(), u_dot_copy.data(), F.data());
  Jacobian(t, cj, u_copy.data(), u_dot_copy.data(), F.data());
  const SparsePattern& p = *pattern_;
  Matrix dense = Matrix::Zero(nu_, nu_);
  for (int j = 0; j < nu_; ++j) {
    for (sunindextype k = p.col_ptr[j]; k < p.col_ptr[j + 1]; ++k) {
      dense(p.row_ind[k], j) = p.values[k];
    }
  }
  return dense;
}

void IdaBaseline::StartValues(double t0, ConstVectorRef x0, ConstVectorRef y0, VectorRef u0,
                              VectorRef u_dot0) const {
  CheckState(system_, x0, y0, "IdaBaseline start value");
  if (u0.size() != nu_ || u_dot0.size() != nu_) {
    std::ostringstream os;
    os << "IdaBaseline::StartValues: u0 and u_dot0 have " << u0.size() << " and " << u_dot0.size()
       << " components; the IDA state has " << nu_;
    throw Error(ReturnCode::kIllInput, os.str());
  }
  const int n = nq_;
  MultiplierOptions classical_options;
  classical_options.formulation = Formulation::kClassical;
  classical_options.x_weight = Weighting::kInverseMass;
  classical_options.y_weight = Weighting::kInverseMass;
  std::unique_ptr<SteppedRhs> classical;
  if (sparse_) {
    classical = std::make_unique<SparseMechanicalRhs>(system_, classical_options);
  } else {
    classical = std::make_unique<MechanicalRhs>(system_, classical_options);
  }
  Vector state(2 * n), state_dot(2 * n);
  state << x0, y0;
  classical->Evaluate(t0, state.data(), state_dot.data());
  classical->EvaluateForOutput(t0, state.data());
  u0.setZero();
  u_dot0.setZero();
  u0.head(n) = x0;
  u0.segment(n, n) = y0;
  u0.segment(2 * n, nk_) = classical->lambda();
  u_dot0.head(n) = y0;  // ẋ = y + Cᵀμ with μ₀ = 0
  u_dot0.segment(n, n) = state_dot.tail(n);
}

void IdaBaseline::Weights(const double* u, double* weights) {
  const Workspace& w = *work_;
  double h = 0.0;
  if (ida_mem_ != nullptr) IDAGetCurrentStep(ida_mem_, &h);
  // IDA sets the weights of the first step before it has chosen h: use the first-step guess.
  h = h != 0.0 ? std::abs(h) : first_step_guess_;
  for (int i = 0; i < nu_; ++i) {
    double weight = 1.0 / (options_.rtol * std::abs(u[i]) + w.atol[i]);
    if (w.scale[i] > 0.0 && h > 0.0) weight *= std::pow(h, w.scale[i]);
    weights[i] = weight;
  }
}

int IdaBaseline::ResidualFn(double t, N_Vector u, N_Vector u_dot, N_Vector F, void* user_data) {
  auto* self = static_cast<IdaBaseline*>(user_data);
  return GuardCallback(&self->error_, [&] {
    ++self->residual_evals_;
    self->Residual(t, N_VGetArrayPointer(u), N_VGetArrayPointer(u_dot), N_VGetArrayPointer(F));
  });
}

int IdaBaseline::JacobianFn(double t, double cj, N_Vector u, N_Vector u_dot, N_Vector F,
                            SUNMatrix J, void* user_data, N_Vector /*tmp1*/, N_Vector /*tmp2*/,
                            N_Vector /*tmp3*/) {
  auto* self = static_cast<IdaBaseline*>(user_data);
  return GuardCallback(&self->error_, [&] {
    self->Jacobian(t, cj, N_VGetArrayPointer(u), N_VGetArrayPointer(u_dot), N_VGetArrayPointer(F));
    // IDA zeroes the matrix (pattern included) before every call: write all of it.
    const SparsePattern& p = *self->pattern_;
    std::copy(p.col_ptr.begin(), p.col_ptr.end(), SUNSparseMatrix_IndexPointers(J));
    std::copy(p.row_ind.begin(), p.row_ind.end(), SUNSparseMatrix_IndexValues(J));
    std::copy(p.values.begin(), p.values.end(), SUNSparseMatrix_Data(J));
  });
}

int IdaBaseline::WeightFn(N_Vector u, N_Vector weights, void* user_data) {
  auto* self = static_cast<IdaBaseline*>(user_data);
  return GuardCallback(&self->error_,
                       [&] { self->Weights(N_VGetArrayPointer(u), N_VGetArrayPointer(weights)); });
}

RunSummary IdaBaseline::Run(double t0, ConstVectorRef x0, ConstVectorRef y0, double t_end,
                            double output_every, const OutputFn& output) {
  CheckState(system_, x0, y0, "IdaBaseline start value");
  if (!std::isfinite(t0) || !std::isfinite(t_end) || !(t_end > t0) || !(output_every >= 0.0) ||
      !std::isfinite(output_every)) {
    throw Error(ReturnCode::kIllInput,
                "expected finite t0 < t_end and output_every >= 0 (0: every step)");
  }
  const int n = nq_;
  RunSummary summary;
  summary.t_final = t0;
  stats_ = IdaStats();
  stats_.state_size = nu_;
  error_.Clear();
  residual_evals_ = 0;
  work_->mass_ready = false;
  std::string ida_message;

  long next_k = 1;
  auto output_time = [&](long k) {
    if (output_every == 0.0) return t_end;
    const double t = t0 + static_cast<double>(k) * output_every;
    return (t >= t_end - 1e-12 * std::max(1.0, std::abs(t_end))) ? t_end : t;
  };
  // With interpolated outputs IDA's only stop time is t_end; the output times in between are
  // read from its interpolating polynomial (IDAGetSolution).
  const bool interpolate = options_.interpolate_outputs && output_every > 0.0;
  double t_stop = interpolate ? t_end : output_time(next_k);

  // Violations at the start and at every accepted step end; output at the output times.
  auto record = [&](double t, const double* u) {
    double max_P = 0.0, max_V = 0.0;
    Violations(t, u, &max_P, &max_V);
    summary.max_abs_P = std::max(summary.max_abs_P, max_P);
    summary.max_abs_V = std::max(summary.max_abs_V, max_V);
  };
  const Vector zero_mu = Vector::Zero(nc_);
  auto write = [&](double t, const double* u) {
    if (!output) return;
    Eigen::Map<const Vector> x(u, n), y(u + n, n), lambda(u + 2 * n, nk_);
    if (options_.formulation == IdaFormulation::kGgl) {
      output(t, x, y, lambda, Eigen::Map<const Vector>(u + 2 * n + nk_, nc_));
    } else {
      output(t, x, y, lambda, zero_mu);
    }
  };

  try {
    internal::ContextHandle ctx = internal::MakeContext();
    internal::NVectorHandle uu(N_VNew_Serial(nu_, ctx.get()));
    internal::NVectorHandle up(N_VNew_Serial(nu_, ctx.get()));
    internal::NVectorHandle id(N_VNew_Serial(nu_, ctx.get()));
    internal::NVectorHandle atol(N_VNew_Serial(nu_, ctx.get()));
    internal::NVectorHandle u_out(N_VNew_Serial(nu_, ctx.get()));
    if (!uu || !up || !id || !atol || !u_out) {
      throw Error(ReturnCode::kInternal, "N_VNew_Serial failed");
    }
    // The same optimised vector operations as dlm's own drivers (Debian's SUNDIALS is built
    // without optimisation; serial_vector_ops.h), so that the comparison is of the methods.
    internal::UseEigenSerialOps(uu.get());  // IDA's work vectors are clones of uu
    internal::UseEigenSerialOps(up.get());
    double* u = N_VGetArrayPointer(uu.get());
    double* u_dot = N_VGetArrayPointer(up.get());
    Eigen::Map<Vector> u_map(u, nu_), u_dot_map(u_dot, nu_);
    StartValues(t0, x0, y0, u_map, u_dot_map);
    {
      std::vector<double> F(nu_);
      Residual(t0, u, u_dot, F.data());
      for (double v : F) stats_.initial_residual = std::max(stats_.initial_residual, std::abs(v));
    }
    record(t0, u);
    write(t0, u);

    double* id_data = N_VGetArrayPointer(id.get());
    std::fill(id_data, id_data + nu_, 0.0);
    std::fill(id_data, id_data + 2 * n, 1.0);
    if (options_.formulation == IdaFormulation::kIndex3 && options_.exclude_index3_velocities) {
      std::fill(id_data + n, id_data + 2 * n, 0.0);  // error-test mask only (see the header)
    }
    std::copy(work_->atol.begin(), work_->atol.end(), N_VGetArrayPointer(atol.get()));

    IdaHandle mem(IDACreate(ctx.get()));
    if (!mem) throw Error(ReturnCode::kInternal, "IDACreate failed");
    ida_mem_ = mem.get();
    Check(IDASetErrHandlerFn(mem.get(), &internal::KeepSundialsMessage, &ida_message),
          "IDASetErrHandlerFn");
    Check(IDAInit(mem.get(), &IdaBaseline::ResidualFn, t0, uu.get(), up.get()), "IDAInit");
    Check(IDASetUserData(mem.get(), this), "IDASetUserData");
    if (options_.scale_by_step) {
      // The weights of the first step are set before IDA has chosen h. So choose it here with
      // IDA's own rule (ida.c, IDASolve): h₀ = min(0.001 (t_stop − t0), 0.5/‖u̇₀‖), the WRMS
      // norm over the components in the error test, with the unscaled weights.
      first_step_guess_ = options_.initial_step;
      if (first_step_guess_ == 0.0) {
        first_step_guess_ = 1e-3 * (t_stop - t0);
        double sum = 0.0;
        for (int i = 0; i < nu_; ++i) {
          if (options_.suppress_alg && id_data[i] == 0.0) continue;
          const double v = u_dot[i] / (options_.rtol * std::abs(u[i]) + work_->atol[i]);
          sum += v * v;
        }
        const double norm = std::sqrt(sum / nu_);  // N_VWrmsNormMask divides by all of N
        if (norm > 0.5 / first_step_guess_) first_step_guess_ = 0.5 / norm;
        Check(IDASetInitStep(mem.get(), first_step_guess_), "IDASetInitStep");
      }
      Check(IDAWFtolerances(mem.get(), &IdaBaseline::WeightFn), "IDAWFtolerances");
    } else {
      Check(IDASVtolerances(mem.get(), options_.rtol, atol.get()), "IDASVtolerances");
    }
    Check(IDASetId(mem.get(), id.get()), "IDASetId");
    Check(IDASetSuppressAlg(mem.get(), options_.suppress_alg ? SUNTRUE : SUNFALSE),
          "IDASetSuppressAlg");
    Check(IDASetMaxOrd(mem.get(), options_.max_order), "IDASetMaxOrd");
    if (options_.initial_step > 0.0) {
      Check(IDASetInitStep(mem.get(), options_.initial_step), "IDASetInitStep");
    }
    if (options_.max_step > 0.0)
      Check(IDASetMaxStep(mem.get(), options_.max_step), "IDASetMaxStep");

    MatrixHandle A;
    LinearSolverHandle LS;
    if (options_.linear_solver == "klu") {
      ProbePattern(t0, u, u_dot);
      A.reset(SUNSparseMatrix(nu_, nu_, stats_.jacobian_nonzeros, CSC_MAT, ctx.get()));
      if (!A) throw Error(ReturnCode::kInternal, "SUNSparseMatrix failed");
      LS.reset(SUNLinSol_KLU(uu.get(), A.get(), ctx.get()));
      if (!LS) throw Error(ReturnCode::kInternal, "SUNLinSol_KLU failed");
      // AMD: COLAMD gave 1.8× the fill and 3× the time (docs/sundials.md "KLU orderings").
      Check(SUNLinSol_KLUSetOrdering(LS.get(), 0), "SUNLinSol_KLUSetOrdering");
      Check(IDASetLinearSolver(mem.get(), LS.get(), A.get()), "IDASetLinearSolver");
      Check(IDASetJacFn(mem.get(), &IdaBaseline::JacobianFn), "IDASetJacFn");
    } else {
      A.reset(SUNDenseMatrix(nu_, nu_, ctx.get()));
      if (!A) throw Error(ReturnCode::kInternal, "SUNDenseMatrix failed");
      LS.reset(SUNLinSol_Dense(uu.get(), A.get(), ctx.get()));
      if (!LS) throw Error(ReturnCode::kInternal, "SUNLinSol_Dense failed");
      Check(IDASetLinearSolver(mem.get(), LS.get(), A.get()), "IDASetLinearSolver");
    }
    Check(IDASetStopTime(mem.get(), t_stop), "IDASetStopTime");

    double t = t0;
    for (;;) {
      if (summary.steps >= options_.max_steps) {
        std::ostringstream os;
        os << "max_steps = " << options_.max_steps << " steps taken, reaching only t = " << t
           << " of t_end = " << t_end;
        summary.status = ReturnCode::kIntegratorFailure;
        summary.message = os.str();
        break;
      }
      double t_ret = t;
      const int flag = IDASolve(mem.get(), t_stop, &t_ret, uu.get(), up.get(), IDA_ONE_STEP);
      if (flag < 0) {
        std::ostringstream os;
        os << FlagName(flag) << " at t = " << t;
        if (error_.failed())
          os << ": " << error_.message();
        else if (!ida_message.empty())
          os << ": " << ida_message;
        summary.status = error_.failed() && error_.code() != ReturnCode::kRecoverable &&
                                 error_.code() != ReturnCode::kNonFinite
                             ? error_.code()
                             : ReturnCode::kIntegratorFailure;
        summary.message = os.str();
        break;
      }
      error_.Clear();  // a recoverable callback failure that IDA retried past
      ++summary.steps;
      t = t_ret;
      summary.t_final = t;
      double h_used = 0.0;
      int order = 0;
      IDAGetLastStep(mem.get(), &h_used);
      IDAGetLastOrder(mem.get(), &order);
      stats_.last_order = order;
      stats_.max_order_used = std::max(stats_.max_order_used, order);
      stats_.min_step = summary.steps == 1 ? h_used : std::min(stats_.min_step, h_used);
      stats_.max_step = std::max(stats_.max_step, h_used);
      record(t, u);
      if (interpolate) {
        for (double t_out = output_time(next_k); t_out < t_end && t_out <= t;
             t_out = output_time(++next_k)) {
          Check(IDAGetDky(mem.get(), t_out, 0, u_out.get()), "IDAGetDky");
          const double* u_at = N_VGetArrayPointer(u_out.get());
          record(t_out, u_at);
          write(t_out, u_at);
        }
      }
      if (output_every == 0.0 || flag == IDA_TSTOP_RETURN) write(t, u);
      if (flag == IDA_TSTOP_RETURN) {
        if (t_stop == t_end) break;
        t_stop = output_time(++next_k);
        Check(IDASetStopTime(mem.get(), t_stop), "IDASetStopTime");
      }
    }

    long netf = 0, ncfn = 0, nni = 0, nje = 0, nsetups = 0, nre = 0, nre_ls = 0;
    IDAGetNumErrTestFails(mem.get(), &netf);
    IDAGetNumNonlinSolvConvFails(mem.get(), &ncfn);
    IDAGetNumNonlinSolvIters(mem.get(), &nni);
    IDAGetNumJacEvals(mem.get(), &nje);
    IDAGetNumLinSolvSetups(mem.get(), &nsetups);
    IDAGetNumResEvals(mem.get(), &nre);
    IDAGetNumLinResEvals(mem.get(), &nre_ls);
    stats_.error_test_failures = netf;
    stats_.convergence_failures = ncfn;
    stats_.newton_iterations = nni;
    stats_.jacobian_evals = nje;
    stats_.linear_setups = nsetups;
    stats_.residual_evals_ida = nre;
    stats_.residual_evals_jacobian += nre_ls;  // IDA's dense difference quotients
    summary.rejected_steps = netf + ncfn;
    summary.factorizations = nsetups;
    ida_mem_ = nullptr;
  } catch (const Error& e) {
    ida_mem_ = nullptr;
    summary.status = e.code();
    summary.message = e.what();
  } catch (const std::exception& e) {
    ida_mem_ = nullptr;
    summary.status = ReturnCode::kInternal;
    summary.message = e.what();
  }
  summary.rhs_evals = residual_evals_;
  return summary;
}

}  // namespace dlm
