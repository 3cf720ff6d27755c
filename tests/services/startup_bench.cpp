// Whole-process cost of srq commands: posix_spawn + waitpid of the real binary, so dynamic
// loading, static initialisers and the command itself are all in the figure. Each benchmark runs
// for the srq of this build (new) and, when SRQ_BASELINE_BINARY names another srq binary (e.g.
// one built from main), for that one too, interleaved in the same run, so medians and their ratio
// come from the same machine load:
//   SRQ_BASELINE_BINARY=/path/to/old/srq srq_startup_bench --benchmark_repetitions=20
//       --benchmark_report_aggregates_only=true       (one command line)
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

extern char** environ;

namespace {

/// Runs `binary args...` with stdout/stderr to /dev/null; false when it could not run or failed.
bool run(const std::string& binary, const std::vector<std::string>& args) {
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(binary.c_str()));
  for (const std::string& a : args) {
    argv.push_back(const_cast<char*>(a.c_str()));
  }
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, binary.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) {
    return false;
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

std::string binaryFor(bool baseline) {
  if (!baseline) {
    return SRQ_BINARY;
  }
  const char* b = std::getenv("SRQ_BASELINE_BINARY");
  return b != nullptr ? b : "";
}

void spawnBench(benchmark::State& state, const std::vector<std::string>& args) {
  const std::string binary = binaryFor(state.range(0) == 1);
  if (binary.empty()) {
    state.SkipWithError("SRQ_BASELINE_BINARY not set");
    return;
  }
  for (auto _ : state) {
    if (!run(binary, args)) {
      state.SkipWithError(("failed: " + binary).c_str());
      return;
    }
  }
  state.SetLabel(state.range(0) == 1 ? "baseline" : "new");
}

void BM_SrqHelp(benchmark::State& state) { spawnBench(state, {"--help"}); }

void BM_SrqVisibilityKitti(benchmark::State& state) {
  const std::string out =
      (std::filesystem::temp_directory_path() / ("srq_startup_bench_" + std::to_string(getpid())))
          .string();
  spawnBench(state,
             {"visibility", "--cloud", SRQ_DATA_DIR "/kitti_raw/0000000000.bin", "--out", out});
  std::filesystem::remove_all(out);
}

// Arg 0: this build's srq; arg 1: SRQ_BASELINE_BINARY.
BENCHMARK(BM_SrqHelp)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SrqVisibilityKitti)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
