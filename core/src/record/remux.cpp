#include "remux.hpp"

#include "libav_text.hpp"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/mathematics.h>
}

#include <memory>
#include <vector>

namespace aura::record {

namespace {

struct InputCloser {
  void operator()(AVFormatContext* c) const { avformat_close_input(&c); }
};
struct OutputCloser {
  void operator()(AVFormatContext* c) const {
    if (c->pb) avio_closep(&c->pb);
    avformat_free_context(c);
  }
};
struct PacketFree {
  void operator()(AVPacket* p) const { av_packet_free(&p); }
};

}  // namespace

std::optional<std::string> remux_to_mp4(const std::filesystem::path& mkv, const std::filesystem::path& mp4, double fps) {
  AVFormatContext* raw_in = nullptr;
  if (int e = avformat_open_input(&raw_in, mkv.c_str(), nullptr, nullptr); e < 0) return "cannot open " + mkv.string() + ": " + av_text(e);
  std::unique_ptr<AVFormatContext, InputCloser> in(raw_in);
  if (int e = avformat_find_stream_info(in.get(), nullptr); e < 0) return mkv.string() + ": " + av_text(e);
  AVFormatContext* raw_out = nullptr;
  if (int e = avformat_alloc_output_context2(&raw_out, nullptr, "mp4", mp4.c_str()); e < 0 || !raw_out)
    return "cannot write MP4: " + av_text(e);
  std::unique_ptr<AVFormatContext, OutputCloser> out(raw_out);
  const AVRational frame_base = av_inv_q(av_d2q(fps, 1'000'000));  // frame k at k / fps
  std::vector<int> map(in->nb_streams, -1);
  for (unsigned i = 0; i < in->nb_streams; ++i) {
    const AVStream* from = in->streams[i];
    if (from->codecpar->codec_type != AVMEDIA_TYPE_VIDEO) continue;
    AVStream* to = avformat_new_stream(out.get(), nullptr);
    if (!to) return "cannot add a stream to " + mp4.string();
    if (int e = avcodec_parameters_copy(to->codecpar, from->codecpar); e < 0) return av_text(e);
    to->codecpar->codec_tag = 0;  // the MP4 muxer's own tag for the codec
    to->time_base = frame_base;
    to->avg_frame_rate = to->r_frame_rate = av_inv_q(frame_base);
    map[i] = to->index;
  }
  if (out->nb_streams == 0) return mkv.string() + ": no video stream";
  if (int e = avio_open(&out->pb, mp4.c_str(), AVIO_FLAG_WRITE); e < 0) return "cannot create " + mp4.string() + ": " + av_text(e);
  if (int e = avformat_write_header(out.get(), nullptr); e < 0) return mp4.string() + ": " + av_text(e);
  std::unique_ptr<AVPacket, PacketFree> packet(av_packet_alloc());
  while (true) {
    const int e = av_read_frame(in.get(), packet.get());
    if (e == AVERROR_EOF) break;
    if (e < 0) return mkv.string() + ": " + av_text(e);
    const int index = packet->stream_index >= 0 && static_cast<unsigned>(packet->stream_index) < map.size() ? map[packet->stream_index] : -1;
    if (index < 0) {
      av_packet_unref(packet.get());
      continue;
    }
    const AVRational from = in->streams[packet->stream_index]->time_base, to = out->streams[index]->time_base;
    const auto rounding = static_cast<AVRounding>(AV_ROUND_NEAR_INF | AV_ROUND_PASS_MINMAX);
    packet->pts = av_rescale_q_rnd(packet->pts, from, to, rounding);
    packet->dts = av_rescale_q_rnd(packet->dts, from, to, rounding);
    packet->duration = av_rescale_q(packet->duration, from, to);
    packet->pos = -1;
    packet->stream_index = index;
    if (int w = av_interleaved_write_frame(out.get(), packet.get()); w < 0) return mp4.string() + ": " + av_text(w);
  }
  if (int e = av_write_trailer(out.get()); e < 0) return mp4.string() + ": " + av_text(e);
  return std::nullopt;
}

}  // namespace aura::record
