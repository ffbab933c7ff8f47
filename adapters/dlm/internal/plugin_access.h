// SPDX-License-Identifier: BSD-3-Clause
/// \file
/// Access to the plugins' inside for the adapters and the tests: the shared PluginLink (RHS,
/// hook, failures) and the stage observer of the conformance tests. Not installed: the public
/// plugin headers hold their state behind a pointer.
#ifndef DLM_INTERNAL_PLUGIN_ACCESS_H_
#define DLM_INTERNAL_PLUGIN_ACCESS_H_

#include "dlm/arkstep_plugin.h"
#include "dlm/cvode_plugin.h"
#include "dlm/erk_plugin.h"
#include "dlm/internal/plugin_link.h"

#include <string>

namespace dlm::internal {

/// Friend of the three plugins.
struct PluginAccess {
  /// The plugin's link: its SteppedRhs, StepHook and last failure.
  static PluginLink& Link(ErkPlugin& plugin);
  static PluginLink& Link(ArkStepPlugin& plugin);
  static PluginLink& Link(CvodePlugin& plugin);

  /// For tests: `observer` receives every RHS evaluation with its step start (ARKStep: reused
  /// stage-0 evaluations included).
  static void SetObserver(ErkPlugin& plugin, StageObserver* observer) {
    Link(plugin).hook().set_observer(observer);
  }
  static void SetObserver(ArkStepPlugin& plugin, StageObserver* observer);
  static void SetObserver(CvodePlugin& plugin, StageObserver* observer) {
    Link(plugin).hook().set_observer(observer);
  }
  /// What the first query after a misuse SUNDIALS hides from the plugin must say (empty when
  /// nothing): CVODE called another user_data's RHS since the plugin's last call
  /// (CVodeSetUserData after Init), or none of the plugin's callbacks ran since Init (CVodeInit
  /// after Init replaced dlm's RHS, or CVode has not run).
  static std::string QueryProblem(const CvodePlugin& plugin);
};

}  // namespace dlm::internal

#endif  // DLM_INTERNAL_PLUGIN_ACCESS_H_
