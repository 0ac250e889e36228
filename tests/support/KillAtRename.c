/* LD_PRELOAD shim for the kill-at-any-instant tests: rename(2) number
 * $PIPESCAN_KILL_AT_RENAME of the process (counted from 1, over all threads) is followed, or
 * with PIPESCAN_KILL_WHEN=before preceded, by SIGKILL: the instants at which a killed job
 * leaves its output folder in a new state. With $PIPESCAN_COUNT_RENAMES_TO set, the number of
 * renames is written to that file when the process exits. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int renames = 0;

int rename(const char* from, const char* to) {
  static int (*real_rename)(const char*, const char*) = 0;
  if (!real_rename) real_rename = (int (*)(const char*, const char*))dlsym(RTLD_NEXT, "rename");
  const char* at = getenv("PIPESCAN_KILL_AT_RENAME");
  const char* when = getenv("PIPESCAN_KILL_WHEN");
  const int target = at ? atoi(at) : 0;
  const int mine = __atomic_add_fetch(&renames, 1, __ATOMIC_SEQ_CST);
  if (mine == target && when && strcmp(when, "before") == 0) raise(SIGKILL);
  const int result = real_rename(from, to);
  if (mine == target) raise(SIGKILL);
  return result;
}

__attribute__((destructor)) static void writeCount(void) {
  const char* file = getenv("PIPESCAN_COUNT_RENAMES_TO");
  if (!file) return;
  FILE* f = fopen(file, "w");
  if (!f) return;
  fprintf(f, "%d\n", __atomic_load_n(&renames, __ATOMIC_SEQ_CST));
  fclose(f);
}
