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
  for (int sig : {SIGTERM, SIGINT, SIGHUP}) sigaction(sig, &sa, nullptr);
}

bool stop_requested() { return g_signal != 0; }

const char* stop_signal_name() {
  switch (g_signal) {
    case 0:
      return "";
    case SIGINT:
      return "SIGINT";
    case SIGHUP:
      return "SIGHUP";
    default:
      return "SIGTERM";
  }
}

void throw_if_stop_requested(const std::string& where, const std::string& kept) {
  if (g_signal == 0) return;
  throw Interrupted(where + ": stopped by " + stop_signal_name() + "; " + kept);
}

}  // namespace efference
