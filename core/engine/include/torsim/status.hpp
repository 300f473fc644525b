// The statuses of a run, declared once for the run and the study: what a run
// file's `status` says, a study file's `status` codes and their CF
// flag_values/flag_meanings, what `torsim status` and the study's summary
// count, and docs/file-format.md's table follow this table.
//
// TORSIM_RUN_STATUSES(X) calls X(Enum, name, code, class, by, meaning) for
// each, `code` the value a study file stores (fixed: files keep it), `class`
// how a study counts it: Ok, Stopped (the run computed but stopped early),
// Fault (it did not compute: an error, or a fault the worker processes
// contained), Missing (no run wrote the row: a partial merge); `by` who says
// so: Run (a run of its own, the run file's status_flags) or Study (a study
// about a run it could not get a result of).
#pragma once

#include <iterator>
#include <optional>
#include <string_view>

#define TORSIM_RUN_STATUSES(X)                                                                    \
  X(Ok, ok, 0, Ok, Run, "the run reached t_end")                                                       \
  X(ContactLost, contact_lost, 1, Stopped, Run, "a fingertip lost contact: the run stopped there")    \
  X(Diverged, diverged, 2, Stopped, Run,                                                               \
    "the state blew up or went non-finite, the integrator could not go on, or max_steps")        \
  X(Failed, failed, 3, Fault, Run,                                                                     \
    "an error stopped the run: a plugin threw or returned a non-finite output, or it was "       \
    "interrupted")                                                                                \
  X(Missing, missing, 4, Missing, Study, "no run wrote this row (a partial merge)")                      \
  X(Crashed, crashed, 5, Fault, Study, "the run's worker process died of a signal (a plugin crashed)")  \
  X(Timeout, timeout, 6, Fault, Study, "the run took longer than limits.run_seconds and was stopped")   \
  X(OutOfMemory, out_of_memory, 7, Fault, Run, "an allocation failed (the run's memory limit)")

namespace torsim {

enum class RunStatus {
#define TORSIM_DETAIL_STATUS_ENUM(E, name, code, cls, by, meaning) E = code,
  TORSIM_RUN_STATUSES(TORSIM_DETAIL_STATUS_ENUM)
#undef TORSIM_DETAIL_STATUS_ENUM
};

/// How a study counts a status.
enum class StatusClass { Ok, Stopped, Fault, Missing };
/// Who reports a status: a run itself, or a study about a run.
enum class StatusBy { Run, Study };

struct RunStatusInfo {
  RunStatus status;
  const char* name;  ///< "contact_lost"
  int code;          ///< the study file's value
  StatusClass cls;
  StatusBy by;
  const char* meaning;
};

inline constexpr RunStatusInfo kRunStatuses[] = {
#define TORSIM_DETAIL_STATUS_INFO(E, name, code, cls, by, meaning) \
  {RunStatus::E, #name, code, StatusClass::cls, StatusBy::by, meaning},
    TORSIM_RUN_STATUSES(TORSIM_DETAIL_STATUS_INFO)
#undef TORSIM_DETAIL_STATUS_INFO
};
inline constexpr int kRunStatusCount = static_cast<int>(std::size(kRunStatuses));
static_assert(
    [] {
      for (int i = 0; i < kRunStatusCount; ++i)
        if (kRunStatuses[i].code != i) return false;
      return true;
    }(),
    "the status codes are the rows' positions, 0, 1, ...");

/// The row of s (the table's codes are 0 .. count − 1 in order).
constexpr const RunStatusInfo& info_of(RunStatus s) { return kRunStatuses[static_cast<int>(s)]; }
/// "ok", "contact_lost", ...
constexpr const char* to_string(RunStatus s) { return info_of(s).name; }
constexpr StatusClass status_class(RunStatus s) { return info_of(s).cls; }
/// The status called `name`, if any.
constexpr std::optional<RunStatus> run_status_named(std::string_view name) {
  for (const RunStatusInfo& i : kRunStatuses)
    if (name == i.name) return i.status;
  return std::nullopt;
}
/// The status of a study row's code, if it is one.
constexpr std::optional<RunStatus> run_status_of_code(int code) {
  if (code < 0 || code >= kRunStatusCount) return std::nullopt;
  return kRunStatuses[code].status;
}

}  // namespace torsim
