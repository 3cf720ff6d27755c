#pragma once
// Runs a command-line tool of the project (a real binary) with stdout and stderr captured in
// files, optionally sending a signal once a text appears in its output.

#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <string>
#include <vector>

#include "services/test_utils.hpp"

namespace srq::test {

struct CliResult {
  int status = -1;  ///< exit status, or 128 + signal
  std::string out;
  std::string err;
};

/// Runs `binary args...` with stdout/stderr in files of `dir`. When `signal_after` is not empty,
/// `sig` is sent once that text appears in stdout+stderr.
inline CliResult runCli(const std::string& binary, const std::vector<std::string>& args,
                        const TempDir& dir, const std::string& signal_after = "",
                        int sig = SIGINT) {
  const std::string out_file = dir.file("stdout.txt");
  const std::string err_file = dir.file("stderr.txt");
  const pid_t pid = fork();
  if (pid == 0) {
    std::FILE* o = std::freopen(out_file.c_str(), "w", stdout);
    std::FILE* e = std::freopen(err_file.c_str(), "w", stderr);
    if (o == nullptr || e == nullptr) {
      _exit(120);
    }
    std::vector<std::string> copy = args;
    copy.insert(copy.begin(), binary);
    std::vector<char*> argv;
    for (auto& a : copy) {
      argv.push_back(a.data());
    }
    argv.push_back(nullptr);
    execv(binary.c_str(), argv.data());
    _exit(121);
  }
  int wstatus = 0;
  if (!signal_after.empty()) {
    bool sent = false;
    while (waitpid(pid, &wstatus, WNOHANG) == 0) {
      if (!sent &&
          (readText(out_file) + readText(err_file)).find(signal_after) != std::string::npos) {
        kill(pid, sig);
        sent = true;
      }
      usleep(5000);
    }
  } else {
    waitpid(pid, &wstatus, 0);
  }
  CliResult r;
  r.status = WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : 128 + WTERMSIG(wstatus);
  r.out = readText(out_file);
  r.err = readText(err_file);
  return r;
}

}  // namespace srq::test
