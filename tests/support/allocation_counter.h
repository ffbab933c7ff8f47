// SPDX-License-Identifier: BSD-3-Clause
// Counting heap allocations in a test: allocation_counter.cc interposes malloc, calloc and
// realloc for the test program that links it (glibc), and counts while a CountAllocations body
// runs. For the "RHS hot path allocates nothing" tests (docs/style.md); not for sanitizer builds,
// which interpose malloc themselves.
#ifndef DLM_TESTS_SUPPORT_ALLOCATION_COUNTER_H_
#define DLM_TESTS_SUPPORT_ALLOCATION_COUNTER_H_

namespace dlm {
namespace testing {

// Starts and stops counting (not nested).
void StartCountingAllocations();
long StopCountingAllocations();

// The number of malloc/calloc/realloc calls made while body() runs.
template <typename Body>
long CountAllocations(Body&& body) {
  StartCountingAllocations();
  body();
  return StopCountingAllocations();
}

}  // namespace testing
}  // namespace dlm

#endif  // DLM_TESTS_SUPPORT_ALLOCATION_COUNTER_H_
