// Writing recordings as CSV: "t,ax,ay,az,gx,gy,gz,mx,my,mz" (the sensors present),
// t in seconds.
#pragma once

#include <string>

#include "triax/core/expected.hpp"
#include "triax/io/recording.hpp"

namespace triax::io {

// digits > 0 rounds to that many significant digits (a logger's precision);
// 0 writes the shortest exact form.
Status write_recording_csv(const std::string& path, const Recording& recording, int digits = 0);

}  // namespace triax::io
