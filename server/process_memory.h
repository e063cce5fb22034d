#ifndef POSESTREAM_SERVER_PROCESS_MEMORY_H_
#define POSESTREAM_SERVER_PROCESS_MEMORY_H_

namespace posestream::server {

// Hands memory freed by closed sessions and by session set-up (decoded
// background frames) back to the system, so that the server's resident size
// follows its sessions instead of its peak. At most once a second (a trim
// walks the heap: tens of ms); a release asked for sooner is left pending.
void ReleaseFreedMemory();
// Does a pending release (the session reaper calls it every few seconds).
void ReleasePendingMemory();

// Caps glibc's malloc arenas at `arenas`. Each thread that allocates may
// otherwise get an arena of its own, and memory freed in one cannot serve
// another: with gRPC's, the workers' and the filters' threads, 8 sessions held
// about 10 % more (146 against 133 MB). Call before starting threads.
void LimitAllocatorArenas(int arenas);

}  // namespace posestream::server

#endif  // POSESTREAM_SERVER_PROCESS_MEMORY_H_
