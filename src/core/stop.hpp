#pragma once
// Graceful stop on SIGTERM: a cluster pre-empts or times out a task with SIGTERM and later
// requeues it. The long loops (training steps, generated episodes) poll stop_requested() and
// throw Interrupted, so the job leaves its last complete checkpoint, removes its temporaries
// and exits 75; the requeued task continues with --resume.
#include <string>

namespace efference {

// Installs the SIGTERM (and SIGINT) handler; until then the signals keep their default.
void install_stop_handler();
bool stop_requested();
// Throws Interrupted("<where>: stopped by SIGTERM ...") once a stop was requested.
void throw_if_stop_requested(const std::string& where);

}  // namespace efference
