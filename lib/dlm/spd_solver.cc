// SPDX-License-Identifier: BSD-3-Clause
// The SpdSolver seam: back-end names, options, the factory, the availability query, the `auto`
// rule (Choose) and the `auto` back end that applies it, plus the parts every back end shares
// (spd_solver_backends.h): pattern validation, the protocol checks, the counters, and the
// diagnosis of a refused S with its numerical rank.
#include "dlm/internal/spd_solver.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iterator>
#include <sstream>
#include <utility>

#include <Eigen/Dense>
#include <Eigen/OrderingMethods>
#include <Eigen/SparseQR>
#include <amd.h>
#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/cuthill_mckee_ordering.hpp>

#include "dlm/error.h"
#include "dlm/internal/spd_solver_backends.h"

namespace dlm {
namespace {

constexpr const char* kNames[] = {"dense", "klu", "cholesky", "banded", "auto"};
constexpr LinearSolverKind kKinds[] = {LinearSolverKind::kDense, LinearSolverKind::kKlu,
                                       LinearSolverKind::kCholesky, LinearSolverKind::kBanded,
                                       LinearSolverKind::kAuto};

// Largest n for which Diagnose computes the eigenvalues of S (O(n³), failure path only);
// larger S get their rank from a sparse QR factorisation.
constexpr std::int64_t kEigenvalueDiagnosisLimit = 1000;

// ---------------------------------------------------------------------------------------------
// The cost model behind Choose: each back end's CPU time in ns for one Factorize plus one
// Solve with 2 columns, as a sum of per-operation costs. The constants were fitted to CPU times
// measured on the development machine (Release, 2 shared cores, reference BLAS/LAPACK, Eigen
// without -march) on tridiagonal chains (n = 1 … 10⁶), full bands (n = 20000, kd = 1 … 32), dense
// patterns (n = 2 … 1000) and K×K nets (K = 3 … 200); spd_solver_benchmark prints the chain and
// net part; the measured CPU times per row are in docs/notes/spd_solver_cost_model.md, and
// so: banded wins for chains (dpttrf) and for full bands from kd ≈ 8, cholesky for nets and
// everything irregular, dense only for (nearly) full S beyond n ≈ 30. KLU is never chosen: on
// SPD S it factorises L and U (twice the entries of L D Lᵀ) and searches for pivots; it measured
// 1.2–4× the time of cholesky, slowest where the fill is largest.
//
//   dense     kDenseNsPerRow · n + kDenseNsPerEntry · n² + kDenseNsPerFlop · n³/3
//   banded    kd ≤ 1:  kTridiagonalNs + kTridiagonalNsPerRow · n
//             kd ≥ 2:  kBandNs + n (kBandNsPerRow + kBandNsPerRowAndKd · kd)
//                      + kBandNsPerMultiplySubtract · Σ_j k_j (k_j + 1)/2,  k_j = min(kd, n−1−j)
//   cholesky  kLdlNs + kLdlNsPerRow · n + kLdlNsPerEntry · nnz(L)
//             + kLdlNsPerMultiplySubtract · (multiply-subtracts of L D Lᵀ), both from AMD
// ---------------------------------------------------------------------------------------------
constexpr double kDenseNsPerRow = 50.0;
constexpr double kDenseNsPerEntry = 2.5;
constexpr double kDenseNsPerFlop = 0.08;
constexpr double kTridiagonalNs = 30.0;
constexpr double kTridiagonalNsPerRow = 17.0;
constexpr double kBandNs = 50.0;
constexpr double kBandNsPerRow = 46.0;
constexpr double kBandNsPerRowAndKd = 1.5;
constexpr double kBandNsPerMultiplySubtract = 0.7;
constexpr double kLdlNs = 10.0;
constexpr double kLdlNsPerRow = 22.0;
constexpr double kLdlNsPerEntry = 3.5;
constexpr double kLdlNsPerMultiplySubtract = 1.0;

double DenseCost(double n) {
  return kDenseNsPerRow * n + kDenseNsPerEntry * n * n + kDenseNsPerFlop * n * n * n / 3.0;
}

double BandedCost(double n, double kd) {
  if (kd <= 1.0) return kTridiagonalNs + kTridiagonalNsPerRow * n;
  kd = std::min(kd, n - 1.0);
  // Σ_j k_j (k_j + 1)/2: n − kd columns with kd below the diagonal, then kd − 1, …, 0.
  const double multiply_subtracts =
      (n - kd) * kd * (kd + 1.0) / 2.0 + (kd - 1.0) * kd * (kd + 1.0) / 6.0;
  return kBandNs + n * (kBandNsPerRow + kBandNsPerRowAndKd * kd) +
         kBandNsPerMultiplySubtract * multiply_subtracts;
}

double CholeskyCost(const internal::SpdStructure& s) {
  return kLdlNs + kLdlNsPerRow * static_cast<double>(s.n) + kLdlNsPerEntry * s.amd_lnz +
         kLdlNsPerMultiplySubtract * s.amd_multiply_subtracts;
}

// The largest (kd + 1)·n that the banded back end stores: as much as the dense back end's
// largest matrix.
constexpr double kMaxBandEntries =
    static_cast<double>(SpdSolver::DenseLimit()) * static_cast<double>(SpdSolver::DenseLimit());

// The `auto` back end: resolves its kind at Analyze time with Choose and forwards to it. Its
// counters are the sums of the counters of the back ends it has used.
class AutoSpdSolver final : public SpdSolver {
 public:
  explicit AutoSpdSolver(const LinearSolverOptions& options) : options_(options) {}

  const char* name() const override { return ToString(LinearSolverKind::kAuto); }

  void Analyze(const SparseMatrix& S) override {
    std::string why;
    const LinearSolverKind kind = Choose(S, &why);
    if (chosen_ == nullptr || kind != chosen_kind_) {
      LinearSolverOptions options = options_;
      options.kind = kind;
      chosen_ = SpdSolver::Create(options);
      chosen_kind_ = kind;
    }
    why_ = std::move(why);
    const SpdSolverStats before = chosen_->stats();
    chosen_->Analyze(S);
    Accumulate(before);
  }

  bool Factorize(const SparseMatrix& S) override {
    RequireChosen("Factorize");
    const SpdSolverStats before = chosen_->stats();
    const bool ok = chosen_->Factorize(S);
    Accumulate(before);
    return ok;
  }

  void Solve(MatrixRef B) override {
    RequireChosen("Solve");
    const SpdSolverStats before = chosen_->stats();
    chosen_->Solve(B);
    Accumulate(before);
  }

  std::string Diagnose() const override {
    if (chosen_ == nullptr) return "auto: nothing has been analysed";
    return chosen_->Diagnose() + " (auto chose " + ToString(chosen_kind_) + ": " + why_ + ")";
  }

 private:
  void RequireChosen(const char* what) const {
    if (chosen_ == nullptr) {
      throw Error(ReturnCode::kIllInput,
                  std::string("SpdSolver(auto): ") + what + " called before Analyze");
    }
  }
  // Adds what the chosen back end did since `before` (no allocation).
  void Accumulate(const SpdSolverStats& before) {
    const SpdSolverStats& now = chosen_->stats();
    stats_.analyses += now.analyses - before.analyses;
    stats_.factorizations += now.factorizations - before.factorizations;
    stats_.full_factorizations += now.full_factorizations - before.full_factorizations;
    stats_.solves += now.solves - before.solves;
  }

  const LinearSolverOptions options_;
  std::unique_ptr<SpdSolver> chosen_;
  LinearSolverKind chosen_kind_ = LinearSolverKind::kAuto;
  std::string why_;
};

// The numerical rank of a symmetric S and, when it is known, whether S is indefinite.
struct RankEstimate {
  std::int64_t rank = 0;
  bool from_eigenvalues = false;
  double min_eigenvalue = 0.0;
  double max_eigenvalue = 0.0;
};

// Eigenvalues for n ≤ kEigenvalueDiagnosisLimit: rank = #{|λ_i| > relative_pivot · max |λ|},
// the criterion the pivots are held to. Above, Eigen's rank-revealing sparse QR with its default
// threshold (20 (m + n) ε max_j ‖S_j‖).
RankEstimate NumericalRank(const SparseMatrix& S, double relative_pivot) {
  RankEstimate estimate;
  const std::int64_t n = S.rows();
  if (n <= kEigenvalueDiagnosisLimit) {
    const Matrix dense = Matrix(S);
    Eigen::SelfAdjointEigenSolver<Matrix> eig(dense, Eigen::EigenvaluesOnly);
    const Vector& ev = eig.eigenvalues();
    const double largest = ev.cwiseAbs().maxCoeff();
    for (Eigen::Index i = 0; i < ev.size(); ++i) {
      if (std::abs(ev[i]) > relative_pivot * largest) ++estimate.rank;
    }
    estimate.from_eigenvalues = true;
    estimate.min_eigenvalue = ev.minCoeff();
    estimate.max_eigenvalue = ev.maxCoeff();
    return estimate;
  }
  Eigen::SparseQR<SparseMatrix, Eigen::COLAMDOrdering<std::int64_t>> qr(S);
  estimate.rank = qr.info() == Eigen::Success ? static_cast<std::int64_t>(qr.rank()) : -1;
  return estimate;
}

}  // namespace

const char* ToString(LinearSolverKind kind) {
  for (std::size_t i = 0; i < std::size(kKinds); ++i) {
    if (kKinds[i] == kind) return kNames[i];
  }
  return "unknown";
}

bool FromString(const std::string& name, LinearSolverKind* kind) {
  for (std::size_t i = 0; i < std::size(kKinds); ++i) {
    if (name == kNames[i]) {
      *kind = kKinds[i];
      return true;
    }
  }
  return false;
}

std::vector<std::string> LinearSolverNames() {
  return std::vector<std::string>(std::begin(kNames), std::end(kNames));
}

bool LinearSolverOptions::IsValid(std::string* why) const {
  std::ostringstream os;
  if (std::strcmp(ToString(kind), "unknown") == 0) {
    os << "kind " << static_cast<int>(kind) << " is not a linear solver kind";
  } else if (!(klu_rcond_threshold >= 0.0 && klu_rcond_threshold < 1.0)) {
    os << "klu_rcond_threshold = " << klu_rcond_threshold << ": expected a number in [0, 1)";
  } else if (!(relative_pivot >= 0.0 && relative_pivot < 1.0)) {
    os << "relative_pivot = " << relative_pivot << ": expected a number in [0, 1)";
  } else {
    return true;
  }
  if (why != nullptr) *why = os.str();
  return false;
}

std::unique_ptr<SpdSolver> SpdSolver::Create(const LinearSolverOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw Error(ReturnCode::kIllInput, "LinearSolverOptions: " + why);
  if (!IsAvailable(options.kind)) {
    throw Error(ReturnCode::kIllInput, std::string("linear solver '") + ToString(options.kind) +
                                           "' is not available in this build");
  }
  switch (options.kind) {
    case LinearSolverKind::kDense:
      return internal::CreateDenseSpdSolver(options);
    case LinearSolverKind::kKlu:
      return internal::CreateKluSpdSolver(options);
    case LinearSolverKind::kCholesky:
      return internal::CreateCholeskySpdSolver(options);
    case LinearSolverKind::kBanded:
      return internal::CreateBandedSpdSolver(options);
    case LinearSolverKind::kAuto:
      return std::make_unique<AutoSpdSolver>(options);
  }
  throw Error(ReturnCode::kInternal, "SpdSolver::Create: unhandled kind");
}

// Every back end is compiled in: KLU, LDL and AMD (SuiteSparse), LAPACK and Boost.Graph are
// required dependencies of dlm_core.
bool SpdSolver::IsAvailable(LinearSolverKind kind) {
  return std::strcmp(ToString(kind), "unknown") != 0;
}

// The rule: estimate each candidate's time per Factorize + Solve(2 columns) from the pattern
// (RCM bandwidth, AMD's nnz(L) and flop count) with the cost model above and take the cheapest;
// dense only up to DenseLimit(), banded only when its band fits the storage limit. In practice:
// banded for chains at every n ≥ 3 and for full bands from kd ≈ 8, cholesky for nets and other
// irregular patterns, dense for (nearly) full S with n ≳ 30.
LinearSolverKind SpdSolver::Choose(const SparseMatrix& S, std::string* why) {
  const internal::SpdStructure s = internal::AnalyzeStructure(S);
  const double n = static_cast<double>(s.n);
  const double kd = static_cast<double>(s.rcm_bandwidth);
  const double dense = s.n <= DenseLimit() ? DenseCost(n) : HUGE_VAL;
  const double banded = (kd + 1.0) * n <= kMaxBandEntries ? BandedCost(n, kd) : HUGE_VAL;
  const double cholesky = CholeskyCost(s);
  LinearSolverKind kind = LinearSolverKind::kCholesky;
  double best = cholesky;
  if (banded < best) {
    kind = LinearSolverKind::kBanded;
    best = banded;
  }
  if (dense < best) {
    kind = LinearSolverKind::kDense;
    best = dense;
  }
  if (why != nullptr) {
    std::ostringstream os;
    os.precision(3);
    os << "n = " << s.n << ", nnz = " << s.nnz << ", RCM bandwidth " << s.rcm_bandwidth
       << ", AMD nnz(L) " << s.amd_lnz << "; estimated ns per factorisation and solve: dense "
       << dense << ", banded " << banded << ", cholesky " << cholesky;
    *why = os.str();
  }
  return kind;
}

namespace internal {

void ValidateSpdPattern(const SparseMatrix& S) {
  std::ostringstream os;
  if (S.rows() != S.cols()) {
    os << "S is " << S.rows() << "×" << S.cols() << ": an SPD solver needs a square matrix";
  } else if (!S.isCompressed()) {
    os << "S is not in compressed form: call makeCompressed() first";
  } else {
    const std::int64_t n = S.cols();
    const std::int64_t* outer = S.outerIndexPtr();
    const std::int64_t* inner = S.innerIndexPtr();
    for (std::int64_t j = 0; j < n && os.tellp() == 0; ++j) {
      for (std::int64_t p = outer[j]; p < outer[j + 1]; ++p) {
        if (inner[p] < 0 || inner[p] >= n || (p > outer[j] && inner[p] <= inner[p - 1])) {
          os << "S: the row indices of column " << j << " are not sorted, unique and in range";
          break;
        }
      }
    }
    if (os.tellp() == 0) {
      // Structural symmetry: the pattern of Sᵀ (sorted by construction) equals that of S.
      const SparseMatrix T = S.transpose();
      if (!std::equal(outer, outer + n + 1, T.outerIndexPtr()) ||
          !std::equal(inner, inner + S.nonZeros(), T.innerIndexPtr())) {
        os << "S: the pattern is not symmetric (store both triangles of S)";
      }
    }
  }
  if (os.tellp() != 0) throw Error(ReturnCode::kIllInput, os.str());
}

SpdSolverBackend::SpdSolverBackend(const LinearSolverOptions& options) : options_(options) {}

void SpdSolverBackend::Analyze(const SparseMatrix& S) {
  ValidateSpdPattern(S);
  const std::int64_t n = S.cols();
  const std::int64_t nz = S.nonZeros();
  if (analysed_ && n == n_ && nz == nnz() &&
      std::equal(outer_.begin(), outer_.end(), S.outerIndexPtr()) &&
      std::equal(inner_.begin(), inner_.end(), S.innerIndexPtr())) {
    return;  // the analysed pattern: nothing to do
  }
  analysed_ = false;
  factorized_ = false;
  n_ = n;
  outer_.assign(S.outerIndexPtr(), S.outerIndexPtr() + n + 1);
  inner_.assign(S.innerIndexPtr(), S.innerIndexPtr() + nz);
  diagonal_.assign(n, -1);
  for (std::int64_t j = 0; j < n; ++j) {
    for (std::int64_t p = outer_[j]; p < outer_[j + 1]; ++p) {
      if (inner_[p] == j) diagonal_[j] = p;
    }
  }
  refused_values_.assign(nz, 0.0);
  refusal_ = Refusal();
  if (n > 0) AnalyzePattern();
  analysed_ = true;
  ++stats_.analyses;
}

bool SpdSolverBackend::Factorize(const SparseMatrix& S) {
  if (!analysed_) {
    throw Error(ReturnCode::kIllInput,
                std::string("SpdSolver(") + name() + "): Factorize called before Analyze");
  }
  if (S.rows() != n_ || S.cols() != n_ || S.nonZeros() != nnz() || !S.isCompressed()) {
    throw Error(ReturnCode::kIllInput, std::string("SpdSolver(") + name() +
                                           "): S is not in the analysed pattern (" +
                                           std::to_string(n_) + "×" + std::to_string(n_) + ", " +
                                           std::to_string(nnz()) + " entries)");
  }
#ifndef NDEBUG
  if (!std::equal(outer_.begin(), outer_.end(), S.outerIndexPtr()) ||
      !std::equal(inner_.begin(), inner_.end(), S.innerIndexPtr())) {
    throw Error(ReturnCode::kIllInput,
                std::string("SpdSolver(") + name() + "): S is not in the analysed pattern");
  }
#endif
  factorized_ = false;
  refusal_ = Refusal();
  if (n_ == 0) {
    factorized_ = true;
    return true;
  }
  const double* values = S.valuePtr();
  double max_diagonal = 0.0;
  for (std::int64_t j = 0; j < n_; ++j) {
    if (diagonal_[j] >= 0) max_diagonal = std::max(max_diagonal, std::abs(values[diagonal_[j]]));
  }
  const double floor = options_.relative_pivot * max_diagonal;
  Refusal refusal;
  refusal.floor = floor;
  if (FactorizeValues(values, floor, &refusal)) {
    factorized_ = true;
    return true;
  }
  refusal_ = refusal;
  if (refusal_.kind == Refusal::Kind::kNone) refusal_.kind = Refusal::Kind::kBackEnd;
  std::copy(values, values + nnz(), refused_values_.begin());
  return false;
}

void SpdSolverBackend::Solve(MatrixRef B) {
  if (!factorized_) {
    throw Error(ReturnCode::kIllInput,
                std::string("SpdSolver(") + name() + "): Solve needs a successful Factorize first");
  }
  if (B.rows() != n_) {
    throw Error(ReturnCode::kIllInput, std::string("SpdSolver(") + name() + "): B has " +
                                           std::to_string(B.rows()) + " rows, S has " +
                                           std::to_string(n_));
  }
  ++stats_.solves;
  if (n_ > 0 && B.cols() > 0) SolveInPlace(B);
}

// "S (n×n) is singular: numerical rank r of n, eigenvalues from a to b; <back end> found the
// pivot d = v at step k of n (row i), not above the floor f = relative_pivot · max |S_jj|."
std::string SpdSolverBackend::Diagnose() const {
  std::ostringstream os;
  os.precision(3);
  if (refusal_.kind == Refusal::Kind::kNone) {
    os << name() << ": the last Factorize did not refuse S";
    return os.str();
  }
  const Eigen::Map<const SparseMatrix> map(n_, n_, nnz(), outer_.data(), inner_.data(),
                                           refused_values_.data());
  const SparseMatrix S = map;
  os << "S (" << n_ << "×" << n_ << ") ";
  if (!std::all_of(refused_values_.begin(), refused_values_.end(),
                   [](double v) { return std::isfinite(v); })) {
    os << "has non-finite entries";
    return os.str();
  }
  const RankEstimate rank = NumericalRank(S, options_.relative_pivot);
  const bool negative_pivot = refusal_.kind == Refusal::Kind::kPivot && refusal_.pivot < 0;
  if (rank.from_eigenvalues) {
    const double largest = std::max(std::abs(rank.min_eigenvalue), std::abs(rank.max_eigenvalue));
    os << (rank.min_eigenvalue < -options_.relative_pivot * largest ? "is not positive definite"
                                                                    : "is singular")
       << ": numerical rank " << rank.rank << " of " << n_ << ", eigenvalues from "
       << rank.min_eigenvalue << " to " << rank.max_eigenvalue;
  } else {
    if (rank.rank >= 0 && rank.rank < n_) {
      os << "is singular";
    } else if (negative_pivot || refusal_.kind == Refusal::Kind::kOffDiagonalPivot) {
      os << "is not positive definite";
    } else {
      os << "is numerically singular";
    }
    os << ": numerical rank " << rank.rank << " of " << n_ << " (sparse QR)";
  }
  os << "; " << name();
  switch (refusal_.kind) {
    case Refusal::Kind::kPivot:
      if (std::isnan(refusal_.pivot)) {
        os << " stopped";
      } else {
        os << " found the pivot d = " << refusal_.pivot;
      }
      if (refusal_.step >= 0) os << " at elimination step " << refusal_.step + 1 << " of " << n_;
      if (refusal_.row >= 0) os << " (row " << refusal_.row << " of S, from 0)";
      if (!std::isnan(refusal_.pivot)) {
        os << ", not above the floor " << refusal_.floor << " = relative_pivot · max |S_jj|";
      }
      break;
    case Refusal::Kind::kOffDiagonalPivot:
      os << " had to pivot off the diagonal at elimination step " << refusal_.step + 1 << " of "
         << n_ << " (row " << refusal_.row << " of S, from 0), which positive definite S never "
         << "needs";
      break;
    case Refusal::Kind::kBackEnd:
    case Refusal::Kind::kNone:
      os << " failed";
      break;
  }
  if (refusal_.detail != nullptr) os << " (" << refusal_.detail << ")";
  return os.str();
}

std::int64_t ReverseCuthillMcKee(std::int64_t n, const std::int64_t* outer,
                                 const std::int64_t* inner, std::vector<std::int64_t>* perm) {
  using Graph =
      boost::adjacency_list<boost::vecS, boost::vecS, boost::undirectedS,
                            boost::property<boost::vertex_color_t, boost::default_color_type,
                                            boost::property<boost::vertex_degree_t, std::int64_t>>>;
  Graph graph(static_cast<std::size_t>(n));
  for (std::int64_t j = 0; j < n; ++j) {
    for (std::int64_t p = outer[j]; p < outer[j + 1]; ++p) {
      if (inner[p] > j) {
        boost::add_edge(static_cast<std::size_t>(inner[p]), static_cast<std::size_t>(j), graph);
      }
    }
  }
  // order[new] = old, filled back to front: the reverse of the Cuthill–McKee order.
  std::vector<std::size_t> order(static_cast<std::size_t>(n));
  boost::cuthill_mckee_ordering(graph, order.rbegin(), boost::get(boost::vertex_color, graph),
                                boost::make_degree_map(graph));
  perm->assign(n, 0);
  for (std::int64_t k = 0; k < n; ++k) (*perm)[order[k]] = k;
  std::int64_t bandwidth = 0;
  for (std::int64_t j = 0; j < n; ++j) {
    for (std::int64_t p = outer[j]; p < outer[j + 1]; ++p) {
      bandwidth = std::max(bandwidth, std::abs((*perm)[inner[p]] - (*perm)[j]));
    }
  }
  return bandwidth;
}

SpdStructure AnalyzeStructure(const SparseMatrix& S) {
  ValidateSpdPattern(S);
  SpdStructure s;
  s.n = S.cols();
  s.nnz = S.nonZeros();
  if (s.n == 0) return s;
  std::vector<std::int64_t> perm;
  s.rcm_bandwidth = ReverseCuthillMcKee(s.n, S.outerIndexPtr(), S.innerIndexPtr(), &perm);
  double control[AMD_CONTROL];
  double info[AMD_INFO];
  amd_l_defaults(control);
  std::vector<SuiteSparse_long> amd_perm(s.n);
  const SuiteSparse_long status =
      amd_l_order(s.n, S.outerIndexPtr(), S.innerIndexPtr(), amd_perm.data(), control, info);
  if (status != AMD_OK && status != AMD_OK_BUT_JUMBLED) {
    throw Error(ReturnCode::kInternal, "AMD failed on the pattern of S");
  }
  s.amd_lnz = info[AMD_LNZ];
  s.amd_multiply_subtracts = info[AMD_NMULTSUBS_LDL];
  return s;
}

}  // namespace internal
}  // namespace dlm
