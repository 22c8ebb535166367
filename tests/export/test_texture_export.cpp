// Tiled, mip-mapped OpenEXR (oiio/mipmapped_exr.h) read back with OpenImageIO:
// every level, its size and tiles, its pixels within half precision, unit normals; and
// the KTX2 and EXR writers under a full disk at every write point, the earlier file kept.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>

#include "export_test_support.h"
#include "files/atomic_file.h"
#include "texture/ktx2.h"
#include "texture/texture_export.h"

namespace {

namespace fs = std::filesystem;

TEST(MipmappedExr, EveryLevelReadsBack) {
  const auto levels = scratch::surfaceMips(export_test::brushedMap(128));
  const fs::path dir = fs::temp_directory_path() / ("mdf_exr_test_" + std::to_string(::getpid()));
  const fs::path file = dir / "normal.exr";
  render::ExrOptions o;
  o.channelNames = {"N.x", "N.y", "N.z"};
  o.attributes = {{"mdfbake:params", "seed=7"}};
  render::writeMipmappedExr(file, export_test::normalViews(levels), o);

  auto in = OIIO::ImageInput::open(file.string());
  ASSERT_TRUE(in) << OIIO::geterror();
  int count = 0;
  while (in->seek_subimage(0, count)) {
    const OIIO::ImageSpec& s = in->spec();
    ASSERT_LT(size_t(count), levels.size());
    const scratch::SurfaceMap& m = levels[size_t(count)];
    EXPECT_EQ(s.width, m.width) << count;
    EXPECT_EQ(s.height, m.height) << count;
    EXPECT_EQ(s.tile_width, 64) << count;
    EXPECT_EQ(s.format, OIIO::TypeDesc::HALF) << count;
    EXPECT_EQ(s.channelnames[0], "N.x");
    if (count == 0) {
      EXPECT_EQ(s.get_string_attribute("mdfbake:params"), "seed=7");
      EXPECT_EQ(s.get_string_attribute("wrapmodes"), "periodic,periodic");
      EXPECT_EQ(s.get_string_attribute("compression"), "zip");
    }
    std::vector<float> px(size_t(s.width) * size_t(s.height) * 3);
    ASSERT_TRUE(in->read_image(0, count, 0, 3, OIIO::TypeDesc::FLOAT, px.data())) << in->geterror();
    double worst = 0, worstUnit = 0;
    for (size_t t = 0; t < px.size() / 3; ++t) {
      double l2 = 0;
      for (size_t k = 0; k < 3; ++k) {
        worst = std::max(worst, double(std::abs(px[3 * t + k] - m.normal[3 * t + k])));
        l2 += double(px[3 * t + k]) * px[3 * t + k];
      }
      worstUnit = std::max(worstUnit, std::abs(std::sqrt(l2) - 1));
    }
    EXPECT_LT(worst, 5e-4) << count;        // half: 2^-11 relative
    EXPECT_LT(worstUnit, 1.5e-3) << count;  // three channels' rounding
    ++count;
  }
  EXPECT_EQ(size_t(count), levels.size());
  in->close();
  fs::remove_all(dir);
}

TEST(MipmappedExr, RefusesAChainThatDoesNotHalve) {
  std::vector<float> a(8 * 8 * 3, 0.0f), b(3 * 3 * 3, 0.0f);
  EXPECT_THROW(render::writeMipmappedExr(fs::temp_directory_path() / "mdf_never.exr",
                                         {{8, 8, 3, a.data()}, {3, 3, 3, b.data()}}),
               std::invalid_argument);
  EXPECT_FALSE(fs::exists(fs::temp_directory_path() / "mdf_never.exr"));
}

}  // namespace

namespace {

TEST(ExportWrites, AFullDiskAtAnyWritePointLeavesNoFile) {
  // Every write point of the file layer (render/atomic_file.h) failed in turn: each
  // writer throws naming the file, and neither the file nor a temporary is left.
  const auto levels = scratch::surfaceMips(export_test::brushedMap(64));
  const render::MipChainView views = export_test::normalViews(levels);
  const fs::path dir =
      fs::temp_directory_path() / ("mdf_export_fault_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  struct Writer {
    const char* name;
    std::function<void(const fs::path&)> write;
  };
  const Writer writers[] = {
      {"ktx2",
       [&](const fs::path& p) {
         render::ktx2::write(p, render::normalTexture(views, render::NormalEncoding::Bc5));
       }},
      {"exr", [&](const fs::path& p) { render::writeMipmappedExr(p, views); }},
  };
  for (const Writer& w : writers) {
    const fs::path file = dir / (std::string("out.") + w.name);
    render::setWriteFaultForTesting(0);
    w.write(file);
    const long points = render::writePointsForTesting();
    fs::remove(file);
    ASSERT_GT(points, 2) << w.name;
    for (long nth = 1; nth <= points; ++nth) {
      render::setWriteFaultForTesting(nth);
      try {
        w.write(file);
        render::setWriteFaultForTesting(0);
        // The last points (the directory's fsync after the rename) may only be reported.
        if (fs::exists(file)) {
          fs::remove(file);
          continue;
        }
        ADD_FAILURE() << w.name << ": write point " << nth << " failed silently";
      } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find(file.filename().string()), std::string::npos)
            << e.what();
      }
      render::setWriteFaultForTesting(0);
      EXPECT_FALSE(fs::exists(file)) << w.name << " point " << nth;
      size_t left = 0;
      for (const auto& entry : fs::directory_iterator(dir)) left += entry.path() != file;
      EXPECT_EQ(left, 0u) << w.name << ": a temporary was left at point " << nth;
    }
  }
  render::setWriteFaultForTesting(0);
  fs::remove_all(dir);
}

}  // namespace

namespace {

std::string bytesOf(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Ends the test program when `seconds` pass before the guard is destroyed: a writer that
// deadlocks cannot be joined, and a failing test beats ctest's timeout.
class Watchdog {
 public:
  Watchdog(std::string what, int seconds)
      : thread_([this, what = std::move(what), seconds] {
          std::unique_lock lock(mutex_);
          if (!done_.wait_for(lock, std::chrono::seconds(seconds), [this] { return stop_; })) {
            std::fprintf(stderr, "%s: no answer after %d s (a hang)\n", what.c_str(), seconds);
            std::_Exit(1);
          }
        }) {}
  ~Watchdog() {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    done_.notify_all();
    thread_.join();
  }

 private:
  std::mutex mutex_;
  std::condition_variable done_;
  bool stop_ = false;
  std::thread thread_;
};

// Several rows of tiles a level (128² in 64² tiles, and in 32² ones), so that OpenEXR writes a
// level in several calls and a failed one could be followed by the next. Every write point of one
// write (render/atomic_file.h) failed in turn as a full disk: each throws the OS error
// naming the file, at once; the earlier file stays byte for byte and no temporary is left.
TEST(ExportWrites, AFullDiskAtEveryWritePointKeepsTheEarlierFile) {
  const auto oldLevels = scratch::surfaceMips(export_test::brushedMap(128, 7));
  const auto newLevels = scratch::surfaceMips(export_test::brushedMap(128, 8));
  const fs::path dir =
      fs::temp_directory_path() / ("mdf_export_keep_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  struct Writer {
    const char* name;
    std::function<void(const fs::path&, const render::MipChainView&)> write;
  };
  const Writer writers[] = {
      {"ktx2",
       [](const fs::path& p, const render::MipChainView& v) {
         render::ktx2::write(p, render::normalTexture(v, render::NormalEncoding::Bc5));
       }},
      {"exr",
       [](const fs::path& p, const render::MipChainView& v) { render::writeMipmappedExr(p, v); }},
      {"float.exr",
       [](const fs::path& p, const render::MipChainView& v) {
         render::ExrOptions o;
         o.half = false;
         o.tileSize = 32;
         render::writeMipmappedExr(p, v, o);
       }},
  };
  for (const Writer& w : writers) {
    const fs::path file = dir / (std::string("n.") + w.name);
    w.write(file, export_test::normalViews(oldLevels));
    const std::string before = bytesOf(file);
    ASSERT_FALSE(before.empty()) << w.name;

    render::setWriteFaultForTesting(0);
    {
      const fs::path other = dir / (std::string("count.") + w.name);
      w.write(other, export_test::normalViews(newLevels));
      EXPECT_NE(bytesOf(other), before) << w.name << ": the two versions are the same";
      fs::remove(other);
    }
    const long points = render::writePointsForTesting();
    ASSERT_GE(points, 4) << w.name;  // the bytes, fsync, close, rename
    for (long nth = 1; nth <= points; ++nth) {
      std::string error;
      render::setWriteFaultForTesting(nth, ENOSPC);
      try {
        Watchdog guard(std::string(w.name) + " write point " + std::to_string(nth), 60);
        w.write(file, export_test::normalViews(newLevels));
      } catch (const std::runtime_error& e) {
        error = e.what();
      }
      render::setWriteFaultForTesting(0);
      const std::string at = std::string(w.name) + ": write point " + std::to_string(nth) + " of " +
                             std::to_string(points);
      EXPECT_NE(error.find("cannot write " + file.string()), std::string::npos)
          << at << ": " << error;
      EXPECT_NE(error.find(std::strerror(ENOSPC)), std::string::npos) << at << ": " << error;
      EXPECT_EQ(bytesOf(file), before) << at << ": the earlier file changed";
      std::vector<std::string> left;
      for (const auto& entry : fs::directory_iterator(dir))
        if (entry.path() != file) left.push_back(entry.path().filename().string());
      EXPECT_TRUE(left.empty()) << at << ": left " << left.front();
      if (::testing::Test::HasFailure()) break;  // one point's report is enough
    }
    fs::remove(file);
  }
  render::setWriteFaultForTesting(0);
  fs::remove_all(dir);
}

}  // namespace
