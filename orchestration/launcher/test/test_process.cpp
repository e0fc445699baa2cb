// A stand-in process for the launcher's tests (no DDS):
//   launch_test_process crash MS CODE COUNTFILE   append a line to COUNTFILE, exit CODE after MS ms
//   launch_test_process stubborn                  ignore SIGINT (SIGTERM ends it)
//   launch_test_process parent PIDFILE            start a grandchild (pid written to PIDFILE),
//   sleep
#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  std::printf("test process %s, pid %d\n", mode.c_str(), getpid());
  std::fflush(stdout);
  if (mode == "crash" && argc == 5) {
    std::ofstream(argv[4], std::ios::app) << getpid() << "\n";
    usleep(static_cast<useconds_t>(std::atoi(argv[2]) * 1000));
    std::fprintf(stderr, "crashing with status %s\n", argv[3]);
    return std::atoi(argv[3]);
  }
  if (mode == "stubborn") {
    signal(SIGINT, SIG_IGN);
    while (true) pause();
  }
  if (mode == "parent" && argc == 3) {
    const pid_t c = fork();
    if (c == 0) {
      while (true) pause();
    }
    std::ofstream(argv[2]) << c << "\n";
    while (true) pause();
  }
  std::fprintf(stderr, "usage: %s crash MS CODE COUNTFILE | stubborn | parent PIDFILE\n", argv[0]);
  return 64;
}
