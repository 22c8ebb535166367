// One pit of the scratch tests, every parameter in one call.
#pragma once

#include "scratch/pits.h"

namespace testing_scratch {

inline scratch::Pit pit(double x, double y, double r, double d = 1, double angle = 0,
                        double s = 1) {
  scratch::Pit p;
  p.centre = {x, y};
  p.radius = r;
  p.depth = d;
  p.angle = angle;
  p.stretch = s;
  return p;
}

}  // namespace testing_scratch
