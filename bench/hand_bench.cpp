// Google Benchmark targets: one right-hand-side evaluation, one RK4 step,
// and the whole 10 s paper run with each integrator, with the accuracy of
// its final state against a tight-tolerance reference.
#include <benchmark/benchmark.h>

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <map>
#include <optional>
#include <thread>

#include "memory.hpp"
#include "run_record.hpp"
#include "study_file.hpp"
#include "torsim/run_file.hpp"
#include "torsim/run_writer.hpp"
#include "torsim/config.hpp"
#include "torsim/registry.hpp"
#include "torsim/simulation.hpp"

namespace {

using namespace torsim;

const char* const kStiff = "contact.torsion.params.k_omega=1e4";

const Registry& registry() {
  static const Registry r;
  return r;
}

Simulation paper(const std::vector<std::string>& sets = {}, const char* config = "paper.yaml") {
  std::vector<Override> o;
  for (const std::string& s : sets) o.push_back(parse_override(s));
  return build_simulation(
      load_config(std::string(TORSIM_SOURCE_DIR) + "/configs/" + config, o, registry()),
      registry());
}

Eigen::VectorXd moving(const Simulation& sim) {
  Eigen::VectorXd y = sim.y0;
  for (int i = 0; i < 12; ++i) y(StateLayout::v + i) = 0.01 * (i + 1) * (i % 2 ? 1 : -1);
  return y;
}

/// One right-hand side of `config`'s hand, at its initial state moving.
void right_hand_side(benchmark::State& st, const char* config) {
  Simulation sim = paper({}, config);
  const Eigen::VectorXd y = moving(sim);
  Eigen::VectorXd dy(sim.hand->size());
  for (auto _ : st) {
    sim.hand->derivative(sim.initial_setpoint, y, dy);
    benchmark::DoNotOptimize(dy.data());
    benchmark::ClobberMemory();
  }
}
void BM_RightHandSide(benchmark::State& st) { right_hand_side(st, "paper.yaml"); }
BENCHMARK(BM_RightHandSide);

// Object shapes (issue 37): the right-hand side and the whole 10 s paper run
// (radau5, rtol 1e-6, the configs' default) on each shipped shape config,
// the cube's beside them (paper.yaml: the flat faces' path).
void BM_ShapeRightHandSide(benchmark::State& st, const char* config) { right_hand_side(st, config); }
void BM_ShapeRun(benchmark::State& st, const char* config) {
  RunResult r;
  for (auto _ : st) {
    st.PauseTiming();
    Simulation sim = paper({}, config);
    st.ResumeTiming();
    r = run_simulation(sim);
  }
  st.counters["steps"] = static_cast<double>(r.stats.steps);
  st.counters["ok"] = r.status == RunStatus::Ok ? 1 : 0;
}
BENCHMARK_CAPTURE(BM_ShapeRightHandSide, cube, "paper.yaml");
BENCHMARK_CAPTURE(BM_ShapeRightHandSide, box, "paper-box.yaml");
BENCHMARK_CAPTURE(BM_ShapeRightHandSide, sphere, "paper-sphere.yaml");
BENCHMARK_CAPTURE(BM_ShapeRightHandSide, cylinder, "paper-cylinder.yaml");
BENCHMARK_CAPTURE(BM_ShapeRun, cube, "paper.yaml")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ShapeRun, box, "paper-box.yaml")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ShapeRun, sphere, "paper-sphere.yaml")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ShapeRun, cylinder, "paper-cylinder.yaml")->Unit(benchmark::kMillisecond);

// The same beside another thread of this process that changes its mappings
// (a page of its own made read-only and writable again, every 100 us), as the
// dynamic loader does for each library it loads (mprotect of its RELRO,
// munmap): `torsim run`'s HDF5 loader, 39 times while the run computes (38
// mprotect, 1 munmap: strace). Each change must be flushed from the TLB of
// every other vCPU running the process. The thread is kept off this thread's
// CPU. Counter `remaps` per evaluation:
// (this − BM_RightHandSide) / remaps is what one change costs the run.
void BM_RightHandSideBesideRemaps(benchmark::State& st) {
  cpu_set_t mine;
  CPU_ZERO(&mine);
  if (sched_getaffinity(0, sizeof mine, &mine) != 0 || CPU_COUNT(&mine) < 2) {
    st.SkipWithError("needs two CPUs");
    return;
  }
  const int here = sched_getcpu();
  if (here < 0 || !CPU_ISSET(here, &mine)) {
    st.SkipWithError("cannot tell which CPU this thread is on");
    return;
  }
  cpu_set_t others = mine;
  CPU_CLR(here, &others);
  cpu_set_t one;  // this thread stays where it is, for the run (restored after)
  CPU_ZERO(&one);
  CPU_SET(here, &one);
  pthread_setaffinity_np(pthread_self(), sizeof one, &one);
  Simulation sim = paper();
  const Eigen::VectorXd y = moving(sim);
  Eigen::VectorXd dy(sim.hand->size());
  std::atomic<bool> stop{false};
  std::atomic<long> remaps{0};
  const long page = sysconf(_SC_PAGESIZE);
  void* const p = mmap(nullptr, static_cast<std::size_t>(page), PROT_READ | PROT_WRITE,
                       MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) {
    pthread_setaffinity_np(pthread_self(), sizeof mine, &mine);
    st.SkipWithError("mmap of one page failed");
    return;
  }
  std::thread remapper([&] {
    pthread_setaffinity_np(pthread_self(), sizeof others, &others);
    while (!stop.load(std::memory_order_relaxed)) {
      static_cast<volatile char*>(p)[0] = 1;  // present, so the change must be flushed
      mprotect(p, static_cast<std::size_t>(page), PROT_READ);
      mprotect(p, static_cast<std::size_t>(page), PROT_READ | PROT_WRITE);
      remaps.fetch_add(2, std::memory_order_relaxed);
      std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
  });
  const long r0 = remaps.load();
  for (auto _ : st) {
    sim.hand->derivative(sim.initial_setpoint, y, dy);
    benchmark::DoNotOptimize(dy.data());
    benchmark::ClobberMemory();
  }
  const long r = remaps.load() - r0;
  stop = true;
  remapper.join();
  munmap(p, static_cast<std::size_t>(page));
  pthread_setaffinity_np(pthread_self(), sizeof mine, &mine);
  st.counters["remaps"] = benchmark::Counter(static_cast<double>(r) / static_cast<double>(st.iterations()));
}
BENCHMARK(BM_RightHandSideBesideRemaps);

void BM_OutputSample(benchmark::State& st) {
  Simulation sim = paper();
  const Eigen::VectorXd y = moving(sim);
  Sample s;
  for (auto _ : st) {
    sim.hand->sample(sim.initial_setpoint, y, s);
    benchmark::DoNotOptimize(&s);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_OutputSample);

// One sample into the run file as `torsim run` writes it (RunFileStream::add:
// the variables filled into the block, the block written to HDF5 every
// kBlock samples, in files of 10,001 samples like the paper run's). With
// BM_OutputSample, the CLI's cost of one output sample besides the
// integrator's interpolation.
void BM_StreamSample(benchmark::State& st) {
  Simulation sim = paper();
  const Eigen::VectorXd y = moving(sim);
  Sample s;
  sim.hand->sample(sim.initial_setpoint, y, s);
  const std::string path =
      (std::filesystem::temp_directory_path() / ("torsim_bench_stream_" + std::to_string(getpid()) + ".h5"))
          .string();
  const std::size_t per_file = 10001;
  std::optional<RunFileStream> stream;
  std::size_t n = per_file;
  for (auto _ : st) {
    if (n == per_file) {
      st.PauseTiming();
      stream.reset();
      stream.emplace(path, sim.config.output, sim.hand->params(), per_file);
      n = 0;
      st.ResumeTiming();
    }
    stream->add(1e-3 * static_cast<double>(n++), s);
  }
  stream.reset();
  std::filesystem::remove(path);
}
BENCHMARK(BM_StreamSample);

/// A run file that takes every sample on the writer's thread and drops it.
struct DroppingFile final : RunFileSink {
  std::string tmp;
  void add(double, const Sample& s) override { benchmark::DoNotOptimize(&s); }
  void finish(const RunResult&, const RunMetadata&) override {}
  const std::string& temporary() const override { return tmp; }
};

std::string scratch_path(const char* name) {
  return (std::filesystem::temp_directory_path() /
          ("torsim_bench_" + std::string(name) + "_" + std::to_string(getpid()) + ".tmp"))
      .string();
}

/// DeferredRunFile's `load`: opens a DroppingFile at once.
DeferredRunFile::Opener open_dropping() {
  return [] { return std::make_unique<DroppingFile>(); };
}

// One sample handed to `torsim run`'s file thread (DeferredRunFile::add: the
// copy into the ring, a hand-over every kBatch samples), the file itself
// taking the samples on that thread and dropping them. What the run's thread
// pays per sample besides BM_OutputSample and the interpolation.
void BM_HandOverSample(benchmark::State& st) {
  Simulation sim = paper();
  Sample s;
  sim.hand->sample(sim.initial_setpoint, moving(sim), s);
  DeferredRunFile file(scratch_path("handover"), 16384, open_dropping);
  double t = 0;
  for (auto _ : st) file.add(t += 1e-3, s);
  file.file();
}
BENCHMARK(BM_HandOverSample);

// The paper run as `torsim run` makes it on its thread (radau5 at rtol 1e-3,
// the samples copied into DeferredRunFile's ring, here a file that drops
// them), on a 1 ms and a 10 ms output grid: the steps do not depend on the
// grid, so (1 ms − 10 ms) / 9,000 is the cost of one output sample on the
// run's thread in this process (interpolation, setpoint, sample, hand-over),
// what process_bench.py measures in the CLI's whole process.
void BM_StreamedPaperRun(benchmark::State& st, const std::string& dt) {
  const std::vector<std::string> o = {"integrator={plugin: radau5, params: {rtol: 1.0e-3}}",
                                      "output.dt=" + dt};
  const std::string path = scratch_path("streamed");
  RunResult r;
  for (auto _ : st) {
    st.PauseTiming();
    Simulation sim = paper(o);
    std::optional<DeferredRunFile> file;
    file.emplace(path, output_sample_count(sim.config), open_dropping);
    RunOptions ro;
    ro.sink = &*file;
    st.ResumeTiming();
    r = run_simulation(sim, ro);
    st.PauseTiming();
    file->file();
    file.reset();
    st.ResumeTiming();
  }
  st.counters["samples"] = static_cast<double>(r.time.size());
  st.counters["steps"] = static_cast<double>(r.stats.steps);
}
BENCHMARK_CAPTURE(BM_StreamedPaperRun, grid_1ms, std::string("0.001"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_StreamedPaperRun, grid_10ms, std::string("0.01"))->Unit(benchmark::kMillisecond);

// One study run's time series as the study file stores them (issue 38): the
// standard variables of a 10 s paper-ramps run on a 10 ms grid, float32,
// byte-shuffled and deflated: zlib's level 2 (its level 1 costs the same
// per byte: both use its fastest matcher) against the plane encoder the
// default level 1 uses (plane_deflate.hpp). Counters: the raw and stored
// bytes of the run.
const std::vector<RunVariable>& study_row_variables() {
  static const std::vector<RunVariable> vars = [] {
    Simulation sim = paper({"output.dt=0.01"}, "paper-ramps.yaml");
    std::vector<RunVariable> all = run_variables(run_simulation(sim)), keep;
    const std::vector<std::string>& names = standard_variables();
    for (RunVariable& v : all)
      if (std::find(names.begin(), names.end(), v.name) != names.end()) keep.push_back(std::move(v));
    return keep;
  }();
  return vars;
}
void BM_EncodeStudyRow(benchmark::State& st, int level) {
  const std::vector<RunVariable>& vars = study_row_variables();
  const std::size_t len = vars.front().shape[0];
  double stored = 0, raw = 0;
  for (auto _ : st) {
    stored = raw = 0;
    for (const RunVariable& v : vars) {
      const std::string c = study_detail::encode_chunk(v, len, true, level);
      stored += static_cast<double>(c.size());
      raw += 4.0 * static_cast<double>(v.data.size());
      benchmark::DoNotOptimize(c.data());
    }
  }
  st.counters["raw_bytes"] = raw;
  st.counters["stored_bytes"] = stored;
  st.counters["ratio"] = stored / raw;
  st.SetBytesProcessed(static_cast<std::int64_t>(st.iterations()) * static_cast<std::int64_t>(raw));
}
BENCHMARK_CAPTURE(BM_EncodeStudyRow, planes_level_1, 1)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_EncodeStudyRow, zlib_level_2, 2)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_EncodeStudyRow, raw_level_0, 0)->Unit(benchmark::kMicrosecond);

// One call of the C++ `paper` controller (what a Python controller is
// compared with: docs/python.md, bench/python_bench.py).
// One study run's config: paper-ramps.yaml (derived from paper.yaml) with an
// axis override, loaded from its file (the base: chain read and resolved each
// time) and from the file resolved once, as a study loads its runs.
std::vector<Override> study_override() {
  return {{"contact.torsion.params.k_omega", "100", "study axis"}};
}
void BM_LoadConfigFile(benchmark::State& st) {
  const std::string file = std::string(TORSIM_SOURCE_DIR) + "/configs/paper-ramps.yaml";
  const std::vector<Override> o = study_override();
  for (auto _ : st) benchmark::DoNotOptimize(load_config(file, o, registry()));
}
BENCHMARK(BM_LoadConfigFile)->Unit(benchmark::kMicrosecond);
void BM_LoadConfigResolved(benchmark::State& st) {
  const ConfigFile f =
      resolve_config_file(std::string(TORSIM_SOURCE_DIR) + "/configs/paper-ramps.yaml");
  const std::vector<Override> o = study_override();
  for (auto _ : st) benchmark::DoNotOptimize(load_config(f, o, registry()));
}
BENCHMARK(BM_LoadConfigResolved)->Unit(benchmark::kMicrosecond);

void BM_PaperController(benchmark::State& st) {
  Simulation sim = paper();
  std::array<FingerSense, 2> f;
  for (int i = 0; i < 2; ++i) {
    f[i].q = Vec3(0.3 * (i + 1), -0.2, 0.1);
    f[i].qdot = Vec3(0.01, -0.02, 0.03);
    f[i].tip = Vec3(0.03 + 0.04 * i, 0.085, 0.001);
    f[i].tip_velocity = Vec3(1e-3, -2e-3, 0);
    f[i].J0 = Mat3::Identity() * 0.05;
    f[i].J_omega = Mat3::Identity();
  }
  Setpoint sp = sim.initial_setpoint;
  for (auto _ : st) {
    Controller::Result r = sim.plugins.get<const Controller>()->evaluate(f, sp);
    benchmark::DoNotOptimize(&r);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_PaperController);

class Plain final : public OdeProblem {
 public:
  Plain(HandSystem& h, const Setpoint& sp) : h_(h), sp_(sp) {}
  void derivative(double, const Eigen::VectorXd& y, Eigen::VectorXd& dy) override {
    h_.derivative(sp_, y, dy);
  }
  Verdict after_step(double, Eigen::VectorXd&) override { return Verdict::Continue; }

 private:
  HandSystem& h_;
  Setpoint sp_;
};

void BM_Rk4Step(benchmark::State& st) {
  Simulation sim = paper({"integrator={plugin: rk4, params: {dt: 1.6e-4}}"});
  Plain p(*sim.hand, sim.initial_setpoint);
  Eigen::VectorXd y = moving(sim);
  double t = 0;
  for (auto _ : st) {
    sim.plugins.get<Integrator>()->advance(p, t, y, t + 1.6e-4);
    benchmark::DoNotOptimize(y.data());
  }
}
BENCHMARK(BM_Rk4Step);

/// The final mechanical state of a tight dopri5 run (k_ω = 1e4 when `stiff`).
/// The slipping patch (issue 9): elasto-plastic with μ = 2, which holds the
/// cube through the paper's steps and slips at the attitude step.
const std::vector<std::string> kSlip = {"contact.tangential.plugin=elasto-plastic",
                                        "contact.friction.mu=2"};

// Ramps, SlipRamps: paper-ramps.yaml, rolling and slipping (μ = 1), whole
// 10 s runs both (with the paper's steps the bounded patch loses the cube at
// 3.05 s at any μ, so Slip is a shorter run).
enum class Variant { Paper, Stiff, Slip, Ramps, SlipRamps, SlipRampsExact };

std::vector<std::string> variant_overrides(Variant v) {
  if (v == Variant::Stiff) return {kStiff};
  if (v == Variant::Slip) return kSlip;
  if (v == Variant::SlipRamps)
    return {"contact.tangential.plugin=elasto-plastic", "contact.friction.mu=1"};
  if (v == Variant::SlipRampsExact)
    return {"contact.tangential.plugin=elasto-plastic", "contact.friction.mu=1",
            "contact.tangential.params.limit_surface=exact"};
  return {};
}
const char* variant_config(Variant v) {
  return v == Variant::Ramps || v == Variant::SlipRamps || v == Variant::SlipRampsExact
             ? "paper-ramps.yaml"
             : "paper.yaml";
}

const Eigen::VectorXd& reference(Variant v) {
  auto make = [](Variant w) {
    std::vector<std::string> o = {
        "integrator={plugin: dopri5, params: {rtol: 1e-12, atol: 1e-14}}"};
    for (const std::string& e : variant_overrides(w)) o.push_back(e);
    Simulation sim = paper(o, variant_config(w));
    return Eigen::VectorXd(run_simulation(sim).final_state.head<StateLayout::base>());
  };
  static std::map<Variant, Eigen::VectorXd> refs;  // each on first use
  auto it = refs.find(v);
  if (it == refs.end()) it = refs.emplace(v, make(v)).first;
  return it->second;
}

/// The 10 s paper run (output every 1 ms) with one integrator; `stiff` sets k_ω = 1e4.
void run_paper(benchmark::State& st, const std::string& integrator, Variant variant) {
  const Eigen::VectorXd& ref = reference(variant);
  std::vector<std::string> o = {"integrator=" + integrator};
  for (const std::string& e : variant_overrides(variant)) o.push_back(e);
  RunResult r;
  for (auto _ : st) {
    st.PauseTiming();
    Simulation sim = paper(o, variant_config(variant));
    st.ResumeTiming();
    r = run_simulation(sim);
  }
  const Eigen::VectorXd y = r.final_state.head<StateLayout::base>();
  st.counters["steps"] = static_cast<double>(r.stats.steps);
  st.counters["rhs_evals"] = static_cast<double>(r.stats.evaluations);
  st.counters["rel_error"] = (y - ref).lpNorm<Eigen::Infinity>() / ref.lpNorm<Eigen::Infinity>();
  st.counters["jacobians"] = static_cast<double>(r.stats.jacobians);
  st.counters["factorizations"] = static_cast<double>(r.stats.factorizations);
  st.counters["ok"] = r.status == RunStatus::Ok ? 1 : 0;
}
void BM_PaperRun(benchmark::State& st, const std::string& integrator) {
  run_paper(st, integrator, Variant::Paper);
}
void BM_StiffPaperRun(benchmark::State& st, const std::string& integrator) {
  run_paper(st, integrator, Variant::Stiff);
}
void BM_SlipPaperRun(benchmark::State& st, const std::string& integrator) {
  run_paper(st, integrator, Variant::Slip);
}
void BM_RampsRun(benchmark::State& st, const std::string& integrator) {
  run_paper(st, integrator, Variant::Ramps);
}
void BM_SlipRampsRun(benchmark::State& st, const std::string& integrator) {
  run_paper(st, integrator, Variant::SlipRamps);
}
void BM_SlipRampsExactRun(benchmark::State& st, const std::string& integrator) {
  run_paper(st, integrator, Variant::SlipRampsExact);
}
// Issue 34's budget: a whole slipping run at most twice the rolling one.
BENCHMARK_CAPTURE(BM_RampsRun, radau5_rtol_1em6,
                  std::string("{plugin: radau5, params: {rtol: 1e-6, atol: 1e-9}}"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SlipRampsRun, radau5_rtol_1em6,
                  std::string("{plugin: radau5, params: {rtol: 1e-6, atol: 1e-9}}"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SlipRampsExactRun, radau5_rtol_1em6,
                  std::string("{plugin: radau5, params: {rtol: 1e-6, atol: 1e-9}}"))
    ->Unit(benchmark::kMillisecond);
// Names are identifiers (clang-format would space out "1e-6").
BENCHMARK_CAPTURE(BM_PaperRun, dopri5_rtol_1em6,
                  std::string("{plugin: dopri5, params: {rtol: 1e-6, atol: 1e-8}}"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PaperRun, dopri5_rtol_1em8,
                  std::string("{plugin: dopri5, params: {rtol: 1e-8, atol: 1e-10}}"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PaperRun, rk4_dt_1_6em4, std::string("{plugin: rk4, params: {dt: 1.6e-4}}"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PaperRun, rk4_dt_1em4, std::string("{plugin: rk4, params: {dt: 1e-4}}"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PaperRun, rodas_rtol_1em3,
                  std::string("{plugin: rodas, params: {rtol: 1e-3, atol: 1e-6}}"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PaperRun, rodas_rtol_1em4,
                  std::string("{plugin: rodas, params: {rtol: 1e-4, atol: 1e-6}}"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PaperRun, radau5_rtol_1em3,
                  std::string("{plugin: radau5, params: {rtol: 1e-3, atol: 1e-6}}"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PaperRun, radau5_rtol_1em4,
                  std::string("{plugin: radau5, params: {rtol: 1e-4, atol: 1e-7}}"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PaperRun, radau5_rtol_1em6,
                  std::string("{plugin: radau5, params: {rtol: 1e-6, atol: 1e-9}}"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PaperRun, rodas_rtol_1em6,
                  std::string("{plugin: rodas, params: {rtol: 1e-6, atol: 1e-9}}"))
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2);
BENCHMARK_CAPTURE(BM_PaperRun, euler_dt_2em5, std::string("{plugin: euler, params: {dt: 2e-5}}"))
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

// k_ω = 1e4: each integrator at the setting that reaches 1e-6 on the final state.
BENCHMARK_CAPTURE(BM_StiffPaperRun, dopri5_rtol_1em6,
                  std::string("{plugin: dopri5, params: {rtol: 1e-6, atol: 1e-8}}"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_StiffPaperRun, rk4_dt_1em4, std::string("{plugin: rk4, params: {dt: 1e-4}}"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_StiffPaperRun, euler_dt_2em6,
                  std::string("{plugin: euler, params: {dt: 2e-6}}"))
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_StiffPaperRun, rodas_rtol_1em4,
                  std::string("{plugin: rodas, params: {rtol: 1e-4, atol: 1e-6}}"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_StiffPaperRun, radau5_rtol_1em4,
                  std::string("{plugin: radau5, params: {rtol: 1e-4, atol: 1e-7}}"))
    ->Unit(benchmark::kMillisecond);

// The slipping patch (μ = 2): against the rolling BM_PaperRun at the same rel_error.
BENCHMARK_CAPTURE(BM_SlipPaperRun, radau5_rtol_1em3,
                  std::string("{plugin: radau5, params: {rtol: 1e-3, atol: 1e-6}}"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SlipPaperRun, radau5_rtol_1em4,
                  std::string("{plugin: radau5, params: {rtol: 1e-4, atol: 1e-7}}"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SlipPaperRun, radau5_rtol_1em6,
                  std::string("{plugin: radau5, params: {rtol: 1e-6, atol: 1e-9}}"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SlipPaperRun, dopri5_rtol_1em6,
                  std::string("{plugin: dopri5, params: {rtol: 1e-6, atol: 1e-8}}"))
    ->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  torsim::app::retain_freed_memory();  // as the torsim CLI does for studies
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
