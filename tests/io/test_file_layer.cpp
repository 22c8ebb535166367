// files/atomic_file.h and the image writers on it: a fault injected at every write
// point leaves the earlier file byte-identical and no temporary; special files are
// refused; an OutputSet goes into place whole or not at all; a real full tmpfs; paths that
// are not UTF-8.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "../cli/cli_harness.h"
#include "files/atomic_file.h"
#include "oiio/image_io.h"
#include "oiio/image_stream.h"

namespace fs = std::filesystem;

namespace {

render::FloatImage gradient(int w, int h, int c, float scale) {
  render::FloatImage im;
  im.width = w;
  im.height = h;
  im.channels = c;
  im.pixels.resize(size_t(w) * h * c);
  for (size_t k = 0; k < im.pixels.size(); ++k)
    im.pixels[k] = scale * float((k * 7919) % 1000) / 999.0f;
  return im;
}

// Names and sizes, for failure messages (the bytes themselves would flood them).
std::string summary(const std::map<std::string, std::string>& files) {
  std::string s;
  for (const auto& [name, bytes] : files) s += name + " (" + std::to_string(bytes.size()) + " B) ";
  return s;
}

std::map<std::string, std::string> contents(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    out[e.path().filename().string()] = testing_cli::readFile(e.path());
  return out;
}

struct Writer {
  const char* name;
  std::vector<std::string> files;  // what it writes, in dir
  std::function<void(const fs::path& dir, float scale)> write;
};

void writeRows(const fs::path& path, const render::FloatImage& im, render::PixelType type) {
  render::ImageRowWriter w(path, {im.width, im.height, im.channels, {}, {}}, {type, "zip"});
  for (int y = 0; y < im.height; y += 16) {
    const int rows = std::min(16, im.height - y);
    const auto* p = im.pixels.data() + size_t(y) * im.width * im.channels;
    w.write(y, rows, std::vector<float>(p, p + size_t(rows) * im.width * im.channels));
  }
  w.finish();
}

const std::vector<Writer>& writers() {
  static const std::vector<Writer> all = {
      {"text",
       {"a.txt"},
       [](const fs::path& d, float s) {
         render::writeTextAtomically(d / "a.txt", std::to_string(s) + std::string(9000, 'x'));
       }},
      {"png",
       {"a.png"},
       [](const fs::path& d, float s) {
         render::writeImage(d / "a.png", gradient(96, 64, 3, s), {render::PixelType::UInt8, "zip"});
       }},
      {"exr",
       {"a.exr"},
       [](const fs::path& d, float s) { render::writeImage(d / "a.exr", gradient(96, 64, 3, s)); }},
      {"tif",
       {"a.tif"},
       [](const fs::path& d, float s) {
         render::writeImage(d / "a.tif", gradient(96, 64, 1, s),
                            {render::PixelType::UInt16, "zip"});
       }},
      {"rows-png",
       {"r.png"},
       [](const fs::path& d, float s) {
         writeRows(d / "r.png", gradient(200, 150, 3, s), render::PixelType::UInt16);
       }},
      {"rows-exr",
       {"r.exr"},
       [](const fs::path& d, float s) {
         writeRows(d / "r.exr", gradient(200, 150, 1, s), render::PixelType::Half);
       }},
      {"set",
       {"m.exr", "n.png", "manifest.json"},
       [](const fs::path& d, float s) {
         render::OutputSet set;
         render::writeImage(set, d / "m.exr", gradient(64, 64, 1, s));
         render::ImageRowWriter w(d / "n.png", {64, 64, 3, {}, {}},
                                  {render::PixelType::UInt8, "zip"});
         const auto im = gradient(64, 64, 3, s);
         w.write(0, 64, im.pixels);
         w.finish(set);
         set.addText(d / "manifest.json", "{\"scale\":" + std::to_string(s) + "}\n");
         set.commit();
       }},
  };
  return all;
}

// The fault at write point 1, 2, 3, ... until a write passes every point: each failed
// write throws naming its file and strerror(ENOSPC), and the directory is as before.
TEST(FileLayer, AFullDiskAtEveryWritePointKeepsTheEarlierFiles) {
  for (const Writer& w : writers()) {
    const fs::path dir = testing_cli::scratchDir(std::string("fault-") + w.name);
    w.write(dir, 0.5f);
    const auto before = contents(dir);
    ASSERT_EQ(before.size(), w.files.size()) << w.name;
    long n = 1;
    for (;; ++n) {
      render::setWriteFaultForTesting(n, ENOSPC);
      bool threw = false;
      try {
        w.write(dir, 1.0f);
      } catch (const std::exception& e) {
        threw = true;
        EXPECT_NE(std::string(e.what()).find(std::strerror(ENOSPC)), std::string::npos)
            << w.name << " point " << n << ": " << e.what();
        bool namesAFile = false;
        for (const auto& f : w.files)
          namesAFile |= std::string(e.what()).find(f) != std::string::npos;
        EXPECT_TRUE(namesAFile) << w.name << " point " << n << ": " << e.what();
      }
      const long points = render::writePointsForTesting();
      render::setWriteFaultForTesting(0);
      EXPECT_TRUE(render::liveTemporaries().empty()) << w.name << " point " << n;
      if (!threw) {
        EXPECT_LT(points, n) << w.name << ": point " << n << " was reached but did not fail";
        break;
      }
      const auto now = contents(dir);
      EXPECT_TRUE(now == before) << w.name << ": fault at write point " << n << ": " << summary(now)
                                 << "instead of " << summary(before);
      ASSERT_LT(n, 100000) << w.name;
    }
    EXPECT_GT(n, 3) << w.name << ": too few write points";
    const auto after = contents(dir);
    EXPECT_EQ(after.size(), w.files.size()) << w.name;  // no temporaries left
    for (const auto& f : w.files) EXPECT_TRUE(after.at(f) != before.at(f)) << w.name << " " << f;
  }
}

TEST(FileLayer, SpecialFilesAreRefusedAsDestinations) {
  const fs::path dir = testing_cli::scratchDir("special");
  ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0600), 0);
  fs::create_symlink("/dev/full", dir / "full");
  fs::create_symlink("/dev/null", dir / "null");
  fs::create_directory(dir / "sub");
  const int sock = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  const std::string sockPath = (dir / "sock").string();
  ASSERT_LT(sockPath.size(), sizeof(addr.sun_path));
  std::strcpy(addr.sun_path, sockPath.c_str());
  ASSERT_EQ(::bind(sock, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)), 0);
  EXPECT_THROW(render::checkWritable("/dev/full"), std::runtime_error);
  EXPECT_THROW(render::checkWritable("/dev/null"), std::runtime_error);
  for (const char* name : {"fifo", "full", "null", "sub", "sock"}) {
    EXPECT_THROW(render::checkWritable(dir / name), std::runtime_error) << name;
    try {
      render::writeTextAtomically(dir / name, "x");
      ADD_FAILURE() << name << " was written";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
    EXPECT_THROW(render::writeImage(dir / name, gradient(4, 4, 1, 1)), std::runtime_error) << name;
  }
  ::close(sock);
  EXPECT_TRUE(fs::is_fifo(dir / "fifo"));
  EXPECT_TRUE(fs::is_symlink(dir / "full"));
  EXPECT_TRUE(fs::is_symlink(dir / "null"));
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
  EXPECT_TRUE(fs::is_directory(dir / "sub"));
  EXPECT_TRUE(fs::is_socket(dir / "sock"));
  EXPECT_NO_THROW(render::checkWritable(dir / "new" / "deeper.png"));
  render::writeTextAtomically(dir / "regular.txt", "a");
  EXPECT_NO_THROW(render::checkWritable(dir / "regular.txt"));
}

TEST(FileLayer, ARenamedFileIsSyncedAndTheTemporaryUnregistered) {
  const fs::path dir = testing_cli::scratchDir("atomic-basic");
  render::AtomicFile f(dir / "x.bin");
  EXPECT_EQ(render::liveTemporaries(), std::vector<fs::path>{f.temporary()});
  EXPECT_EQ(f.temporary().parent_path(), dir);
  EXPECT_EQ(f.temporary().extension(), ".bin");
  f.write("hello ");
  f.writeAt("W", 1, 6);
  f.write("orld");  // appends after "hello ", over the W
  EXPECT_EQ(f.size(), 10u);
  EXPECT_FALSE(fs::exists(dir / "x.bin"));
  f.commit();
  EXPECT_EQ(testing_cli::readFile(dir / "x.bin"), "hello orld");
  EXPECT_TRUE(render::liveTemporaries().empty());
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
}

TEST(FileLayer, AnAbandonedOrInterruptedSetLeavesThePreviousFiles) {
  const fs::path dir = testing_cli::scratchDir("set-abandon");
  render::writeTextAtomically(dir / "a", "old a");
  {
    render::OutputSet set;
    set.addText(dir / "a", "new a");
    set.addText(dir / "b", "new b");
    EXPECT_EQ(set.size(), 2u);
    EXPECT_EQ(render::liveTemporaries().size(), 2u);
    EXPECT_THROW(set.addText(dir / "x/../a", "twice"), std::logic_error);
  }
  EXPECT_EQ(contents(dir), (std::map<std::string, std::string>{{"a", "old a"}}));
  EXPECT_TRUE(render::liveTemporaries().empty());

  static bool stop = false;
  render::setInterruptCheck([] { return stop; });
  stop = true;
  {
    render::OutputSet set;
    set.addText(dir / "a", "new a");
    set.addText(dir / "b", "new b");
    EXPECT_THROW(set.commit(), std::runtime_error);
  }
  EXPECT_THROW(render::writeTextAtomically(dir / "a", "new a"), std::runtime_error);
  stop = false;
  render::setInterruptCheck(nullptr);
  EXPECT_EQ(contents(dir), (std::map<std::string, std::string>{{"a", "old a"}}));

  render::OutputSet set;
  set.addText(dir / "a", "new a");
  set.addText(dir / "b", "new b");
  set.commit();
  EXPECT_EQ(contents(dir), (std::map<std::string, std::string>{{"a", "new a"}, {"b", "new b"}}));
}

// What a signal handler does: every registered temporary, by its exact name, is removed,
// and nothing else in the directory is.
TEST(FileLayer, RemoveTemporariesNowRemovesExactlyTheRegisteredNames) {
  const fs::path dir = testing_cli::scratchDir("registry");
  // Files a name pattern would take for temporaries: they are the user's, and stay.
  for (const char* name : {".a.tmp1-1.png", "x.tmp", ".b.tmp99999-0"})
    render::writeTextAtomically(dir / name, "user's");
  render::AtomicFile one(dir / "one.png"), two(dir / "two.exr");
  one.write("partial");
  ASSERT_TRUE(fs::exists(one.temporary()));
  EXPECT_FALSE(render::commitInProgress());
  EXPECT_TRUE(render::removeTemporariesNow());
  EXPECT_FALSE(fs::exists(one.temporary()));
  EXPECT_FALSE(fs::exists(two.temporary()));
  EXPECT_EQ(contents(dir).size(), 3u);
}

// A real full disk: a 256 KiB tmpfs, where mounting one is possible (root, or a user
// namespace); skipped otherwise. The earlier PNG stays whole and the write fails.
TEST(FileLayer, ARealFullTmpfsKeepsTheEarlierPng) {
  const fs::path dir = testing_cli::scratchDir("tmpfs");
  const fs::path mnt = dir / "mnt";
  fs::create_directory(mnt);
  const std::string earlier = (dir / "earlier.png").string();
  render::writeImage(earlier, gradient(64, 64, 3, 0.5f), {render::PixelType::UInt8, "zip"});
  const std::string script =
      "mount -t tmpfs -o size=256k tmpfs " + mnt.string() + " 2>/dev/null || exit 77; cp " +
      earlier + " " + mnt.string() + "/n.png && " + MDFBAKE_EXE + " pits --size 1024 -o " +
      mnt.string() + "/n.png >" + dir.string() + "/out 2>" + dir.string() + "/err; echo $? > " +
      dir.string() + "/status; cmp " + earlier + " " + mnt.string() + "/n.png > " + dir.string() +
      "/cmp; ls -a " + mnt.string() + " > " + dir.string() + "/ls";
  const int raw = std::system(("unshare -rm sh -c '" + script + "' 2>/dev/null").c_str());
  if (!WIFEXITED(raw) || WEXITSTATUS(raw) == 77 || !fs::exists(dir / "status"))
    GTEST_SKIP() << "cannot mount a tmpfs here";
  EXPECT_EQ(testing_cli::readFile(dir / "status"), "1\n") << testing_cli::readFile(dir / "err");
  EXPECT_NE(testing_cli::readFile(dir / "err").find("No space left on device"), std::string::npos)
      << testing_cli::readFile(dir / "err");
  EXPECT_EQ(testing_cli::readFile(dir / "cmp"), "");  // byte-identical
  EXPECT_EQ(testing_cli::readFile(dir / "ls"), ".\n..\nn.png\n");
}

// The same for the tiled, mip-mapped EXR of mdfbake export, whose levels span several rows
// of tiles: the write fails at once (it hung in OpenEXR when a failed tile write was
// followed by the next), exit 1 naming the file and the OS error, the earlier file kept.
TEST(FileLayer, ARealFullTmpfsFailsTheMipmappedExrAtOnce) {
  const fs::path dir = testing_cli::scratchDir("tmpfs-mips");
  const fs::path mnt = dir / "mnt";
  fs::create_directory(mnt);
  const std::string earlier = (dir / "earlier.exr").string();
  const std::string exe = MDFBAKE_EXE;
  ASSERT_EQ(testing_cli::run("export --quiet --size 64 --count 5 --normal-mips " + earlier).status,
            0);
  const std::string script =
      "mount -t tmpfs -o size=256k tmpfs " + mnt.string() + " 2>/dev/null || exit 77; cp " +
      earlier + " " + mnt.string() + "/n.exr && timeout 60 " + exe +
      " export --size 1024 --count 300 --normal-mips " + mnt.string() + "/n.exr >" + dir.string() +
      "/out 2>" + dir.string() + "/err; echo $? > " + dir.string() + "/status; cmp " + earlier +
      " " + mnt.string() + "/n.exr > " + dir.string() + "/cmp; ls -a " + mnt.string() + " > " +
      dir.string() + "/ls";
  const int raw = std::system(("unshare -rm sh -c '" + script + "' 2>/dev/null").c_str());
  if (!WIFEXITED(raw) || WEXITSTATUS(raw) == 77 || !fs::exists(dir / "status"))
    GTEST_SKIP() << "cannot mount a tmpfs here";
  const std::string err = testing_cli::readFile(dir / "err");
  EXPECT_EQ(testing_cli::readFile(dir / "status"), "1\n") << err;  // 124: it hung
  EXPECT_NE(err.find("cannot write " + mnt.string() + "/n.exr: No space left on device"),
            std::string::npos)
      << err;
  EXPECT_EQ(testing_cli::readFile(dir / "cmp"), "");  // byte-identical
  EXPECT_EQ(testing_cli::readFile(dir / "ls"), ".\n..\nn.exr\n");
}

// Paths are bytes: a name that is not UTF-8 (byte 0xff) is written and read like any
// other, and --json stays valid JSON (the byte written as U+FFFD).
TEST(FileLayer, APathThatIsNotUtf8IsWrittenReadAndReportedInValidJson) {
  const fs::path dir = testing_cli::scratchDir("bytes");
  const std::string bad = "\xff", replaced = "\xef\xbf\xbd";  // U+FFFD in UTF-8
  const fs::path map = dir / ("n" + bad + ".png");
  render::writeImage(map, gradient(16, 16, 3, 0.5f), {render::PixelType::UInt8, "zip"});
  EXPECT_EQ(render::readImage(map).width, 16);

  const fs::path pits = dir / ("o" + bad + ".png");
  const testing_cli::Result p =
      testing_cli::run("pits --quiet --json --size 32 --count 3 -o '" + pits.string() + "'");
  EXPECT_EQ(p.status, 0) << p.err;
  EXPECT_TRUE(fs::exists(pits));
  try {
    const nlohmann::json j = nlohmann::json::parse(p.out);
    EXPECT_EQ(j.at("outputs").at(0).at("path").get<std::string>(),
              dir.string() + "/o" + replaced + ".png");
  } catch (const std::exception& e) {
    ADD_FAILURE() << "pits --json: " << e.what() << ": " << p.out;
  }

  const fs::path sheet = dir / ("p" + bad + ".png");
  const testing_cli::Result v = testing_cli::run(
      "preview --quiet --json --size 16 --techniques nmap --frames 0 --warmup 0 --normal-map '" +
      map.string() + "' -o '" + sheet.string() + "'");
  EXPECT_EQ(v.status, 0) << v.err;
  EXPECT_TRUE(fs::exists(sheet));
  EXPECT_TRUE(fs::exists(dir / ("p" + bad + "_nmap.exr")));
  try {
    const nlohmann::json j = nlohmann::json::parse(v.out);
    EXPECT_EQ(j.at("contactSheet").get<std::string>(), dir.string() + "/p" + replaced + ".png");
  } catch (const std::exception& e) {
    ADD_FAILURE() << "preview --json: " << e.what() << ": " << v.out;
  }
}

}  // namespace
