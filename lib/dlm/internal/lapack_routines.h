// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// The LAPACK routines dlm_core calls (Fortran interface, 32-bit integers, hidden string
/// lengths last), declared once for the least-squares solvers (least_squares_solver.h,
/// complete_orthogonal_solver.h). Internal: not installed.
#ifndef DLM_LAPACK_ROUTINES_H_
#define DLM_LAPACK_ROUTINES_H_

#include <cstddef>

extern "C" {
/// Cholesky with complete pivoting of a positive semidefinite matrix (rank-revealing).
void dpstrf_(const char* uplo, const int* n, double* a, const int* lda, int* piv, int* rank,
             const double* tol, double* work, int* info, std::size_t uplo_length);
/// QR of a general matrix.
void dgeqrf_(const int* m, const int* n, double* a, const int* lda, double* tau, double* work,
             const int* lwork, int* info);
/// QR with column pivoting.
void dgeqp3_(const int* m, const int* n, double* a, const int* lda, int* jpvt, double* tau,
             double* work, const int* lwork, int* info);
/// RZ factorisation of an upper trapezoidal matrix.
void dtzrzf_(const int* m, const int* n, double* a, const int* lda, double* tau, double* work,
             const int* lwork, int* info);
/// The product with the Q of dgeqrf or dgeqp3.
void dormqr_(const char* side, const char* trans, const int* m, const int* n, const int* k,
             const double* a, const int* lda, const double* tau, double* c, const int* ldc,
             double* work, const int* lwork, int* info, std::size_t side_length,
             std::size_t trans_length);
/// The product with the Z of dtzrzf.
void dormrz_(const char* side, const char* trans, const int* m, const int* n, const int* k,
             const int* l, const double* a, const int* lda, const double* tau, double* c,
             const int* ldc, double* work, const int* lwork, int* info, std::size_t side_length,
             std::size_t trans_length);
}

#endif  // DLM_LAPACK_ROUTINES_H_
