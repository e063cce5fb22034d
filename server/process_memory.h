#ifndef POSESTREAM_SERVER_PROCESS_MEMORY_H_
#define POSESTREAM_SERVER_PROCESS_MEMORY_H_

namespace posestream::server {

// Hands memory freed by closed sessions and by session set-up (decoded
// background frames) back to the system, so that the server's resident size
// follows its sessions instead of its peak. A trim walks the heap (tens of
// ms) and stalls every thread that allocates meanwhile, so it runs only when
// no frame has been tracked for a second, at most once a second; a release
// asked for otherwise is left pending. Under a steady load freed memory is
// reused instead.
void ReleaseFreedMemory();
// Does a pending release when the server is quiet (the session reaper calls
// it every few seconds).
void ReleasePendingMemory();
// Called for every frame tracked: a trim waits for a quiet second after it.
void NoteFrameTracked();

// Caps glibc's malloc arenas at `arenas`. Each thread that allocates may
// otherwise get an arena of its own, and memory freed in one cannot serve
// another: with gRPC's, the workers' and the filters' threads, 8 sessions held
// about 10 % more (146 against 133 MB). Call before starting threads.
void LimitAllocatorArenas(int arenas);

}  // namespace posestream::server

#endif  // POSESTREAM_SERVER_PROCESS_MEMORY_H_
