// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// Where the CVODE plugin's callbacks find their plugin: a thread-safe map from (integrator kind,
/// the program's user_data pointer) to the plugin attached with it (ERKStep's and ARKStep's
/// plugins still receive themselves as user data). The integrator keeps the
/// PROGRAM's user_data, so its Jacobian, root and other callbacks get their own data as without
/// dlm; dlm's RHS looks its plugin up here. A destroyed plugin unregisters, so a callback after
/// DLMFree (or CVodeSetUserData with another pointer) finds nothing and fails cleanly instead of
/// reading freed memory; that failure is kept per thread for DLMGetLastErrorMessage(NULL).
#ifndef DLM_INTERNAL_USER_DATA_REGISTRY_H_
#define DLM_INTERNAL_USER_DATA_REGISTRY_H_

#include <string>

namespace dlm::internal {

/// The integrator a registration belongs to (one user_data may serve one of each; only kCvode is
/// registered today).
enum class PluginKind { kCvode, kErkStep, kArkStep };

/// Registers `owner` for (kind, key). Returns nullptr on success (also when `owner` holds the
/// key already), or the other owner that holds it (nothing changed).
void* RegisterUserData(PluginKind kind, const void* key, void* owner);
/// Removes the registration of (kind, key) if `owner` holds it.
void UnregisterUserData(PluginKind kind, const void* key, void* owner);
/// The owner registered for (kind, key), or nullptr.
void* FindUserData(PluginKind kind, const void* key);

/// Records, for this thread, that `callback` was called with a user_data pointer `key` that no
/// plugin holds, at time t; returns the message. Numbered with NextFailureSequence.
const std::string& RecordUnknownUserData(const char* callback, const void* key, double t);
/// The last such message on this thread ("" when none) and its sequence number (0 when none).
const std::string& UnknownUserDataMessage(unsigned long* sequence);
/// A per-thread counter that orders failures recorded in different places (1, 2, …).
unsigned long NextFailureSequence();

}  // namespace dlm::internal

#endif  // DLM_INTERNAL_USER_DATA_REGISTRY_H_
