#include "core/stop.hpp"

#include <csignal>

#include "core/error.hpp"

namespace efference {

namespace {
volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_stop_signal(int sig) { g_signal = sig; }
}  // namespace

void install_stop_handler() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
}

bool stop_requested() { return g_signal != 0; }

void throw_if_stop_requested(const std::string& where) {
  if (g_signal == 0) return;
  throw Interrupted(where + ": stopped by " + (g_signal == SIGINT ? "SIGINT" : "SIGTERM") +
                    "; the last complete epoch is kept, continue with --resume");
}

}  // namespace efference
