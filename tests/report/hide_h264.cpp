// LD_PRELOAD shim for the fallback test of the report's video: FFmpeg's encoder lookup answers
// "none" for H.264 (AV_CODEC_ID_H264 = 27), as on a libavcodec built without libx264 or openh264;
// every other codec is looked up as usual. (No FFmpeg headers: only the C symbol is replaced.)
#include <dlfcn.h>

extern "C" const void* avcodec_find_encoder(int id) {
  using Find = const void* (*)(int);
  static Find real = reinterpret_cast<Find>(dlsym(RTLD_NEXT, "avcodec_find_encoder"));
  return id == 27 || !real ? nullptr : real(id);
}
