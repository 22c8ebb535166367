#include "bake/stage.h"

namespace bake {

namespace {
class NoProgress final : public Progress {
 public:
  void step(std::string_view) override {}
  bool update(double) override { return true; }
  void note(std::string_view) override {}
};
}  // namespace

Progress& Progress::none() {
  static NoProgress p;
  return p;
}

}  // namespace bake
