/* A working but slow filter (2 ms per sample) whose attitude_negotiate starts a thread that aborts the process
 * 1 s later: whichever process loads it and runs it dies during the run (its scan is over by then). */
#define _POSIX_C_SOURCE 200809L
#include <pthread.h>
#include <stdlib.h>
#include <time.h>

static void *ta_later(void *arg) {
  struct timespec t = {1, 0};
  (void)arg;
  nanosleep(&t, NULL);
  abort();
}
static void ta_pause(void) {
  struct timespec t = {0, 2000000};
  nanosleep(&t, NULL);
}
static void ta_start(void) {
  pthread_t t;
  if (pthread_create(&t, NULL, ta_later, NULL) == 0) pthread_detach(t);
}
#define MB_ID "test.thread-aborts"
#define MB_CAPS 0
#define MB_HOOK(s, smp) ta_pause()
#define MB_NEGOTIATE_HOOK() ta_start()
#include "../misbehaving.h"
