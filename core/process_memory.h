// Process-wide memory settings for a program that works through video frames. Called once, by a
// program's main (the CLI, the benches), before any frame is decoded; library code never calls it.
#pragma once

namespace sagitta {

// Frame-sized buffers (a decoded frame, its intensity image, a whole-frame detection's
// temporaries, findContours' copy) are allocated and freed many times per frame. glibc's default
// malloc hands such blocks back to the kernel (trims the heap, or maps them on their own), and the
// next frame's first touch of each page is a page fault: ~200 faults per 720p frame, ~10 us each
// on this machine's virtual CPUs, 25 % of a whole `sagitta track` run (docs/tracker.md, "Measured
// figures"). This keeps freed blocks up to kMaxFrameBlockBytes in the heap and trims the heap
// only when more than kTrimThresholdBytes are free at its top: the memory a run holds stays
// bounded by its own peak. Returns false where the allocator has no such settings (not glibc;
// AddressSanitizer's allocator, whose mallopt is a no-op), where it changes nothing.
inline constexpr int kMaxFrameBlockBytes = 32 << 20;   // a 4K BGR frame is 24.9 MB
inline constexpr int kTrimThresholdBytes = 256 << 20;
bool KeepFrameBuffersAllocated();

}  // namespace sagitta
