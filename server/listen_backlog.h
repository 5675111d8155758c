#pragma once
// Debian's cpp-httplib 0.11 is a compiled library whose listen() backlog is fixed at 5
// (CPPHTTPLIB_LISTEN_BACKLOG is baked into the .so). With 100 clients connecting at once
// most handshakes overflow that queue and are retried by the client after about a second,
// which showed up as a p99 of 0.8 s on GET .../setpoints. Linux lets listen() be called
// again on a listening socket to change its backlog, so after the library has bound and
// listened we find its socket and widen the queue.

namespace heatmpc::cli {

// Raises the backlog of this process's listening TCP socket(s) on port to backlog.
// Returns how many sockets were changed (0 when none was found).
int WidenListenBacklog(int port, int backlog);

}  // namespace heatmpc::cli
