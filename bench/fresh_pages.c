// What a first touch of fresh memory costs on this machine: N MiB mapped, advised to 2 MiB
// pages (HUGE=1) or 4 KiB ones (HUGE=0), one byte written a page, three times in a row
// (the second and third map pages the first just freed).
//   cc -O2 -o /tmp/fresh_pages bench/fresh_pages.c && sleep 10 && /tmp/fresh_pages 64 1
#define _GNU_SOURCE
#include <stdio.h>
#include <stdlib.h>
#include <sys/mman.h>
#include <time.h>

static double now_ms(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

int main(int argc, char** argv) {
  if (argc != 3) {
    fprintf(stderr, "usage: %s MIB HUGE(0|1)\n", argv[0]);
    return 2;
  }
  const size_t mib = (size_t)atoi(argv[1]), huge = (size_t)atoi(argv[2]);
  const size_t bytes = mib << 20, align = (size_t)2 << 20;
  for (int round = 0; round < 3; ++round) {
    char* mapped = mmap(NULL, bytes + align, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (mapped == MAP_FAILED) {
      perror("mmap");
      return 1;
    }
    char* p = (char*)(((size_t)mapped + align - 1) & ~(align - 1));
    madvise(p, bytes, huge ? MADV_HUGEPAGE : MADV_NOHUGEPAGE);
    const double start = now_ms();
    for (size_t i = 0; i < bytes; i += 4096) p[i] = 1;
    const double ms = now_ms() - start;
    printf("round %d: %zu MiB, %s pages: %.1f ms (%.2f ms a MiB)\n", round, mib, huge ? "2 MiB" : "4 KiB", ms,
           ms / (double)mib);
    munmap(mapped, bytes + align);
  }
  return 0;
}
