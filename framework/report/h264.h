// Internal to the report library: the video's H.264 encoder, libavcodec's H.264 encoder (libx264 in
// Debian) driven directly. OpenCV's VideoWriter opens it with the encoder's defaults (x264's
// "medium" preset, whose trellis quantisation was a third of the report's CPU time) and passes no
// options through (OPENCV_FFMPEG_WRITER_OPTIONS reaches only hardware encoders in OpenCV 4.6).
#pragma once
#include <filesystem>
#include <memory>
#include <string>

namespace cv {
class Mat;
}

namespace il::report {

class H264Writer {
 public:
  H264Writer();
  ~H264Writer();
  H264Writer(const H264Writer&) = delete;
  H264Writer& operator=(const H264Writer&) = delete;

  // Opens `mp4` for w x h BGR frames (even sizes) at `fps`, moov first (faststart). Returns "" on
  // success, else why not; `no_encoder` is then set when libavcodec has no H.264 encoder at all.
  std::string open(const std::filesystem::path& mp4, int w, int h, int fps, bool& no_encoder);
  // One 8-bit BGR frame of the opened size; "" or the error.
  std::string write(const cv::Mat& bgr);
  // Flushes the encoder and writes the index; "" or the error. The destructor closes without it.
  std::string close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace il::report
