// The lines the QEMU test's host side (run_qemu_test.sh) reads from the guest programs
// (can_guest, dds_peer) on the serial console:
//   CHECK <prefix><name> PASS|FAIL <detail>
//   RESULT <prefix><name> <value>
// and the programs' exit status: 1 once any check failed.
#pragma once

#include <cstdio>
#include <string>

namespace ascento::hardware::qemu {

class GuestReport {
 public:
  explicit GuestReport(const char* prefix) : prefix_(prefix) {}

  void check(const char* name, bool ok, const std::string& detail = "") {
    std::printf("CHECK %s%s %s %s\n", prefix_, name, ok ? "PASS" : "FAIL", detail.c_str());
    std::fflush(stdout);
    if (!ok) ++failures_;
  }

  void result(const char* name, double v) const {
    std::printf("RESULT %s%s %.3f\n", prefix_, name, v);
    std::fflush(stdout);
  }

  int exit_status() const { return failures_ == 0 ? 0 : 1; }

 private:
  const char* prefix_;
  int failures_ = 0;
};

}  // namespace ascento::hardware::qemu
