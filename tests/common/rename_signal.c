/* LD_PRELOAD shim for the kill tests: sends this process a signal at its Nth rename.
 *   EFFERENCE_TEST_SIGNAL_AT=N      the rename (rename, renameat, renameat2) to act at, from 1
 *   EFFERENCE_TEST_SIGNAL=K         the signal number (default 9, SIGKILL)
 *   EFFERENCE_TEST_SIGNAL_AFTER=1   after the rename is done, not before it
 * Without EFFERENCE_TEST_SIGNAL_AT renames are only passed on. Every rename is counted in
 * EFFERENCE_TEST_RENAME_LOG (one line each), if it is set, so a test knows how many there
 * are. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static int g_count = 0;

static void before_or_after(int after) {
  const char* at = getenv("EFFERENCE_TEST_SIGNAL_AT");
  const char* when = getenv("EFFERENCE_TEST_SIGNAL_AFTER");
  const int want_after = when != NULL && strcmp(when, "1") == 0;
  if (!after) {
    ++g_count;
    const char* log = getenv("EFFERENCE_TEST_RENAME_LOG");
    if (log != NULL) {
      const int fd = open(log, O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
      if (fd >= 0) {
        const ssize_t w = write(fd, "r\n", 2);
        (void)w;
        close(fd);
      }
    }
  }
  if (at == NULL || atoi(at) != g_count || want_after != after) return;
  const char* sig = getenv("EFFERENCE_TEST_SIGNAL");
  kill(getpid(), sig != NULL ? atoi(sig) : SIGKILL);
}

int rename(const char* from, const char* to) {
  static int (*real)(const char*, const char*) = NULL;
  if (real == NULL) real = (int (*)(const char*, const char*))dlsym(RTLD_NEXT, "rename");
  before_or_after(0);
  const int rc = real(from, to);
  before_or_after(1);
  return rc;
}

int renameat(int a, const char* from, int b, const char* to) {
  static int (*real)(int, const char*, int, const char*) = NULL;
  if (real == NULL)
    real = (int (*)(int, const char*, int, const char*))dlsym(RTLD_NEXT, "renameat");
  before_or_after(0);
  const int rc = real(a, from, b, to);
  before_or_after(1);
  return rc;
}

int renameat2(int a, const char* from, int b, const char* to, unsigned flags) {
  static int (*real)(int, const char*, int, const char*, unsigned) = NULL;
  if (real == NULL)
    real = (int (*)(int, const char*, int, const char*, unsigned))dlsym(RTLD_NEXT, "renameat2");
  before_or_after(0);
  const int rc = real(a, from, b, to, flags);
  before_or_after(1);
  return rc;
}
