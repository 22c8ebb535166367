// oiio/image_io.h reads: limits checked from the header before decoding (without a
// large allocation), non-regular files refused without blocking, non-finite pixels
// refused naming the file, a file cut short anywhere refused as bad input.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <future>
#include <string>
#include <vector>

#include "../cli/cli_harness.h"
#include "files/input_file.h"
#include "oiio/image_io.h"

namespace fs = std::filesystem;

// Peak resident memory of this process so far, in KiB (getrusage).
// The peak resident size, with the image module (OpenImageIO, loaded on the first image:
// adapters/oiio/src/oiio_backend.h) already in, so that only the read is measured.
long peakKiB() {
  static const bool loaded = [] {
    const unsigned char junk[8] = {};
    try {
      render::readImageFromMemory(junk, sizeof junk, "junk.png");
    } catch (const std::exception&) {
    }
    return true;
  }();
  (void)loaded;
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

namespace {

uint32_t crc32(const unsigned char* p, size_t n) {
  uint32_t c = 0xffffffffu;
  for (size_t k = 0; k < n; ++k) {
    c ^= p[k];
    for (int b = 0; b < 8; ++b) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
  }
  return ~c;
}

void put32(std::string& s, uint32_t v) {
  for (int k = 3; k >= 0; --k) s += char((v >> (8 * k)) & 0xff);
}

// A PNG whose header claims w x h RGB 8-bit, with a few bytes of (bad) image data.
std::string pngClaiming(uint32_t w, uint32_t h) {
  std::string s("\x89PNG\r\n\x1a\n", 8);
  auto chunk = [&](const char* type, const std::string& data) {
    put32(s, uint32_t(data.size()));
    std::string body = std::string(type, 4) + data;
    s += body;
    put32(s, crc32(reinterpret_cast<const unsigned char*>(body.data()), body.size()));
  };
  std::string ihdr;
  put32(ihdr, w);
  put32(ihdr, h);
  ihdr += std::string("\x08\x02\x00\x00\x00", 5);
  chunk("IHDR", ihdr);
  chunk("IDAT", std::string("\x78\x9c\x63\x00\x00\x00\x01\x00\x01", 9));
  chunk("IEND", "");
  return s;
}

void writeBytes(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary) << bytes;
}

// readImage's refusal of `p`, or "" when it read the file.
std::string readFailure(const fs::path& p) {
  try {
    render::readImage(p);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

render::FloatImage small(int w, int h, int c, float v = 0.25f) {
  render::FloatImage im;
  im.width = w;
  im.height = h;
  im.channels = c;
  im.pixels.assign(size_t(w) * h * c, v);
  return im;
}

// Runs f on a thread; a hang fails the test (and ends the process) instead of blocking.
template <class F>
void withinSeconds(int seconds, F f) {
  auto done = std::async(std::launch::async, f);
  if (done.wait_for(std::chrono::seconds(seconds)) != std::future_status::ready) {
    ADD_FAILURE() << "blocked for " << seconds << " s";
    std::fflush(stdout);
    std::_Exit(1);
  }
  done.get();
}

TEST(ImageRead, AnOversizeHeaderIsRefusedBeforeAnyLargeAllocation) {
  const fs::path dir = testing_cli::scratchDir("read-oversize");
  for (const auto& [w, h] : {std::pair{100000u, 100000u}, {40000u, 40000u}, {70000u, 1u}}) {
    const fs::path p = dir / ("claims-" + std::to_string(w) + ".png");
    writeBytes(p, pngClaiming(w, h));
    const long before = peakKiB();
    try {
      render::readImage(p);
      ADD_FAILURE() << p << " was read";
    } catch (const std::runtime_error& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(p.string()), std::string::npos) << msg;
      EXPECT_NE(msg.find("limit"), std::string::npos) << msg;
    }
    EXPECT_LT(peakKiB() - before, 64 * 1024) << p;  // the pixels were never allocated
  }
  // Within the limits the same header is decoded (and found truncated by libpng).
  writeBytes(dir / "claims-small.png", pngClaiming(64, 64));
  try {
    render::readImage(dir / "claims-small.png");
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).find("limit"), std::string::npos) << e.what();
  }
}

TEST(ImageRead, AnExrWithAHugeDataWindowIsRefused) {
  const fs::path dir = testing_cli::scratchDir("read-exr-window");
  render::writeImage(dir / "a.exr", small(8, 8, 3));
  std::string bytes = testing_cli::readFile(dir / "a.exr");
  const std::string key("dataWindow\0box2i\0", 17);
  const size_t at = bytes.find(key);
  ASSERT_NE(at, std::string::npos);
  const size_t box = at + key.size() + 4;  // after the attribute's size
  const int32_t xmax = 199999, ymax = 199999;
  std::memcpy(&bytes[box + 8], &xmax, 4);
  std::memcpy(&bytes[box + 12], &ymax, 4);
  writeBytes(dir / "huge.exr", bytes);
  const long before = peakKiB();
  EXPECT_THROW(render::readImage(dir / "huge.exr"), std::runtime_error);
  EXPECT_LT(peakKiB() - before, 64 * 1024);
}

// libpng would allocate the length a chunk claims (here 1.5 GiB) before reading it.
TEST(ImageRead, APngChunkLongerThanTheFileIsRefused) {
  const fs::path dir = testing_cli::scratchDir("read-png-chunk");
  std::string bytes = pngClaiming(16, 16);
  std::string text;
  put32(text, 0x60000000u);
  text += "tEXtComment";
  bytes.insert(33, text);  // after the IHDR chunk
  writeBytes(dir / "claims.png", bytes);
  const long before = peakKiB();
  try {
    render::readImage(dir / "claims.png");
    ADD_FAILURE() << "read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("chunk 'tEXt' claims 1610612736 bytes"), std::string::npos)
        << e.what();
  }
  EXPECT_LT(peakKiB() - before, 64 * 1024);
}

// OpenEXR would allocate the size an attribute claims (here 2 GiB) before reading it.
TEST(ImageRead, AnExrAttributeLargerThanTheFileIsRefused) {
  const fs::path dir = testing_cli::scratchDir("read-exr-attribute");
  render::FloatImage im = small(8, 8, 1);
  im.attributes["mdfbake:note"] = "an attribute to corrupt";
  render::writeImage(dir / "a.exr", im);
  std::string bytes = testing_cli::readFile(dir / "a.exr");
  const std::string key("mdfbake:note\0string\0", 20);
  const size_t at = bytes.find(key);
  ASSERT_NE(at, std::string::npos);
  const int32_t huge = 0x7ffffff0;
  std::memcpy(&bytes[at + key.size()], &huge, 4);
  writeBytes(dir / "claims.exr", bytes);
  const long before = peakKiB();
  try {
    render::readImage(dir / "claims.exr");
    ADD_FAILURE() << "read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("attribute 'mdfbake:note' claims 2147483632 bytes"),
              std::string::npos)
        << e.what();
  }
  EXPECT_LT(peakKiB() - before, 64 * 1024);
  EXPECT_EQ(render::readImage(dir / "a.exr").attributes.at("mdfbake:note"),
            "an attribute to corrupt");
}

// OpenEXR reads a channel list by its entries, not by its declared size: one byte less
// in the list and its walk reads the next attribute's bytes as names and sizes (fuzzing
// found a file of 829 bytes that made it allocate 1.9 GB for an attribute it misread).
TEST(ImageRead, AnExrAttributeWhoseContentDisagreesWithItsSizeIsRefused) {
  const fs::path dir = testing_cli::scratchDir("read-exr-chlist");
  render::writeImage(dir / "a.exr", small(8, 8, 1));
  const std::string good = testing_cli::readFile(dir / "a.exr");
  const std::string chlist("channels\0chlist\0", 16);
  const size_t at = good.find(chlist);
  ASSERT_NE(at, std::string::npos);
  std::string bytes = good;
  bytes.erase(at + chlist.size() + 4 + 2, 1);  // a byte of the first entry's pixel type
  writeBytes(dir / "short-chlist.exr", bytes);
  bytes = good;
  const std::string box("dataWindow\0box2i\0", 17);
  const size_t b = bytes.find(box);
  ASSERT_NE(b, std::string::npos);
  bytes[b + box.size()] = 15;  // a box2i is 16 bytes
  writeBytes(dir / "short-box.exr", bytes);
  for (const auto& [file, message] :
       {std::pair{"short-chlist.exr", "attribute 'channels' of type chlist declares 19 bytes"},
        std::pair{"short-box.exr",
                  "attribute 'dataWindow' of type box2i declares 15 bytes and holds 16"}}) {
    const std::string got = readFailure(dir / file);
    EXPECT_NE(got.find(message), std::string::npos) << file << ": " << got;
  }
  EXPECT_EQ(render::readImage(dir / "a.exr").width, 8);
}

TEST(ImageRead, LimitsCanBeSetAndChannelsAreCounted) {
  const fs::path dir = testing_cli::scratchDir("read-limits");
  render::writeImage(dir / "a.exr", small(32, 16, 3));
  const render::ReadLimits before = render::readLimits();
  EXPECT_EQ(before.maxPixels, int64_t(16384) * 16384);
  render::ReadLimits tight = before;
  tight.maxPixels = 32 * 16 - 1;
  render::setReadLimits(tight);
  EXPECT_THROW(render::readImage(dir / "a.exr"), std::runtime_error);
  tight.maxPixels = 32 * 16;
  tight.maxChannels = 2;
  render::setReadLimits(tight);
  EXPECT_THROW(render::readImage(dir / "a.exr"), std::runtime_error);
  tight.maxChannels = 3;
  render::setReadLimits(tight);
  EXPECT_EQ(render::readImage(dir / "a.exr").width, 32);
  render::setReadLimits(before);
}

TEST(ImageRead, NonRegularFilesAreRefusedWithoutBlocking) {
  const fs::path dir = testing_cli::scratchDir("read-special");
  ASSERT_EQ(::mkfifo((dir / "fifo.png").c_str(), 0600), 0);
  fs::create_directory(dir / "dir.png");
  for (const fs::path& p :
       {dir / "fifo.png", dir / "dir.png", fs::path("/dev/zero"), fs::path("/dev/null")}) {
    withinSeconds(20, [&] {
      try {
        render::readImage(p);
        ADD_FAILURE() << p << " was read";
      } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
      }
    });
  }
  EXPECT_THROW(render::readImage(dir / "missing.png"), std::runtime_error);
}

TEST(ImageRead, NonFinitePixelsAreRefusedNamingTheFile) {
  const fs::path dir = testing_cli::scratchDir("read-nan");
  for (float bad : {std::nanf(""), INFINITY, -INFINITY}) {
    render::FloatImage im = small(6, 4, 3);
    im.pixels[(2 * 6 + 5) * 3 + 1] = bad;  // pixel (5, 2), channel 1
    render::writeImage(dir / "env.exr", im);
    try {
      render::readImage(dir / "env.exr");
      ADD_FAILURE() << bad << " was read";
    } catch (const std::runtime_error& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("env.exr"), std::string::npos) << msg;
      EXPECT_NE(msg.find("(5, 2) channel 1"), std::string::npos) << msg;
    }
    const render::FloatImage got = render::readImage(dir / "env.exr", {.allowNonFinite = true});
    EXPECT_EQ(std::isnan(got.pixels[(2 * 6 + 5) * 3 + 1]), std::isnan(bad));
  }
}

TEST(ImageRead, TheFormatIsToldByTheBytesNotTheName) {
  const fs::path dir = testing_cli::scratchDir("read-formats");
  const render::FloatImage im = small(8, 4, 3, 0.5f);
  for (const char* name : {"a.png", "a.exr", "a.tif", "a.jpg", "a.hdr"}) {
    render::writeImage(dir / name, im, {render::PixelType::UInt8, "zip"});
    const render::FloatImage got = render::readImage(dir / name);
    EXPECT_EQ(got.width, 8) << name;
    EXPECT_NEAR(got.pixels[5], 0.5f, 0.02f) << name;
    fs::copy_file(dir / name, dir / (std::string(name) + ".misnamed.exr"));
    EXPECT_EQ(render::readImage(dir / (std::string(name) + ".misnamed.exr")).height, 4) << name;
  }
  writeBytes(dir / "text.png", "P3\n1 1\n255\n0 0 0\n");  // a PPM: not a format mdfbake reads
  try {
    render::readImage(dir / "text.png");
    ADD_FAILURE() << "a PPM was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("not a PNG, OpenEXR, TIFF"), std::string::npos)
        << e.what();
  }
  writeBytes(dir / "empty.exr", "");
  EXPECT_THROW(render::readImage(dir / "empty.exr"), std::runtime_error);
}

TEST(ImageRead, FromMemoryDecodesWhatReadImageDecodes) {
  const fs::path dir = testing_cli::scratchDir("read-memory");
  render::FloatImage im = small(5, 3, 1, 0.75f);
  im.channelNames = {"Y"};
  for (const char* name : {"m.exr", "m.png", "m.tif"}) {
    render::writeImage(dir / name, im, {render::PixelType::UInt16, "zip"});
    const std::string bytes = testing_cli::readFile(dir / name);
    const auto a = render::readImage(dir / name);
    const auto b = render::readImageFromMemory(bytes.data(), bytes.size(), name);
    EXPECT_EQ(a.pixels, b.pixels) << name;
    EXPECT_EQ(b.width, 5);
    EXPECT_THROW(render::readImageFromMemory(bytes.data(), bytes.size() / 3, name),
                 std::runtime_error)
        << name;
  }
}

// A smooth, varied image: a truncation that drops data always drops pixels that are not
// zero (a reader that fills the missing part with zeros would read a different image).
render::FloatImage varied(int w, int h, int c) {
  render::FloatImage im = small(w, h, c);
  for (size_t k = 0; k < im.pixels.size(); ++k)
    im.pixels[k] = 0.2f + 0.6f * float((k * 7919) % 997) / 996.0f;
  return im;
}

// A file cut short anywhere (within its header, its strips or tiles, its last bytes) is
// bad input naming the file (InputError: exit 2 in every command), never an image with
// zeros where the data was. The encodings are mdfbake's own and common ones of other tools.
TEST(ImageRead, ATruncatedFileIsAnInputErrorNamingIt) {
  const fs::path dir = testing_cli::scratchDir("read-truncated");
  const render::FloatImage im = varied(67, 45, 3);
  struct Case {
    const char* name;
    render::WriteOptions options;
  };
  const Case cases[] = {
      {"a.png", {render::PixelType::UInt8, "zip"}},  {"b.png", {render::PixelType::UInt16, "zip"}},
      {"a.tif", {render::PixelType::UInt16, "zip"}}, {"b.tif", {render::PixelType::UInt8, "none"}},
      {"c.tif", {render::PixelType::UInt8, "lzw"}},  {"d.tif", {render::PixelType::Float, "none"}},
      {"a.exr", {render::PixelType::Half, "zip"}},   {"b.exr", {render::PixelType::Float, "none"}},
      {"c.exr", {render::PixelType::Half, "piz"}},
  };
  for (const Case& c : cases) {
    render::writeImage(dir / c.name, im, c.options);
    const std::string bytes = testing_cli::readFile(dir / c.name);
    ASSERT_NO_THROW(render::readImage(dir / c.name)) << c.name;
    std::vector<size_t> cuts = {8,
                                16,
                                100,
                                bytes.size() / 4,
                                bytes.size() / 2,
                                bytes.size() * 3 / 4,
                                bytes.size() - 16,
                                bytes.size() - 1};
    for (size_t cut = 0; cut < bytes.size(); cut += 1 + bytes.size() / 40) cuts.push_back(cut);
    for (size_t cut : cuts) {
      const fs::path cutFile = dir / ("cut-" + std::to_string(cut) + "-" + c.name);
      writeBytes(cutFile, bytes.substr(0, cut));
      try {
        render::readImage(cutFile);
        ADD_FAILURE() << c.name << " cut to " << cut << " of " << bytes.size() << " bytes was read";
      } catch (const render::InputError& e) {
        EXPECT_NE(std::string(e.what()).find(cutFile.string()), std::string::npos) << e.what();
      } catch (const std::exception& e) {
        ADD_FAILURE() << c.name << " cut to " << cut << ": not an input error: " << e.what();
      }
      fs::remove(cutFile);
    }
  }
}

}  // namespace
