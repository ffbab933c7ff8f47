// SPDX-License-Identifier: BSD-3-Clause
// The hanging chain of adapters/examples/c_chain_model.h as a dlm C memory, for the C API
// tests: its constraints through the CSR functions (DLMSetJacobianSparsity,
// DLMSetSparseJacobianFn), the forces, and the mass declared one of four ways (ChainMass): not
// at all (M = I, a diagonal: the sparse path), as diagonal blocks, as constant 2×2 blocks, or as
// a dense DLMSetMassFn (the dense path, which scatters C from the sparse values).
#ifndef DLM_TESTS_SUPPORT_C_CHAIN_MEMORY_H_
#define DLM_TESTS_SUPPORT_C_CHAIN_MEMORY_H_

#include <vector>

#include "../adapters/examples/c_chain_model.h"
#include "dlm/dlm_c.h"

namespace dlm {
namespace testing {

// How a chain memory declares the unit masses.
enum class ChainMass {
  kNone,        // no mass call: M = I
  kBlocks,      // DLMSetMassBlocks(1, ChainMassBlocks, constant)
  kPairBlocks,  // DLMSetMassBlocks(2, …, constant): 2×2 identity blocks (one per point)
  kDense,       // DLMSetMassFn(identity, constant): the dense path
};

// The 2×2 identity block of each point mass, column-major (user_data: the ChainModel).
inline int ChainPairBlocks(sunrealtype, const sunrealtype*, sunrealtype* blocks, void* user_data) {
  const int points = static_cast<const ChainModel*>(user_data)->links;
  for (int k = 0; k < points; ++k) {
    blocks[4 * k] = blocks[4 * k + 3] = 1.0;
    blocks[4 * k + 1] = blocks[4 * k + 2] = 0.0;
  }
  return 0;
}

// The n×n identity, column-major (user_data: the ChainModel).
inline int ChainDenseMass(sunrealtype, const sunrealtype*, sunrealtype* M, void* user_data) {
  const int n = 2 * static_cast<const ChainModel*>(user_data)->links;
  for (int i = 0; i < n * n; ++i) M[i] = (i % (n + 1) == 0) ? 1.0 : 0.0;
  return 0;
}

// A new memory for `chain` (which must outlive it), or nullptr when a call failed.
inline void* ChainMemory(ChainModel* chain, ChainMass mass) {
  void* mem = nullptr;
  if (DLMCreate(2 * chain->links, chain->links, &mem) != DLM_SUCCESS) return nullptr;
  std::vector<sunindextype> row_ptr(chain->links + 1), col_idx(ChainNnz(chain->links));
  ChainPattern(chain->links, row_ptr.data(), col_idx.data());
  int flag = DLMSetUserData(mem, chain);
  if (flag == DLM_SUCCESS) flag = DLMSetConstraintFn(mem, ChainP);
  if (flag == DLM_SUCCESS) {
    flag = DLMSetJacobianSparsity(mem, ChainNnz(chain->links), row_ptr.data(), col_idx.data());
  }
  if (flag == DLM_SUCCESS) flag = DLMSetSparseJacobianFn(mem, ChainCvals);
  if (flag == DLM_SUCCESS) flag = DLMSetAccelerationTermFn(mem, ChainCdotY);
  if (flag == DLM_SUCCESS) flag = DLMSetForcesFn(mem, ChainForces);
  if (flag == DLM_SUCCESS && mass == ChainMass::kBlocks) {
    flag = DLMSetMassBlocks(mem, 1, ChainMassBlocks, 1);
  }
  if (flag == DLM_SUCCESS && mass == ChainMass::kPairBlocks) {
    flag = DLMSetMassBlocks(mem, 2, ChainPairBlocks, 1);
  }
  if (flag == DLM_SUCCESS && mass == ChainMass::kDense) flag = DLMSetMassFn(mem, ChainDenseMass, 1);
  if (flag != DLM_SUCCESS) DLMFree(&mem);
  return mem;
}

// ChainMemory with the mass as diagonal blocks (`mass_blocks`) or without a mass call; both
// take the sparse path.
inline void* ChainMemory(ChainModel* chain, bool mass_blocks) {
  return ChainMemory(chain, mass_blocks ? ChainMass::kBlocks : ChainMass::kNone);
}

}  // namespace testing
}  // namespace dlm

#endif  // DLM_TESTS_SUPPORT_C_CHAIN_MEMORY_H_
