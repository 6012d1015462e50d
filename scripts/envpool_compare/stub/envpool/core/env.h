// Stand-in for EnvPool's envpool/core/env.h: the car-racing class needs only RenderableEnv (the
// interface below, as EnvPool declares it); the rest of EnvPool's core (specs, queues, Python
// bindings) is not built.
#pragma once
#include <utility>

class RenderableEnv {
 public:
  virtual ~RenderableEnv() = default;
  virtual std::pair<int, int> RenderSize(int width, int height) const = 0;
  virtual void Render(int width, int height, int camera_id, unsigned char* rgb) = 0;
};
