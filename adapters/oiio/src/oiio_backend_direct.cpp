// oiio_backend.h's table, linked in (the tests, the benchmarks).
#include "oiio_backend.h"

namespace render::oiio {

const Backend& backend() {
  return *mdfbake_oiio_backend();
}

}  // namespace render::oiio
