#!/usr/bin/env bash
# The sanitizer and fuzz stages of CI (.ci/run runs them after the test suite).
#   asan  one clang build in build-asan/ with ASan+UBSan (TORSIM_SANITIZE=
#         address,undefined, -O1) and the libFuzzer targets (TORSIM_FUZZ):
#         the core, plugin and study tests, then the config, study,
#         part-file and deflate fuzzers, FUZZ_SECONDS (default 60) each
#   tsan  ThreadSanitizer build (clang, TORSIM_SANITIZE=thread) in build-tsan/:
#         the study tests with worker threads (TORSIM_STUDY_ISOLATION=thread)
#         and the run tests (torsim run loads its file module and writes the
#         file on a second thread), DeferredRunFile's own tests (the ring
#         between the two), and a study's configs parsed on several threads
#         (StudyConfigs)
#   cmake/sanitizers.sh [asan] [tsan]     (no argument: both)
# (clang, not g++, because it builds these ~2x faster; the same option works
# with g++: -DTORSIM_SANITIZE=address,undefined.)
set -euo pipefail
cd "$(dirname "$0")/.."
stages=("$@")
[ ${#stages[@]} -gt 0 ] || stages=(asan tsan)
bash cmake/install-deps.sh --sanitizers
jobs=$(nproc 2>/dev/null || echo 2)
common=(-DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS_RELEASE=-O1 -DNDEBUG"
        "-DCMAKE_C_FLAGS_RELEASE=-O1 -DNDEBUG" -DTORSIM_BUILD_BENCHMARKS=OFF
        -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++)
stamp() { echo "== $(date +%H:%M:%S) $*"; }

# The suite under ASan+UBSan, but what runs tens of seconds to minutes there
# (20-50x the Release time): the long-horizon physics cases (10-s paper runs:
# PaperScenario, EveryModel, EnergyAudit, FrictionDemand, StiffIntegrator, the
# paper scenario on every shape and every model on the curved ones, ...)
# and the studies of long runs (interrupt, terminate, resume). Their code paths
# run here in the short cases (hand_system, slip, elasto-plastic disk, the
# integrator kit, the study tests of short runs); the Release suite runs them
# all. Also left out: the Release fingerprint (tied to g++ -O2), the Slurm
# cluster, the out-of-tree SDK build and the Debian package (plain builds of their own).
not_sanitized='^(python\.rolling_unchanged|slurm\.|sdk\.|package\.|python\.study_(interrupt|terminate|resume)|python\.run_file_opens|PaperScenario\.|EveryModel/|EnergyAudit\.|FrictionDemand\.|StiffIntegrator\.|ElastoPlasticHand\.(Converges|EnergyAudit)|LugreSpin\.StrainStays|DenseOutput\.|FreeRollingModels\.|IntegratorAccuracy\.Implicit|EveryShape/PaperOnShape\.|CurvedShapes/(EveryModelOnAShape|SlippingOnShape)\.)'
for stage in "${stages[@]}"; do
  case "$stage" in
    asan)
      stamp "ASan+UBSan + libFuzzer build (clang)"
      cmake -S . -B build-asan "${common[@]}" -DTORSIM_SANITIZE=address,undefined -DTORSIM_FUZZ=ON -DTORSIM_PYTHON=OFF >/dev/null
      cmake --build build-asan -j"$jobs"
      stamp "ASan+UBSan: the test suite (core, plugins, studies)"
      ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
        ctest --test-dir build-asan --output-on-failure -j"$jobs" -E "$not_sanitized"
      stamp "fuzzing, ${FUZZ_SECONDS:-60} s per target"
      bash tests/fuzz/run.sh build-asan "${FUZZ_SECONDS:-60}"
      ;;
    tsan)
      stamp "TSan build (core, plugins, torsim)"
      cmake -S . -B build-tsan "${common[@]}" -DTORSIM_SANITIZE=thread -DTORSIM_PYTHON=OFF >/dev/null
      cmake --build build-tsan -j"$jobs" --target torsim torsim_plugins study_test run_stream_test stepper_test
      stamp "TSan: the study tests with worker threads, torsim run with its file module loading and its file written on a second thread, DeferredRunFile, a study's configs parsed in parallel, the Stepper's run thread"
      TORSIM_STUDY_ISOLATION=thread TSAN_OPTIONS=halt_on_error=1 \
        ctest --test-dir build-tsan --output-on-failure -j"$jobs" -R '^python\.(study_|run_)|^StudyConfigs\.|^DeferredRunFile\.|^Stepper\.'
      ;;
    *) echo "usage: $0 [asan] [tsan]" >&2; exit 2 ;;
  esac
done
stamp "sanitizer stages passed: ${stages[*]}"
