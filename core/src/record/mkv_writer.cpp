#include "mkv_writer.hpp"

#include "libav_text.hpp"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/imgutils.h>
}

#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace aura::record {

struct MkvWriter::State {
  std::filesystem::path file;
  AVFormatContext* format = nullptr;
  AVCodecContext* codec = nullptr;
  AVStream* stream = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* packet = nullptr;
  std::int64_t next_pts = 0;
  cv::Mat yuv;

  void check(int code, const std::string& what) const {
    if (code < 0) throw std::runtime_error(file.string() + ": " + what + ": " + av_text(code));
  }

  // Sends `f` (nullptr: the end) and writes every packet the encoder has ready.
  void encode(const AVFrame* f) {
    check(avcodec_send_frame(codec, f), "encoding a frame");
    while (true) {
      const int e = avcodec_receive_packet(codec, packet);
      if (e == AVERROR(EAGAIN) || e == AVERROR_EOF) return;
      check(e, "encoding a frame");
      av_packet_rescale_ts(packet, codec->time_base, stream->time_base);
      packet->stream_index = stream->index;
      check(av_interleaved_write_frame(format, packet), "writing a frame");
    }
  }

  ~State() {
    av_packet_free(&packet);
    av_frame_free(&frame);
    avcodec_free_context(&codec);
    if (format) {
      if (format->pb) avio_closep(&format->pb);
      avformat_free_context(format);
    }
  }
};

MkvWriter::MkvWriter() = default;
MkvWriter::~MkvWriter() {
  try {
    close();
  } catch (...) {  // the file stays as far as it was written
  }
}

bool MkvWriter::is_open() const { return state_ != nullptr; }
cv::Size MkvWriter::size() const { return state_ ? cv::Size(state_->codec->width, state_->codec->height) : cv::Size(); }

void MkvWriter::open(const std::filesystem::path& file, cv::Size size, double fps) {
  auto s = std::make_unique<State>();
  s->file = file;
  const int width = size.width & ~1, height = size.height & ~1;
  if (width < 2 || height < 2) throw std::runtime_error(file.string() + ": a frame of " + std::to_string(size.width) + "x" +
                                                         std::to_string(size.height) + " is too small to encode");
  s->check(avformat_alloc_output_context2(&s->format, nullptr, "matroska", file.c_str()), "the Matroska muxer");
  const AVCodec* mpeg4 = avcodec_find_encoder(AV_CODEC_ID_MPEG4);
  if (!mpeg4) throw std::runtime_error(file.string() + ": this FFmpeg has no MPEG-4 encoder");
  s->codec = avcodec_alloc_context3(mpeg4);
  s->stream = avformat_new_stream(s->format, nullptr);
  s->frame = av_frame_alloc();
  s->packet = av_packet_alloc();
  if (!s->codec || !s->stream || !s->frame || !s->packet) throw std::runtime_error(file.string() + ": out of memory");
  const AVRational rate = av_d2q(fps, 1'000'000);
  s->codec->width = width;
  s->codec->height = height;
  s->codec->pix_fmt = AV_PIX_FMT_YUV420P;
  s->codec->time_base = av_inv_q(rate);
  s->codec->framerate = rate;
  s->codec->gop_size = std::max(1, static_cast<int>(fps + 0.5));  // a key frame every second
  s->codec->max_b_frames = 0;                                    // packets in frame order, written at once
  s->codec->flags |= AV_CODEC_FLAG_QSCALE;
  s->codec->global_quality = FF_QP2LAMBDA * 3;  // constant quality, about what OpenCV's mp4v writer gives
  if (s->format->oformat->flags & AVFMT_GLOBALHEADER) s->codec->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  s->check(avcodec_open2(s->codec, mpeg4, nullptr), "opening the MPEG-4 encoder");
  s->check(avcodec_parameters_from_context(s->stream->codecpar, s->codec), "the stream's parameters");
  s->stream->time_base = s->codec->time_base;
  s->stream->avg_frame_rate = rate;
  s->check(avio_open(&s->format->pb, file.c_str(), AVIO_FLAG_WRITE), "creating the file");
  s->format->flags |= AVFMT_FLAG_FLUSH_PACKETS;  // each packet reaches the kernel as it is written
  AVDictionary* options = nullptr;
  av_dict_set(&options, "cluster_time_limit", "1000", 0);  // ms: a cluster reaches the file every second
  const int header = avformat_write_header(s->format, &options);
  av_dict_free(&options);
  s->check(header, "writing the Matroska header");
  s->frame->format = AV_PIX_FMT_YUV420P;
  s->frame->width = width;
  s->frame->height = height;
  s->check(av_frame_get_buffer(s->frame, 0), "a frame buffer");
  state_ = std::move(s);
}

void MkvWriter::write(const cv::Mat& bgr) {
  State& s = *state_;
  cv::cvtColor(bgr, s.yuv, cv::COLOR_BGR2YUV_I420);  // one plane: Y (h rows), U and V (h/4 rows each)
  s.check(av_frame_make_writable(s.frame), "a frame buffer");
  const int w = s.codec->width, h = s.codec->height;
  const std::uint8_t* y = s.yuv.ptr<std::uint8_t>(0);
  const std::uint8_t* u = y + static_cast<std::size_t>(w) * h;
  const std::uint8_t* v = u + static_cast<std::size_t>(w / 2) * (h / 2);
  av_image_copy_plane(s.frame->data[0], s.frame->linesize[0], y, w, w, h);
  av_image_copy_plane(s.frame->data[1], s.frame->linesize[1], u, w / 2, w / 2, h / 2);
  av_image_copy_plane(s.frame->data[2], s.frame->linesize[2], v, w / 2, w / 2, h / 2);
  s.frame->pts = s.next_pts++;
  s.encode(s.frame);
}

void MkvWriter::close() {
  if (!state_) return;
  std::unique_ptr<State> s = std::move(state_);
  s->encode(nullptr);
  s->check(av_write_trailer(s->format), "writing the file's end");
}

}  // namespace aura::record
