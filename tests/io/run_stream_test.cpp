// RunFileStream (the CLI's run file, written while the run computes) against
// write_run_file (the same file from a finished run's samples): the same
// variables, values, dimensions and attributes, for a run that spans several
// blocks, one that ends early, and the output options; an unfinished stream
// leaves nothing behind. DeferredRunFile (torsim run's file, opened when
// its module has loaded) writes the same file wherever in the run it opens.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <thread>

#include "h5_util.hpp"
#include "run_record.hpp"
#include "support/support.hpp"
#include "torsim/run_writer.hpp"

namespace torsim {
namespace {

namespace fs = std::filesystem;

std::string temp_path(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("torsim_stream_test_" + std::to_string(getpid()));
  fs::create_directories(dir);
  return (dir / name).string();
}

/// The run's file twice: streamed while it runs, and written after it from
/// its samples (a second, identical run). `stop_at` > 0 interrupts both there.
void both(const std::vector<std::string>& overrides, const std::string& a, const std::string& b,
          double stop_at = 0) {
  RunMetadata meta;
  std::atomic<bool> stop{false};
  RunOptions o;
  o.stop = &stop;
  if (stop_at > 0) o.progress = [&](double t, double) { stop = t >= stop_at; };
  {
    Simulation sim = test::simulation("configs/paper-reference.yaml", overrides);
    meta.output = sim.config.output;
    RunFileStream s(a, sim.config.output, sim.hand->params(), output_times(sim.config).size());
    RunOptions so = o;
    so.sink = &s;
    const RunResult r = run_simulation(sim, so);
    EXPECT_TRUE(r.samples.empty()) << "a run with a sink keeps no samples";
    s.finish(r, meta);
  }
  stop = false;
  Simulation sim = test::simulation("configs/paper-reference.yaml", overrides);
  const RunResult r = run_simulation(sim, o);
  write_run_file(b, r, meta);
}

/// Every dataset's shape, values, units, long_name, dimensions and attached
/// scales, and every root attribute but the run's wall time, are equal.
void expect_same_files(const std::string& a, const std::string& b, std::size_t samples) {
  H5::H5File fa(a, H5F_ACC_RDONLY), fb(b, H5F_ACC_RDONLY);
  const std::vector<std::string> names = h5::datasets(fa);
  ASSERT_EQ(names, h5::datasets(fb));
  for (const std::string& n : names) {
    H5::DataSet da = fa.openDataSet(n), db = fb.openDataSet(n);
    EXPECT_EQ(h5::dim_names(da), h5::dim_names(db)) << n;
    // HDF5's own reader of the scales (DIMENSION_LIST and the scale's
    // REFERENCE_LIST both) finds each variable attached to its dimensions.
    const std::vector<std::string> dims = h5::dim_names(da);
    for (std::size_t k = 0; k < dims.size() && H5DSis_scale(da.getId()) <= 0; ++k) {
      ASSERT_FALSE(dims[k].empty()) << n << " dimension " << k;
      H5::DataSet scale = fa.openDataSet(dims[k]);
      EXPECT_GT(H5DSis_attached(da.getId(), scale.getId(), static_cast<unsigned>(k)), 0)
          << n << " is not attached to " << dims[k];
    }
    for (const char* key : {"units", "long_name", "dimensions"})
      EXPECT_EQ(h5::string_attr(da, key), h5::string_attr(db, key)) << n << "@" << key;
    if (da.getDataType().getClass() != H5T_FLOAT) continue;
    const h5::Array x = h5::read_array(fa, n), y = h5::read_array(fb, n);
    EXPECT_EQ(x.shape, y.shape) << n;
    if (!x.dims.empty() && x.dims[0] == "time") {
      EXPECT_EQ(x.shape[0], samples) << n;
    }
    ASSERT_EQ(x.data.size(), y.data.size()) << n;
    std::size_t differ = 0;
    for (std::size_t i = 0; i < x.data.size(); ++i)
      differ += std::memcmp(&x.data[i], &y.data[i], sizeof(double)) != 0;
    EXPECT_EQ(differ, 0u) << n << ": values not bit-identical";
  }
  std::map<std::string, double> na, nb;
  std::map<std::string, std::string> sa, sb;
  h5::root_attrs(fa, na, sa);
  h5::root_attrs(fb, nb, sb);
  na.erase("wall_time");
  nb.erase("wall_time");
  EXPECT_EQ(na, nb);
  EXPECT_EQ(sa, sb);
}

TEST(RunFileStream, WritesTheFileOfTheFinishedRunAcrossBlocks) {
  // 0.5 s at 0.1 ms: 5,001 samples, two whole blocks and a part.
  const std::string a = temp_path("a.h5"), b = temp_path("b.h5");
  both({"t_end=0.5", "output.dt=1e-4"}, a, b);
  ASSERT_GT(5001u, 2 * RunFileStream::kBlock);
  expect_same_files(a, b, 5001);
  EXPECT_FALSE(fs::exists(a + ".tmp"));
}

TEST(RunFileStream, ARunEndingEarlyIsCutToItsSamples) {
  // Interrupted at 0.15 s of 0.3 s: the stream was sized for 3,001 samples.
  const std::string a = temp_path("c.h5"), b = temp_path("d.h5");
  both({"t_end=0.3", "output.dt=1e-4"}, a, b, 0.15);
  H5::H5File f(a, H5F_ACC_RDONLY);
  const h5::Array t = h5::read_array(f, "time");
  ASSERT_LT(t.data.size(), 3001u);
  EXPECT_NEAR(t.data.back(), 0.15, 1e-3);
  EXPECT_EQ(h5::string_attr(f, "status"), "failed");
  expect_same_files(a, b, t.data.size());
}

TEST(RunFileStream, HonoursSinglePrecisionCompressionAndTheVariableList) {
  const std::string a = temp_path("e.h5"), b = temp_path("f.h5");
  both({"t_end=0.2", "output.dt=1e-4", "output.precision=single", "output.compression=4",
        "output.variables=[q, normal_force, strain_potential]"},
       a, b);
  expect_same_files(a, b, 2001);
  H5::H5File f(a, H5F_ACC_RDONLY);
  EXPECT_EQ(f.openDataSet("q").getFloatType().getSize(), 4u);
  EXPECT_EQ(h5::datasets(f).size(), 3u + run_dimensions().size());
}

TEST(RunFileStream, AnUnfinishedStreamLeavesNoFile) {
  const std::string a = temp_path("g.h5");
  Simulation sim = test::simulation("configs/paper-reference.yaml", {"t_end=0.2", "output.dt=1e-4"});
  {
    RunFileStream s(a, sim.config.output, sim.hand->params(), output_times(sim.config).size());
    RunOptions o;
    o.sink = &s;
    run_simulation(sim, o);
    EXPECT_TRUE(fs::exists(s.temporary())) << "the samples went to the file as the run computed";
  }  // not finished: an interrupted run, an error
  EXPECT_FALSE(fs::exists(a + ".tmp"));
  EXPECT_FALSE(fs::exists(a));
}

TEST(RunFileStream, AnUnwritablePathIsAnErrorNamingIt) {
  Simulation sim = test::simulation("configs/paper-reference.yaml", {"t_end=0.01"});
  const std::string bad = temp_path("no/such/folder/x.h5");
  try {
    RunFileStream s(bad, sim.config.output, sim.hand->params(), 11);
    FAIL() << "no error";
  } catch (const Error& e) {
    test::expect_contains(e.what(), "cannot write " + bad);
  }
}

/// The run of `overrides` into `path` through a DeferredRunFile holding at
/// most `hold` samples, whose load returns once `released` reads true (set
/// by `release_at`, checked after each output sample: t ≥ release_at; < 0:
/// never during the run, so after it). Returns the samples it held.
std::size_t deferred(const std::vector<std::string>& overrides, const std::string& path,
                     std::size_t hold, double release_at, RunMetadata& meta) {
  Simulation sim = test::simulation("configs/paper-reference.yaml", overrides);
  meta.output = sim.config.output;
  const std::size_t expected = output_times(sim.config).size();
  std::atomic<bool> released{release_at == 0};
  DeferredRunFile file(path + ".tmp", hold, [&] {
    while (!released.load()) std::this_thread::sleep_for(std::chrono::microseconds(50));
    return DeferredRunFile::Opener([&] {
      return std::make_unique<RunFileStream>(path, sim.config.output, sim.hand->params(), expected);
    });
  });
  RunOptions o;
  o.sink = &file;
  if (release_at > 0) o.progress = [&](double t, double) {
    if (t >= release_at) released = true;
  };
  const RunResult r = run_simulation(sim, o);
  released = true;
  file.file().finish(r, meta);
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  return file.held();
}

/// The same run written after it from its samples.
void written_after(const std::vector<std::string>& overrides, const std::string& path,
                   const RunMetadata& meta) {
  Simulation sim = test::simulation("configs/paper-reference.yaml", overrides);
  write_run_file(path, run_simulation(sim, RunOptions{}), meta);
}

TEST(DeferredRunFile, WritesTheSameFileWhereverInTheRunItOpens) {
  // 0.5 s at 0.1 ms: 5,001 samples, two whole blocks and a part.
  const std::vector<std::string> run = {"t_end=0.5", "output.dt=1e-4"};
  RunMetadata meta;
  const std::string ref = temp_path("deferred_ref.h5");
  written_after(run, ref, RunMetadata{});
  struct Case {
    const char* what;
    double release_at;
    std::size_t hold;
  };
  for (const Case& c : {Case{"at once", 0, 5001}, Case{"across a block, mid-run", 0.25, 5001},
                        Case{"after the run: every sample held", -1, 5001},
                        Case{"at once, through a ring of 100 samples (50 times round)", 0, 100},
                        Case{"mid-run, through a ring of 1,000 samples", 0.05, 1000}}) {
    const std::string a = temp_path("deferred.h5");
    const std::size_t held = deferred(run, a, c.hold, c.release_at, meta);
    SCOPED_TRACE(std::string(c.what) + ", " + std::to_string(held) + " samples held");
    expect_same_files(a, ref, 5001);
    if (c.release_at < 0) {
      EXPECT_EQ(held, 5001u);
    } else if (c.release_at > 0) {
      EXPECT_GE(held, static_cast<std::size_t>(c.release_at / 1e-4))
          << "held until released at t = " << c.release_at << " s";
    }
  }
}

TEST(DeferredRunFile, SamplesThroughItsRingWriteTheSameFile) {
  // A run's 1,001 samples through a ring of 100 (ten times round) write the
  // file the samples give when written at once.
  const std::vector<std::string> run = {"t_end=0.1", "output.dt=1e-4"};
  Simulation sim = test::simulation("configs/paper-reference.yaml", run);
  const RunResult ref = run_simulation(sim, RunOptions{});
  ASSERT_EQ(ref.samples.size(), 1001u);
  const std::string a = temp_path("deferred_ring.h5"), b = temp_path("deferred_ring_ref.h5");
  RunMetadata meta;
  meta.output = sim.config.output;
  write_run_file(b, ref, meta);
  DeferredRunFile file(a + ".tmp", 100, [&] {
    return DeferredRunFile::Opener([&] {
      return std::make_unique<RunFileStream>(a, sim.config.output, sim.hand->params(), 1001);
    });
  });
  for (std::size_t k = 0; k < ref.samples.size(); ++k) file.add(ref.time[k], ref.samples[k]);
  file.file().finish(ref, meta);
  expect_same_files(a, b, 1001);
}

TEST(DeferredRunFile, TheRunsFinalSampleWithASinkIsItsLastSampleBitForBit) {
  // The run gives its samples to the sink; RunResult::final_sample is the
  // last of them, the same as the run's without a sink.
  const std::vector<std::string> run = {"t_end=0.2", "output.dt=1e-3"};
  Simulation plain = test::simulation("configs/paper-reference.yaml", run);
  const RunResult ref = run_simulation(plain, RunOptions{});
  Simulation sim = test::simulation("configs/paper-reference.yaml", run);
  const std::string a = temp_path("deferred_final.h5");
  DeferredRunFile file(a + ".tmp", 64, [&] {
    return DeferredRunFile::Opener([&] {
      return std::make_unique<RunFileStream>(a, sim.config.output, sim.hand->params(), 201);
    });
  });
  RunOptions o;
  o.sink = &file;
  const RunResult r = run_simulation(sim, o);
  const Sample &x = r.final_sample, &y = ref.samples.back();
  const auto same = [](const auto& u, const auto& v) {  // bit for bit
    const auto bytes = sizeof(double) * static_cast<std::size_t>(u.size());
    return std::memcmp(u.data(), v.data(), bytes) == 0;
  };
  EXPECT_TRUE(same(x.x, y.x) && same(x.xd, y.xd) && same(x.w, y.w) && same(x.quat, y.quat));
  EXPECT_TRUE(same(x.q[0], y.q[0]) && same(x.q[1], y.q[1]) && same(x.lambda, y.lambda));
  EXPECT_TRUE(same(x.setpoint.position, y.setpoint.position));
  EXPECT_EQ(std::memcmp(&x.energy, &y.energy, sizeof x.energy), 0)
      << x.energy << " vs " << y.energy;
  EXPECT_EQ(x.dissipated, y.dissipated);
  EXPECT_EQ(x.spin_moment, y.spin_moment);
  RunMetadata meta;
  meta.output = sim.config.output;
  file.file().finish(r, meta);
}

TEST(DeferredRunFile, AtItsLimitTheRunWaitsForTheLoad) {
  // At most 1,000 of the 1,501 samples are held, then add() waits for the
  // load. The load takes three times as long as the whole run does without a
  // file (timed first: a sanitizer build is ~50x slower), so the run reaches
  // the limit before it returns.
  const std::vector<std::string> run = {"t_end=0.15", "output.dt=1e-4"};
  const auto since = [](std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  auto t0 = std::chrono::steady_clock::now();
  {
    Simulation timed = test::simulation("configs/paper-reference.yaml", run);
    run_simulation(timed, RunOptions{});
  }
  const double load_s = 3 * since(t0);
  Simulation sim = test::simulation("configs/paper-reference.yaml", run);
  const std::string a = temp_path("deferred_limit.h5"), ref = temp_path("deferred_limit_ref.h5");
  RunMetadata meta;
  meta.output = sim.config.output;
  DeferredRunFile file(a + ".tmp", 1000, [&] {
    std::this_thread::sleep_for(std::chrono::duration<double>(load_s));
    return DeferredRunFile::Opener([&] {
      return std::make_unique<RunFileStream>(a, sim.config.output, sim.hand->params(), 1501);
    });
  });
  RunOptions o;
  o.sink = &file;
  t0 = std::chrono::steady_clock::now();
  const RunResult r = run_simulation(sim, o);
  const double run_s = since(t0);
  file.file().finish(r, meta);
  EXPECT_EQ(file.held(), 1000u);
  EXPECT_GE(run_s, 0.9 * load_s) << "the run went on past the limit without the file";
  written_after(run, ref, RunMetadata{});
  expect_same_files(a, ref, 1501);
}

TEST(DeferredRunFile, ALoadThatFailsIsReportedByFileAndLeavesNoFile) {
  Simulation sim = test::simulation("configs/paper-reference.yaml", {"t_end=0.05"});
  const std::string a = temp_path("deferred_fail.h5");
  {
    DeferredRunFile file(a + ".tmp", 100, []() -> DeferredRunFile::Opener {
      throw Error("cannot load its commands module: libtorsim_commands.so: no such file");
    });
    EXPECT_TRUE(fs::exists(a + ".tmp")) << "created before the run";
    RunOptions o;
    o.sink = &file;
    EXPECT_NO_THROW(run_simulation(sim, o)) << "add() records the failure, never throws";
    try {
      file.file();
      FAIL() << "no error";
    } catch (const Error& e) {
      test::expect_contains(e.what(), "cannot load its commands module");
    }
  }
  EXPECT_FALSE(fs::exists(a + ".tmp"));
  EXPECT_FALSE(fs::exists(a));
}

TEST(DeferredRunFile, AFolderThatCannotBeWrittenIsRefusedBeforeTheRun) {
  const std::string bad = temp_path("no/such/folder/x.h5.tmp");
  bool loaded = false;
  try {
    DeferredRunFile file(bad, 100, [&] {
      loaded = true;
      return DeferredRunFile::Opener();
    });
    FAIL() << "no error";
  } catch (const Error& e) {
    test::expect_contains(e.what(), "cannot write " + bad);
  }
  EXPECT_FALSE(loaded) << "nothing is loaded for a file that cannot be written";
}

/// A file that records which thread gives it each sample, and fails (throws
/// from add) at sample `fail_at`.
struct RecordingSink final : RunFileSink {
  std::thread::id opened_on = std::this_thread::get_id();
  std::size_t adds = 0, fail_at = std::numeric_limits<std::size_t>::max();
  std::vector<double> times;        ///< of the samples taken (before the failure)
  std::vector<std::thread::id> by;  ///< the thread of each add
  std::string tmp = "recording.tmp";
  void add(double t, const Sample&) override {
    by.push_back(std::this_thread::get_id());
    if (adds++ == fail_at) throw Error("cannot write recording.h5: disk full (test)");
    times.push_back(t);
  }
  void finish(const RunResult&, const RunMetadata&) override {}
  const std::string& temporary() const override { return tmp; }
};

TEST(DeferredRunFile, TheFileHearsOnlyFromTheWriterUntilFileReturnsThenFromTheCaller) {
  // Every call into the file from one thread at a time (HDF5 is not
  // thread-safe): the opener and each add() on the writer, never on the
  // run's thread, until file() has returned; later samples on the caller's.
  const std::string a = temp_path("deferred_threads.h5");
  RecordingSink* sink = nullptr;
  Sample s;
  DeferredRunFile file(a + ".tmp", 300, [&] {
    return DeferredRunFile::Opener([&] {
      auto f = std::make_unique<RecordingSink>();
      sink = f.get();
      return f;
    });
  });
  for (int i = 0; i < 1000; ++i) file.add(1e-3 * i, s);  // 3 times round the ring
  RunFileSink& f = file.file();
  ASSERT_EQ(&f, sink);
  file.add(1.0, s);
  ASSERT_EQ(sink->times.size(), 1001u);
  EXPECT_NE(sink->opened_on, std::this_thread::get_id()) << "opened on the run's thread";
  for (std::size_t i = 0; i < 1000; ++i) {
    ASSERT_EQ(sink->by[i], sink->opened_on) << "sample " << i << " from another thread";
    ASSERT_EQ(sink->times[i], 1e-3 * static_cast<double>(i)) << "sample " << i << " out of order";
  }
  EXPECT_EQ(sink->by[1000], std::this_thread::get_id()) << "after file(): the caller's thread";
}

TEST(DeferredRunFile, AFileThatFailsTakesNoMoreSamplesAndDoesNotHoldUpTheRun) {
  // The file fails at its 500th sample; the ring (64 samples) would fill and
  // the run wait for ever if the writer stopped taking them. The run ends,
  // nothing after the failure reaches the file, and file() reports it.
  Simulation sim = test::simulation("configs/paper-reference.yaml", {"t_end=0.5", "output.dt=1e-4"});
  RecordingSink* sink = nullptr;
  DeferredRunFile file(temp_path("deferred_failing.h5") + ".tmp", 64, [&] {
    return DeferredRunFile::Opener([&] {
      auto f = std::make_unique<RecordingSink>();
      f->fail_at = 500;
      sink = f.get();
      return f;
    });
  });
  RunOptions o;
  o.sink = &file;
  const RunResult r = run_simulation(sim, o);
  EXPECT_EQ(r.time.size(), 5001u) << "the run went on to its end";
  try {
    file.file();
    FAIL() << "no error";
  } catch (const Error& e) {
    test::expect_contains(e.what(), "disk full (test)");
  }
  ASSERT_NE(sink, nullptr);
  EXPECT_EQ(sink->adds, 501u) << "samples given to the file after it failed";
  EXPECT_EQ(sink->times.size(), 500u);
}

TEST(DeferredRunFile, DestroyedBeforeItsFileOpensItNeverOpensItAndLeavesNothing) {
  // An interrupted `torsim run`: the DeferredRunFile goes before its module
  // has loaded. The opener is not called (the file would only be removed),
  // the samples are dropped, and PATH.tmp is gone.
  const std::string a = temp_path("deferred_dropped.h5");
  std::atomic<int> opened{0};
  Sample s;
  {
    DeferredRunFile file(a + ".tmp", 1000, [&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      return DeferredRunFile::Opener([&] {
        ++opened;
        return std::make_unique<RecordingSink>();
      });
    });
    for (int i = 0; i < 300; ++i) file.add(1e-3 * i, s);
  }
  EXPECT_EQ(opened.load(), 0);
  EXPECT_FALSE(fs::exists(a + ".tmp"));
}

}  // namespace
}  // namespace torsim
