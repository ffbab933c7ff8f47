// SPDX-License-Identifier: BSD-3-Clause
// The hanging chain of adapters/examples/c_chain_model.h as a dlm C memory, for the C API
// tests: its constraints through the CSR functions (DLMSetJacobianSparsity,
// DLMSetSparseJacobianFn), the forces, and with `mass_blocks` the diagonal mass (which makes it a
// sparse model; without, the dense path scatters C from the sparse values).
#ifndef DLM_TESTS_SUPPORT_C_CHAIN_MEMORY_H_
#define DLM_TESTS_SUPPORT_C_CHAIN_MEMORY_H_

#include <vector>

#include "../adapters/examples/c_chain_model.h"
#include "dlm/dlm_c.h"

namespace dlm {
namespace testing {

// A new memory for `chain` (which must outlive it), or nullptr when a call failed.
inline void* ChainMemory(ChainModel* chain, bool mass_blocks) {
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
  if (flag == DLM_SUCCESS && mass_blocks) flag = DLMSetMassBlocks(mem, 1, ChainMassBlocks, 1);
  if (flag != DLM_SUCCESS) DLMFree(&mem);
  return mem;
}

}  // namespace testing
}  // namespace dlm

#endif  // DLM_TESTS_SUPPORT_C_CHAIN_MEMORY_H_
