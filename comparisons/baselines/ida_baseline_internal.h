// SPDX-License-Identifier: BSD-3-Clause
// Internal to the IDA baseline (ida_baseline.h): the workspace and the sparse-pattern storage
// shared by its implementation files (ida_options.cc, ida_residual.cc, ida_pattern.cc,
// ida_jacobian.cc, ida_baseline.cc), and small helpers they all use. Not installed.
#ifndef DLM_COMPARISONS_BASELINES_IDA_BASELINE_INTERNAL_H_
#define DLM_COMPARISONS_BASELINES_IDA_BASELINE_INTERNAL_H_

#include <ida/ida.h>
#include <sundials/sundials_types.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "baselines/ida_baseline.h"
#include "dlm/internal/sundials_flags.h"

namespace dlm {

// Model evaluations and scratch storage, sized once in the constructor.
struct IdaBaseline::Workspace {
  Matrix M;  // n×n, M(x) (dense path only)
  Matrix J;  // nk×n, [C; A] (dense path only)
  // Declared structure (sparse path only): J's pattern and values, M's diagonal blocks.
  std::vector<std::pair<std::int64_t, std::int64_t>> jac_entries;  // (row, column) of J
  std::vector<double> jac_values;   // values of jac_entries at the current x
  int block = 0;                    // b, the size of M's diagonal blocks
  std::vector<double> mass_blocks;  // n/b blocks of b×b, column-major
  Vector f;                         // n, B + F
  Vector P;                         // m
  Vector d;                         // m, −P_t
  Vector b;                         // nv
  Vector V;                         // nk, [C y − d; A y − b]
  std::vector<double> u_pert;       // nu, perturbed state for difference quotients
  std::vector<double> F_pert;       // nu, residual there
  std::vector<double> inc;          // nu, increments of the difference quotients
  std::vector<double> weights;      // nu, error weights
  std::vector<double> atol;         // nu, absolute tolerances
  std::vector<int> scale;           // nu, h-power of each weight (0: none, 1: h, 2: h²)
  bool mass_ready = false;          // M holds the constant mass matrix
  // The point of the last one-pass evaluation (dense path): M, J hold their values at
  // (t_evaluated, x_evaluated) when `evaluated`, so that the Jacobian at the point of the residual
  // IDA has just computed reuses them.
  Vector x_evaluated;  // n
  double t_evaluated = 0.0;
  bool evaluated = false;
  // The model's second-order terms (analytic Jacobian only, TangentOutputs): K = ∂(M ẏ − f)/∂x,
  // f_y = ∂f/∂y, H = ∂(Cᵀλ)/∂x, H_mu = ∂(Cᵀμ)/∂x (GGL), G = ∂(C y − d)/∂x; and the whole
  // Newton matrix (nu × nu) when it is gathered into a sparse pattern.
  Matrix K, f_y, H, H_mu, G, newton;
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
  std::vector<long> P_dense;  // m×n, column-major: position of (P row i, j) for C(i,j), or −1
  // Declared structure: the positions of the exactly known blocks, entry by entry.
  std::vector<long> mass_entries;    // n·b, like mass_blocks: position of (n+βb+a, n+βb+c)
  std::vector<long> lambda_entries;  // per J entry (r, c): position of (n+c, 2n+r), −J(r,c)
  std::vector<long> mu_entries;      // per J entry (r, c), r < m (GGL): (c, 2n+nk+r), or −1
  std::vector<long> P_entries;  // per J entry (r, c), r < m: position of ∂P_r/∂x_c = C(r,c)
                                // in the P row (index 3, GGL), or −1
};

namespace ida_internal {

/// IDA's flag name for `flag` (sundials_flags.h).
inline std::string FlagName(int flag) { return internal::FlagName(&IDAGetReturnFlagName, flag); }
/// Throws Error(kInternal) naming `call` and IDA's flag name when flag < 0.
inline void Check(int flag, const char* call) {
  internal::CheckFlag(flag, call, &IDAGetReturnFlagName);
}

// A deterministic pseudo-random number in [−1, 1] (64-bit LCG) for the pattern probes.
inline double NextUniform(std::uint64_t* state) {
  *state = *state * 6364136223846793005ULL + 1442695040888963407ULL;
  return static_cast<double>(*state >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

// Throws Error(kNonFinite) naming the first non-finite residual component.
void CheckFinite(double t, const double* F, int size);

}  // namespace ida_internal
}  // namespace dlm

#endif  // DLM_COMPARISONS_BASELINES_IDA_BASELINE_INTERNAL_H_
