// bench_startup LABEL RUNS -- COMMAND [ARGS...]: runs COMMAND as a fresh process RUNS times (after
// one run that is not counted: it warms the page cache, so "cold" means a new process, not a cold
// disk) and prints the medians of its wall time (fork to exit), CPU time (user + system, from
// wait4) and peak RSS. The one-shot figures of scripts/bench: `terramap --version`, one whole
// `terramap ground` run. COMMAND's stdout and stderr go to /dev/null; a run that fails stops the
// benchmark with its status.
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

namespace {

struct Sample {
  double wall_ms, cpu_ms, rss_mb;
};

double nowMs() {
  timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
}

bool runOnce(char** argv, Sample& s) {
  const double t0 = nowMs();
  const pid_t pid = fork();
  if (pid < 0) return false;
  if (pid == 0) {
    const int null = open("/dev/null", O_RDWR);
    if (null >= 0) {
      dup2(null, 0);
      dup2(null, 1);
      dup2(null, 2);
    }
    execvp(argv[0], argv);
    _exit(127);
  }
  int status = 0;
  rusage ru{};
  if (wait4(pid, &status, 0, &ru) != pid) return false;
  s.wall_ms = nowMs() - t0;
  s.cpu_ms = double(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) * 1e3 +
             double(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) * 1e-3;
  s.rss_mb = double(ru.ru_maxrss) / 1024.0;  // KiB on Linux
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::fprintf(stderr, "bench_startup: %s exited with status %d\n", argv[0],
                 WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status));
    return false;
  }
  return true;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5 || std::string(argv[3]) != "--") {
    std::fprintf(stderr, "usage: bench_startup LABEL RUNS -- COMMAND [ARGS...]\n");
    return 2;
  }
  const std::string label = argv[1];
  const int runs = std::atoi(argv[2]);
  if (runs < 1) {
    std::fprintf(stderr, "bench_startup: RUNS must be >= 1\n");
    return 2;
  }
  char** cmd = argv + 4;
  Sample s{};
  if (!runOnce(cmd, s)) return 1;  // warm-up, not counted
  std::vector<double> wall, cpu, rss;
  for (int i = 0; i < runs; ++i) {
    if (!runOnce(cmd, s)) return 1;
    wall.push_back(s.wall_ms);
    cpu.push_back(s.cpu_ms);
    rss.push_back(s.rss_mb);
  }
  std::printf("%s: median %.1f ms wall (min %.1f, max %.1f), %.1f ms CPU (user + sys), peak RSS %.1f MB; %d runs\n",
              label.c_str(), median(wall), *std::min_element(wall.begin(), wall.end()),
              *std::max_element(wall.begin(), wall.end()), median(cpu), median(rss), runs);
  return 0;
}
