// Reading a streamed answer, fed as the network would deliver it, in pieces of 1 KiB: the
// server-sent events alone (SseParser), and parsed and assembled (+ StreamAssembler, which
// parses each chunk's JSON).
#include <benchmark/benchmark.h>

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "aura/model/chat_stream.hpp"

namespace {

// An event stream like an OpenAI-compatible server sends: `deltas` chunks of a few
// characters (about one token each), a finish chunk, a usage chunk and [DONE].
std::string event_stream(int deltas) {
  std::string text;
  const auto event = [&](const nlohmann::json& chunk) { text += "data: " + chunk.dump() + "\n\n"; };
  const nlohmann::json head = {{"id", "chatcmpl-1"}, {"object", "chat.completion.chunk"}, {"created", 1700000000},
                               {"model", "qwen2-audio-7b"}};
  for (int i = 0; i < deltas; ++i) {
    nlohmann::json chunk = head;
    chunk["choices"] = {{{"index", 0}, {"delta", {{"content", i % 2 ? " roll" : " the"}}}, {"finish_reason", nullptr}}};
    event(chunk);
  }
  nlohmann::json finish = head;
  finish["choices"] = {{{"index", 0}, {"delta", nlohmann::json::object()}, {"finish_reason", "stop"}}};
  event(finish);
  nlohmann::json usage = head;
  usage["choices"] = nlohmann::json::array();
  usage["usage"] = {{"prompt_tokens", 120}, {"completion_tokens", deltas}, {"total_tokens", 120 + deltas}};
  event(usage);
  text += "data: [DONE]\n\n";
  return text;
}

void BM_SseEventsOnly(benchmark::State& state) {
  const std::string text = event_stream(static_cast<int>(state.range(0)));
  const std::string_view view(text);
  for (auto _ : state) {
    aura::model::SseParser parser;
    std::size_t bytes = 0;
    for (std::size_t at = 0; at < view.size(); at += 1024)
      parser.feed(view.substr(at, 1024), [&](std::string_view data) { bytes += data.size(); });
    benchmark::DoNotOptimize(bytes);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(text.size()));
}
BENCHMARK(BM_SseEventsOnly)->Arg(1024)->Unit(benchmark::kMicrosecond);

void BM_ParseEventStream(benchmark::State& state) {
  const std::string text = event_stream(static_cast<int>(state.range(0)));
  const std::string_view view(text);
  for (auto _ : state) {
    aura::model::SseParser parser;
    aura::model::StreamAssembler assembler;
    std::size_t delivered = 0;
    for (std::size_t at = 0; at < view.size(); at += 1024)
      parser.feed(view.substr(at, 1024), [&](std::string_view data) { delivered += assembler.add(data) ? 1 : 0; });
    benchmark::DoNotOptimize(assembler.response());
    benchmark::DoNotOptimize(delivered);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(text.size()));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * state.range(0));  // deltas
}
BENCHMARK(BM_ParseEventStream)->Arg(64)->Arg(1024)->Unit(benchmark::kMicrosecond);

}  // namespace
