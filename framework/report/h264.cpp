#include "h264.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/dict.h>
#include <libavutil/error.h>
#include <libavutil/frame.h>
#include <libavutil/log.h>
#include <libswscale/swscale.h>
}

#include <cstring>
#include <opencv2/core.hpp>

namespace il::report {

namespace {

std::string av_error(const char* what, int code) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(code, buf, sizeof buf);
  return std::string(what) + ": " + buf;
}

// x264's preset at OpenCV's constant quality (CRF 23). On the tutorial's 1000-frame 1800x400 video,
// against OpenCV's "medium": x264's CPU time halved and `runner report` took 14.0 s instead of
// 20.8 s, for a file of 2.26 MB instead of 2.18 ("faster": 17.9 s; "superfast": 11.5 s, 4.2 MB).
constexpr const char* kPreset = "veryfast";
constexpr const char* kCrf = "23";

}  // namespace

struct H264Writer::Impl {
  AVFormatContext* fmt = nullptr;
  AVCodecContext* enc = nullptr;
  AVStream* stream = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* pkt = nullptr;
  SwsContext* sws = nullptr;
  int w = 0, h = 0;
  int64_t pts = 0;
  bool header_written = false;

  ~Impl() {
    sws_freeContext(sws);
    av_packet_free(&pkt);
    av_frame_free(&frame);
    avcodec_free_context(&enc);
    if (fmt) {
      if (fmt->pb) avio_closep(&fmt->pb);
      avformat_free_context(fmt);
    }
  }

  // Sends a frame (nullptr: the end) and writes every packet the encoder has ready.
  std::string send(const AVFrame* f) {
    int r = avcodec_send_frame(enc, f);
    if (r < 0) return av_error("encoding a frame", r);
    for (;;) {
      r = avcodec_receive_packet(enc, pkt);
      if (r == AVERROR(EAGAIN) || r == AVERROR_EOF) return "";
      if (r < 0) return av_error("encoding a frame", r);
      if (pkt->duration == 0) pkt->duration = 1;  // one frame: else the file's last frame lasts 0 s and is dropped
      av_packet_rescale_ts(pkt, enc->time_base, stream->time_base);
      pkt->stream_index = stream->index;
      r = av_interleaved_write_frame(fmt, pkt);  // takes the packet's data
      if (r < 0) return av_error("writing a frame", r);
    }
  }
};

H264Writer::H264Writer() : impl_(std::make_unique<Impl>()) {}
H264Writer::~H264Writer() = default;

std::string H264Writer::open(const std::filesystem::path& mp4, int w, int h, int fps, bool& no_encoder) {
  no_encoder = false;
  Impl& m = *impl_;
  // x264 prints its settings and statistics at the info level: not for the run's log.
  if (av_log_get_level() > AV_LOG_ERROR) av_log_set_level(AV_LOG_ERROR);
  const AVCodec* codec = avcodec_find_encoder(AV_CODEC_ID_H264);
  if (!codec) {
    no_encoder = true;
    return "libavcodec has no H.264 encoder (built without libx264 or openh264)";
  }
  const std::string file = mp4.string();
  int r = avformat_alloc_output_context2(&m.fmt, nullptr, "mp4", file.c_str());
  if (r < 0 || !m.fmt) return av_error("cannot set up an MP4 file", r);
  m.stream = avformat_new_stream(m.fmt, nullptr);
  m.enc = avcodec_alloc_context3(codec);
  m.frame = av_frame_alloc();
  m.pkt = av_packet_alloc();
  if (!m.stream || !m.enc || !m.frame || !m.pkt) return "out of memory setting up the H.264 encoder";
  m.w = w, m.h = h;
  m.enc->width = w;
  m.enc->height = h;
  m.enc->time_base = AVRational{1, fps};
  m.enc->framerate = AVRational{fps, 1};
  m.enc->pix_fmt = AV_PIX_FMT_YUV420P;
  if (m.fmt->oformat->flags & AVFMT_GLOBALHEADER) m.enc->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  AVDictionary* opts = nullptr;
  if (std::strcmp(codec->name, "libx264") == 0) {  // other H.264 encoders keep their defaults
    av_dict_set(&opts, "preset", kPreset, 0);
    av_dict_set(&opts, "crf", kCrf, 0);
  }
  r = avcodec_open2(m.enc, codec, &opts);
  av_dict_free(&opts);
  if (r < 0) return av_error((std::string("cannot open the H.264 encoder ") + codec->name).c_str(), r);
  r = avcodec_parameters_from_context(m.stream->codecpar, m.enc);
  if (r < 0) return av_error("cannot describe the video stream", r);
  m.stream->time_base = m.enc->time_base;
  r = avio_open(&m.fmt->pb, file.c_str(), AVIO_FLAG_WRITE);
  if (r < 0) return av_error(("cannot write " + file).c_str(), r);
  AVDictionary* mux = nullptr;
  av_dict_set(&mux, "movflags", "+faststart", 0);  // moov before the media data: browsers start at once
  r = avformat_write_header(m.fmt, &mux);
  av_dict_free(&mux);
  if (r < 0) return av_error(("cannot write the header of " + file).c_str(), r);
  m.header_written = true;
  m.frame->format = AV_PIX_FMT_YUV420P;
  m.frame->width = w;
  m.frame->height = h;
  r = av_frame_get_buffer(m.frame, 0);
  if (r < 0) return av_error("cannot allocate a frame", r);
  // BGR -> YUV 4:2:0 as OpenCV's writer converts (swscale, bicubic).
  m.sws = sws_getContext(w, h, AV_PIX_FMT_BGR24, w, h, AV_PIX_FMT_YUV420P, SWS_BICUBIC, nullptr, nullptr, nullptr);
  if (!m.sws) return "cannot set up the BGR to YUV conversion";
  return "";
}

std::string H264Writer::write(const cv::Mat& bgr) {
  Impl& m = *impl_;
  if (!m.header_written) return "the H.264 writer is not open";
  if (bgr.type() != CV_8UC3 || bgr.cols != m.w || bgr.rows != m.h) return "a frame of another size or type";
  int r = av_frame_make_writable(m.frame);  // the encoder may still hold the previous one
  if (r < 0) return av_error("cannot reuse the frame", r);
  const uint8_t* src[1] = {bgr.data};
  const int stride[1] = {static_cast<int>(bgr.step[0])};
  sws_scale(m.sws, src, stride, 0, m.h, m.frame->data, m.frame->linesize);
  m.frame->pts = m.pts++;
  return m.send(m.frame);
}

std::string H264Writer::close() {
  Impl& m = *impl_;
  if (!m.header_written) return "the H.264 writer is not open";
  std::string e = m.send(nullptr);
  if (!e.empty()) return e;
  const int r = av_write_trailer(m.fmt);
  m.header_written = false;
  if (r < 0) return av_error("cannot finish the MP4 file", r);
  if (m.fmt->pb) {
    const int c = avio_closep(&m.fmt->pb);
    if (c < 0) return av_error("cannot close the MP4 file", c);
  }
  return "";
}

}  // namespace il::report
