#include "core/process_memory.h"

#include <cstdlib>  // defines __GLIBC__ on glibc (it comes from <features.h>)

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace sagitta {

bool KeepFrameBuffersAllocated() {
#if defined(__GLIBC__)
  // mallopt returns 1 on success. Setting either value turns off glibc's dynamic adjustment of
  // both, so both are set.
  return mallopt(M_MMAP_THRESHOLD, kMaxFrameBlockBytes) == 1 && mallopt(M_TRIM_THRESHOLD, kTrimThresholdBytes) == 1;
#else
  return false;
#endif
}

}  // namespace sagitta
