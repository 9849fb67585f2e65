#pragma once
// Graceful stop on SIGTERM, SIGINT and SIGHUP: a cluster pre-empts or times out a task with
// SIGTERM and later requeues it, Ctrl-C sends SIGINT, a closed terminal SIGHUP. The long
// loops (training steps, generated episodes) and the steps before an output is swapped in
// poll stop_requested() and throw Interrupted, so the job removes its temporaries, keeps its
// last complete output and exits 75.
#include <string>

namespace efference {

// Installs the handler for SIGTERM, SIGINT and SIGHUP; until then they keep their default.
// Without SA_RESTART: a blocking wait returns EINTR, so the waiter can stop too.
void install_stop_handler();
bool stop_requested();
// "SIGTERM", "SIGINT" or "SIGHUP": the signal that asked for the stop ("" if none did).
const char* stop_signal_name();
// Throws Interrupted("<where>: stopped by SIG...; <kept>") once a stop was requested.
void throw_if_stop_requested(
    const std::string& where,
    const std::string& kept = "the last complete epoch is kept, continue with --resume");

}  // namespace efference
