// Writing recordings as CSV: "t,ax,ay,az,gx,gy,gz,mx,my,mz" (the sensors present),
// t in seconds, every number in its shortest exact form.
#pragma once

#include <string>

#include "triax/core/expected.hpp"
#include "triax/io/recording.hpp"

namespace triax::io {

Status write_recording_csv(const std::string& path, const Recording& recording);

}  // namespace triax::io
