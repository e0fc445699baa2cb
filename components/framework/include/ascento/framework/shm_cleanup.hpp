// Removal of the shared-memory files a dead Fast DDS process leaves in /dev/shm.
//
// Fast DDS cleans up after a process that exits cleanly. After a crash or SIGKILL its
// shared-memory transport segments (fastrtps_<id>, fastrtps_port<N>) are reclaimed by a later
// participant only, and its data-sharing segments (fast_datasharing_<guid>_<entity>) by nobody
// (ENVIRONMENT-NOTES). Whoever sees a process die (the launcher) calls this.
#pragma once

#include <string>
#include <vector>

namespace ascento::fw {

struct ShmCleanupOptions {
  std::string dir = "/dev/shm";
  // Transport segments younger than this are left alone: their owner may be starting and not yet
  // hold the segment's lock.
  double min_age_s = 1.0;
};

// Removes (and returns the names of) the files whose owner no longer runs:
//  - fastrtps_* segments whose companion "_el" lock file is not locked by anyone (every live
//    owner holds an exclusive flock on it), with the lock file and the port's semaphore;
//  - fast_datasharing_* segments whose GUID prefix names a process id (bytes 4-5, the low 16 bits
//    of the pid, little endian) that no running process has.
std::vector<std::string> remove_stale_fastdds_shm(const ShmCleanupOptions& options = {});

// The data-sharing segments whose GUID prefix carries `pid` (its low 16 bits).
std::vector<std::string> datasharing_segments_of(int pid, const std::string& dir = "/dev/shm");

}  // namespace ascento::fw
