// Internal to the report library: the two things the video needs from an MP4 (ISO BMFF) file
// that OpenCV's VideoWriter cannot give: which codec really went into it, and "faststart".
#pragma once
#include <filesystem>
#include <string>

namespace il::report {

// The sample entry type of the file's first video track (moov/trak/mdia with handler "vide",
// then minf/stbl/stsd): "avc1" for H.264, "mp4v" for MPEG-4 Part 2; "" when the file has no video
// track. Throws il::Error naming the file when its boxes are malformed.
std::string mp4_video_codec(const std::filesystem::path& mp4);

// Moves the moov box in front of the media data (as `ffmpeg -movflags +faststart` does), so that a
// browser can start playing before it has the whole file, and shifts the chunk offsets
// (stco/co64) by moov's size. Returns false, leaving the file as it was, when moov already comes
// first or a shifted 32-bit offset would overflow. Throws il::Error naming the file when its boxes
// are malformed.
bool mp4_faststart(const std::filesystem::path& mp4);

}  // namespace il::report
