// The app's tests that run our programs as processes (test_sites, test_drivers): a child process
// with its output in a file, bounded waits, and the figures of experiment 1 from a run's log.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <doctest/doctest.h>

#include "test_support.h"

extern char** environ;

namespace avt::test::processes {

using Clock = std::chrono::steady_clock;

inline std::string Bin(const char* name) { return (avt::test::BinaryDir() / "bin" / name).string(); }
inline std::string Scenario(const char* name) {
  return (avt::test::SourceDir() / "assets/scenarios" / (std::string(name) + ".toml")).string();
}

inline int Shell(const std::string& command) { return std::system(command.c_str()); }

inline std::string ReadAll(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A child process whose stdout and stderr go to a file.
class Process {
 public:
  Process(const std::vector<std::string>& args, const std::filesystem::path& out) : out_(out) {
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    if (posix_spawn(&pid_, argv[0], &actions, nullptr, argv.data(), environ) != 0) pid_ = 0;
    posix_spawn_file_actions_destroy(&actions);
  }
  ~Process() {
    if (pid_ > 0) {
      Kill(SIGKILL);
      Wait(5.0);
    }
  }
  void Kill(int signal) {
    if (pid_ > 0) kill(pid_, signal);
  }
  // The exit status (128 + signal when killed); -1 when it did not end within `seconds`.
  int Wait(double seconds) {
    const auto until = Clock::now() + std::chrono::duration<double>(seconds);
    while (pid_ > 0) {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = 0;
        status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        break;
      }
      if (Clock::now() > until) return -1;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return status_;
  }
  std::string Output() const { return ReadAll(out_); }
  // Waits until the output holds `text`; false after `seconds`.
  bool WaitFor(const std::string& text, double seconds) const {
    const auto until = Clock::now() + std::chrono::duration<double>(seconds);
    while (Clock::now() < until) {
      if (Output().find(text) != std::string::npos) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }
  bool started() const { return pid_ > 0 || status_ >= 0; }

 private:
  std::filesystem::path out_;
  pid_t pid_ = 0;
  int status_ = -1;
};

struct Experiment1Figures {
  double closest[3] = {1e9, 1e9, 1e9};
  double min_d = 1e9, mean_force = 0.0, max_force = 0.0;
  int contact = 0;
};

inline Experiment1Figures Figures(const std::vector<avt::test::CsvRow>& rows) {
  const double goals[3][3] = {{0.600, -0.150, 0.2639}, {0.500, 0.050, 0.2697}, {0.340, 0.180, 0.2816}};
  Experiment1Figures f;
  double sum = 0.0;
  for (const auto& r : rows) {
    for (int g = 0; g < 3; ++g) {
      const double dx = r.Number("x") - goals[g][0], dy = r.Number("y") - goals[g][1], dz = r.Number("z") - goals[g][2];
      f.closest[g] = std::min(f.closest[g], std::sqrt(dx * dx + dy * dy + dz * dz));
    }
    f.min_d = std::min(f.min_d, r.Number("d"));
    if (!r["force_normal"].empty() && r.Number("force_normal") > 0.5) {
      sum += r.Number("force_normal");
      f.max_force = std::max(f.max_force, r.Number("force_normal"));
      ++f.contact;
    }
  }
  f.mean_force = f.contact ? sum / f.contact : 0.0;
  return f;
}

// Experiment 1 in one process (simulated time), for comparison.
inline Experiment1Figures OneProcess(const std::filesystem::path& dir, const std::string& scenario) {
  const int status = Shell(Bin("avteleop") + " run --headless --scenario " + scenario + " --log " +
                           (dir / "one.csv").string() + " >" + (dir / "one.out").string() + " 2>&1");
  REQUIRE(status == 0);
  return Figures(avt::test::ReadCsvLog(dir / "one.csv"));
}

inline void Print(const char* what, const Experiment1Figures& f) {
  MESSAGE(std::string(what) << ": closest " << f.closest[0] * 1e3 << ", " << f.closest[1] * 1e3 << ", " << f.closest[2] * 1e3
               << " mm; min d " << f.min_d * 1e3 << " mm; contact " << f.contact * 0.01 << " s at " << f.mean_force
               << " N (max " << f.max_force << " N)");
}

}  // namespace avt::test::processes
