#include "server/process_memory.h"

#include <malloc.h>

namespace posestream::server {

void ReleaseFreedMemory() { malloc_trim(0); }

void LimitAllocatorArenas(int arenas) { mallopt(M_ARENA_MAX, arenas); }

}  // namespace posestream::server
