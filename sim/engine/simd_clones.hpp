#pragma once
// Hot loops that vectorise are built three times, for AVX-512 (x86-64-v4), AVX2 (x86-64-v3) and
// the baseline, and the loader picks the best one the machine runs: one binary runs anywhere.
// (The project builds for baseline x86-64, so without this GCC would vectorise 2 doubles wide.)
#define MM_SIMD_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
