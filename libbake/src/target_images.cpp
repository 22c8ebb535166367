// The engine targets' image files (targets.h): one encoding a distinct content, the
// encodings in parallel, the files added in their order.
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <string_view>

#include "files/atomic_file.h"
#include "targets.h"

namespace bake {

void writeTargetImages(render::OutputSet& set, const std::vector<TargetFile>& files,
                       const EngineTexels& t, double rotation,
                       const std::map<std::string, std::string>& attributes,
                       const render::WriteOptions& options,
                       const std::function<void(const TargetFile&)>& wrote) {
  // The first file of each content, and which content each file holds.
  std::vector<size_t> first, content(files.size());
  std::vector<std::string> names;
  for (size_t k = 0; k < files.size(); ++k) {
    if (files[k].map == "gltf") continue;
    const std::string name = targetContent(files[k]);
    size_t c = 0;
    while (c < names.size() && names[c] != name) ++c;
    if (c == names.size()) {
      names.push_back(name);
      first.push_back(k);
    }
    content[k] = c;
  }
  std::vector<std::vector<uint8_t>> bytes(first.size());
  tbb::enumerable_thread_specific<render::FloatImage> images;  // a buffer a worker
  tbb::parallel_for(size_t(0), first.size(), size_t(1), [&](size_t c) {
    // Isolated: while its rows are packed in parallel this worker takes no other content,
    // which would reuse the same buffer.
    render::FloatImage& img = images.local();
    tbb::this_task_arena::isolate(
        [&] { packTargetImage(files[first[c]], t, rotation, attributes, img); });
    bytes[c] = render::encodeImageToMemory(img, "png", options);
  });
  for (size_t k = 0; k < files.size(); ++k) {
    if (files[k].map == "gltf") continue;
    const std::vector<uint8_t>& b = bytes[content[k]];
    set.addText(files[k].path, std::string_view(reinterpret_cast<const char*>(b.data()), b.size()));
    wrote(files[k]);
  }
}

}  // namespace bake
