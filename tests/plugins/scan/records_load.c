#define _POSIX_C_SOURCE 200809L
/* A working filter that records every process it is loaded into: a constructor appends "<pid> <parent pid>"
 * to the file named by ATTITUDE_TEST_LOAD_LOG (when set). */
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

__attribute__((constructor)) static void rl_record(void) {
  const char *log = getenv("ATTITUDE_TEST_LOAD_LOG");
  char line[64];
  int fd, n;
  if (!log || !*log) return;
  fd = open(log, O_WRONLY | O_APPEND | O_CREAT, 0644);
  if (fd < 0) return;
  n = snprintf(line, sizeof line, "%ld %ld\n", (long)getpid(), (long)getppid());
  if (n > 0 && write(fd, line, (size_t)n) != n) { /* nothing to do */
  }
  close(fd);
}
#define MB_ID "test.records-load"
#define MB_CAPS 0
#define MB_HOOK(s, smp) ((void)(s), (void)(smp))
#include "../misbehaving.h"
