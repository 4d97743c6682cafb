#include "aura/host/console.hpp"

#include <csignal>
#include <cstdio>
#include <string>

namespace aura::host {

namespace {

runtime::StopRequest g_signal_stop;

extern "C" void request_stop_on_signal(int signal) { g_signal_stop.request(signal); }

void print_decision(double t, std::string_view type, std::string_view skill, std::string_view trace) {
  std::printf("[t=%7.2f] %-14.*s %-28.*s %.*s\n", t, static_cast<int>(type.size()), type.data(),
              static_cast<int>(skill.size()), skill.data(), static_cast<int>(trace.size()), trace.data());
  std::fflush(stdout);
}

void print_progress(const runtime::RunProgress& p) {
  std::string length;
  if (p.duration_s) length = " / " + std::to_string(static_cast<int>(*p.duration_s));
  std::fprintf(stderr, "[aura] t=%.1f%s s  cycle %llu  decisions %llu  skills %zu\n", p.t, length.c_str(),
               static_cast<unsigned long long>(p.cycle), static_cast<unsigned long long>(p.decisions), p.skills);
}

}  // namespace

runtime::RunConsole console_writers() { return runtime::RunConsole{print_decision, print_progress}; }

runtime::StopRequest& signal_stop() { return g_signal_stop; }

void install_signal_handlers() {
  std::signal(SIGINT, request_stop_on_signal);
  std::signal(SIGTERM, request_stop_on_signal);
  std::signal(SIGPIPE, SIG_IGN);
}

}  // namespace aura::host
