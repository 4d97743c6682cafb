// aura/plugin/isolation_protocol.hpp -- the wire between the host and aura-plugin-runner.
//
// A process-isolated plugin (workflow_config "isolation": "process"; any kind) runs in its own
// aura-plugin-runner process. The host starts it with three inherited descriptors:
//   fd 3  the command channel (stream socket): host -> runner calls (create, start,
//         on_frame, ...), runner -> host results (one result per call, in order);
//   fd 4  the service channel (stream socket): runner -> host host-service requests
//         (log, now_ns, emit_evidence, read_*, model_chat, run_finished), host -> runner
//         replies for those that answer; any runner thread may use it (one at a time);
//   fd 5  a memfd the host writes each frame's pixels into (frames never cross a socket).
// Every message is a fixed Header followed by `size` body bytes. The first message on
// the command channel is the runner's Hello: status AURA_OK and the plugin's description
// (JSON), or an error status and the reason.
// THREAD: a Channel is not synchronized; each side serializes its own use.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

namespace aura::plugin::wire {

inline constexpr int kCommandFd = 3;
inline constexpr int kServiceFd = 4;
inline constexpr int kFrameFd = 5;

enum class Op : std::uint32_t {
  // commands (host -> runner) and their results (runner -> host)
  hello = 1,
  create = 2,
  destroy = 3,
  start = 4,
  stop = 5,
  on_frame = 6,
  on_event = 7,
  capabilities = 8,
  result = 9,
  // skill executors: served, start (result b = the run), status (a = the run; result b =
  // the state, body = the progress as a double then the message), cancel (a = the run),
  // maintain (body = the request; result body = the answer)
  served = 10,
  skill_start = 11,
  skill_status = 12,
  skill_cancel = 13,
  maintain = 14,
  // decision engines: decide (body = the world; result body = the decision), reset,
  // describe (body = the format; result body = the description)
  decide = 15,
  reset = 16,
  describe = 17,
  // host services (runner -> host); replies use the same op
  log = 20,
  now_ns = 21,
  emit_evidence = 22,
  read_world = 23,
  read_task = 24,
  read_run = 25,
  model_chat = 26,
  run_finished = 27,
};

struct Header {
  std::uint32_t op = 0;
  std::uint32_t size = 0;  // body bytes
  std::int64_t a = 0;      // status, level, run, time: per op
  std::int64_t b = 0;
};

struct Message {
  Op op = Op::result;
  std::int64_t a = 0;
  std::int64_t b = 0;
  std::string body;
};

// What on_frame's body starts with; the stream name follows it.
struct FrameMeta {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::uint32_t stride = 0;
  std::int32_t pixel_format = 0;
  std::int64_t timestamp_ns = 0;
  std::uint64_t sequence = 0;
  std::uint64_t bytes = 0;  // pixel bytes in the frame memfd, from offset 0
};

// The largest body either side accepts (a world snapshot, a model answer).
inline constexpr std::uint32_t kMaxBody = 256u * 1024u * 1024u;

// Sends one message; false when the peer is gone (never raises SIGPIPE).
bool send(int fd, Op op, std::int64_t a, std::int64_t b, const std::string& body);

enum class ReadResult { ok, closed, timeout, error };

// Reads one message. `deadline` absent: waits as long as it takes. A timeout leaves the
// channel mid-message: the caller must give it up.
ReadResult receive(int fd, Message& out,
                   std::optional<std::chrono::steady_clock::time_point> deadline = std::nullopt);

}  // namespace aura::plugin::wire
