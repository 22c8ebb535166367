// libFuzzer target: the bake's state reader (bake/plan.h) on arbitrary bytes. An
// unreadable state costs a rebake and a note, never an exception or a crash; a state
// that reads is used to decide (stat and hash of files that are not there).
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>

#include "bake/plan.h"

namespace {

class OneFile final : public bake::FileSystem {
 public:
  explicit OneFile(std::string state) : state_(std::move(state)) {}
  std::optional<bake::FileStat> stat(const bake::fs::path& p) const override {
    if (p == "state.json") return bake::FileStat{state_.size(), 1};
    if (p == "in.png") return bake::FileStat{3, 2};
    return std::nullopt;
  }
  std::string hash(const bake::fs::path& p) const override {
    return bake::hashBytes(p == "state.json" ? state_ : std::string("png"));
  }
  std::optional<std::string> read(const bake::fs::path& p) const override {
    if (p == "state.json") return state_;
    return std::nullopt;
  }
  void write(const bake::fs::path&, const std::string&) override {}

 private:
  std::string state_;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  OneFile files(std::string(reinterpret_cast<const char*>(data), size));
  bake::Plan plan(files, "state.json");
  plan.add({"pits", "count=1", {}, {"n.png"}, {}});
  plan.add({"preview", "size=8", {"n.png", "in.png"}, {"p.png"}, {}});
  (void)plan.decide(false);
  return 0;
}
