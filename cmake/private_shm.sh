#!/usr/bin/env bash
# Runs a test in a mount namespace of its own with a private /dev/shm, so that it can check that
# its processes leave no shared-memory files behind while other tests run in parallel. Where
# namespaces are not permitted (not root), runs it as it is and says so; the test then judges only
# the files it can attribute to its own processes (ASCENTO_SHARED_SHM=1).
if [ "$(id -u)" = 0 ] && unshare --mount --propagation private true 2>/dev/null; then
  exec unshare --mount --propagation private bash -c 'mount -t tmpfs -o size=512m tmpfs /dev/shm && exec "$@"' _ "$@"
fi
echo "private_shm: no mount namespace here; sharing /dev/shm" >&2
ASCENTO_SHARED_SHM=1 exec "$@"
