// SPDX-License-Identifier: BSD-3-Clause
// The user_data registry of the plugins' callbacks (user_data_registry.h).
#include "dlm/internal/user_data_registry.h"

#include <algorithm>
#include <mutex>
#include <sstream>
#include <vector>

namespace dlm::internal {
namespace {

struct Entry {
  PluginKind kind;
  const void* key;
  void* owner;
};

// Few entries (one per attached integrator): a vector under one mutex.
std::mutex& RegistryMutex() {
  static std::mutex mutex;
  return mutex;
}
std::vector<Entry>& Entries() {
  static std::vector<Entry> entries;
  return entries;
}

std::vector<Entry>::iterator FindEntry(PluginKind kind, const void* key) {
  auto& entries = Entries();
  return std::find_if(entries.begin(), entries.end(),
                      [&](const Entry& e) { return e.kind == kind && e.key == key; });
}

thread_local unsigned long failure_sequence = 0;
thread_local unsigned long unknown_sequence = 0;
thread_local std::string unknown_message;

}  // namespace

void* RegisterUserData(PluginKind kind, const void* key, void* owner) {
  std::lock_guard<std::mutex> lock(RegistryMutex());
  auto it = FindEntry(kind, key);
  if (it != Entries().end()) return it->owner == owner ? nullptr : it->owner;
  Entries().push_back(Entry{kind, key, owner});
  return nullptr;
}

void UnregisterUserData(PluginKind kind, const void* key, void* owner) {
  std::lock_guard<std::mutex> lock(RegistryMutex());
  auto it = FindEntry(kind, key);
  if (it != Entries().end() && it->owner == owner) Entries().erase(it);
}

void* FindUserData(PluginKind kind, const void* key) {
  std::lock_guard<std::mutex> lock(RegistryMutex());
  auto it = FindEntry(kind, key);
  return it == Entries().end() ? nullptr : it->owner;
}

unsigned long NextFailureSequence() { return ++failure_sequence; }

const std::string& RecordUnknownUserData(const char* callback, const void* key, double t) {
  std::ostringstream os;
  os << callback << " at t = " << t << ": the integrator passed user_data " << key
     << ", which no dlm memory attached; the dlm memory was freed (DLMFree, or the C++ plugin "
        "destroyed) while the integrator still ran, or the user data was replaced after the "
        "attachment (CVodeSetUserData after DLMCVodeInit). dlm stops the run; attach again to "
        "continue";
  try {
    unknown_message = os.str();
  } catch (...) {
  }
  unknown_sequence = NextFailureSequence();
  return unknown_message;
}

const std::string& UnknownUserDataMessage(unsigned long* sequence) {
  *sequence = unknown_sequence;
  return unknown_message;
}

}  // namespace dlm::internal
